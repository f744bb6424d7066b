// safetensors.h — the model file format: 8-byte little-endian header length, a JSON header
// {"name": {"dtype", "shape", "data_offsets": [begin, end]}, ..., "__metadata__": {string: string}},
// then the raw little-endian tensor bytes. https://github.com/huggingface/safetensors (format only).
//
// Reading validates everything a corrupted or truncated file can get wrong (header length, JSON,
// dtype names, shapes, offsets in order, inside the file, not overlapping, sizes matching
// shape x dtype, the limits of flow/io/limits.h) and throws flow::Error naming the file and the
// tensor. Writing is atomic.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace flow {

enum class DType { F32, F16, BF16, F64, I64, I32, I8, U8 };

struct Tensor {
  DType dtype = DType::F32;
  std::vector<int64_t> shape;
  std::vector<uint8_t> bytes;  // little-endian, C order
  int64_t size() const;        // number of elements
};

struct SafeTensors {
  std::map<std::string, std::string> metadata;  // the "__metadata__" object
  std::map<std::string, Tensor> tensors;
};

SafeTensors read_safetensors(const std::string& path);
SafeTensors parse_safetensors(std::string_view bytes, const std::string& path);  // path only names errors
void write_safetensors(const std::string& path, const SafeTensors& file);

// F32 values of a tensor, widening F16/BF16/F64 and I8 (integers); `where` names it in errors.
std::vector<float> tensor_to_floats(const Tensor& tensor, const std::string& where);
// As `dtype`; I8 takes integer values in [-128, 127] (it throws flow::Error for any other).
Tensor tensor_from_floats(std::vector<int64_t> shape, const float* data, DType dtype = DType::F32);

const char* dtype_name(DType dtype);  // "F32", "F16", ...

}  // namespace flow
