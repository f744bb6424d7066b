// safetensors.cpp — reading and writing the safetensors container (see safetensors.h).
//
// Contents:  dtypes · read (header, then every tensor) · write
#include "flow/io/safetensors.h"

#include "flow/core/error.h"
#include "flow/core/half.h"
#include "flow/io/atomic_write.h"
#include "flow/io/limits.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace flow {
namespace {

using json = nlohmann::json;

// The header is JSON; a real model's is a few tens of kilobytes. The cap stops a corrupted length
// from asking for gigabytes before the JSON parser even sees it.
constexpr uint64_t kMaxHeaderBytes = 100u << 20;

int dtype_bytes(DType dtype) {
  switch (dtype) {
    case DType::F64:
    case DType::I64:
      return 8;
    case DType::F32:
    case DType::I32:
      return 4;
    case DType::F16:
    case DType::BF16:
      return 2;
    case DType::I8:
    case DType::U8:
      return 1;
  }
  return 1;
}

bool parse_dtype(const std::string& name, DType& dtype) {
  static const std::pair<const char*, DType> kNames[] = {
      {"F32", DType::F32}, {"F16", DType::F16}, {"BF16", DType::BF16}, {"F64", DType::F64},
      {"I64", DType::I64}, {"I32", DType::I32}, {"I8", DType::I8},     {"U8", DType::U8}};
  for (const auto& [text, value] : kNames)
    if (name == text) {
      dtype = value;
      return true;
    }
  return false;
}

uint64_t read_u64_le(const unsigned char* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

// A JSON value for a message without dumping it whole: a nested array may be a million levels deep.
std::string json_excerpt(const json& value) {
  if (value.is_array()) return "(an array of " + std::to_string(value.size()) + ")";
  if (value.is_object()) return "(an object)";
  return quote_input(value.dump());
}

// A checked shape (at most kMaxRank dimensions) for a message, cut like any quoted input.
std::string shape_excerpt(const std::vector<int64_t>& shape) {
  std::string text = "[";
  for (size_t i = 0; i < shape.size(); ++i) text += (i ? ", " : "") + std::to_string(shape[i]);
  text += "]";
  return text.size() <= kMaxQuotedBytes ? text : quote_input(text);
}

// Parses one tensor entry of the header and copies its bytes out of the data section.
Tensor parse_tensor(const std::string& path, const std::string& name, const json& entry, const unsigned char* data,
                    uint64_t data_size) {
  const std::string where = "tensor " + quote_input(name) + ": ";
  if (name.size() > limits::kMaxNameBytes) throw file_error(path, 0, where + "name is too long");
  if (!entry.is_object()) throw file_error(path, 0, where + "header entry is not an object");
  for (const char* key : {"dtype", "shape", "data_offsets"})
    if (!entry.contains(key)) throw file_error(path, 0, where + "missing \"" + key + "\"");

  Tensor tensor;
  const json& dtype = entry["dtype"];
  if (!dtype.is_string() || !parse_dtype(dtype.get<std::string>(), tensor.dtype))
    throw file_error(path, 0, where + "unsupported dtype " + json_excerpt(dtype));

  const json& shape = entry["shape"];
  if (!shape.is_array()) throw file_error(path, 0, where + "\"shape\" is not an array");
  if (shape.size() > size_t(limits::kMaxRank))
    throw file_error(path, 0,
                     where + "shape has " + std::to_string(shape.size()) + " dimensions, over the limit of " +
                         std::to_string(limits::kMaxRank));
  uint64_t elements = 1;
  for (const json& dim : shape) {
    if (!dim.is_number_unsigned() || dim.get<uint64_t>() > (uint64_t(1) << 40))
      throw file_error(path, 0, where + "bad dimension " + json_excerpt(dim) + " in its shape");
    const uint64_t d = dim.get<uint64_t>();
    if (d != 0 && elements > (uint64_t(1) << 48) / d)
      throw file_error(path, 0, where + "shape is too large (over 2^48 elements)");
    elements *= d;
    tensor.shape.push_back(int64_t(d));
  }

  const json& offsets = entry["data_offsets"];
  if (!offsets.is_array() || offsets.size() != 2 || !offsets[0].is_number_unsigned() ||
      !offsets[1].is_number_unsigned())
    throw file_error(path, 0, where + "\"data_offsets\" must be two non-negative integers");
  const uint64_t begin = offsets[0].get<uint64_t>(), end = offsets[1].get<uint64_t>();
  if (begin > end || end > data_size)
    throw file_error(path, 0,
                     where + "data_offsets [" + std::to_string(begin) + ", " + std::to_string(end) +
                         "] lie outside the " + std::to_string(data_size) + "-byte data section (truncated file?)");
  const uint64_t expected = elements * uint64_t(dtype_bytes(tensor.dtype));
  if (expected > limits::kMaxTensorBytes)
    throw file_error(path, 0,
                     where + "shape " + shape_excerpt(tensor.shape) + " needs " + std::to_string(expected) +
                         " bytes, over the limit of " + std::to_string(limits::kMaxTensorBytes) + " per tensor");
  if (end - begin != expected)
    throw file_error(path, 0,
                     where + std::to_string(end - begin) + " bytes, but shape " + shape_excerpt(tensor.shape) + " of " +
                         dtype.get<std::string>() + " needs " + std::to_string(expected));
  tensor.bytes.assign(data + begin, data + end);
  return tensor;
}

}  // namespace

int64_t Tensor::size() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

const char* dtype_name(DType dtype) {
  switch (dtype) {
    case DType::F32:
      return "F32";
    case DType::F16:
      return "F16";
    case DType::BF16:
      return "BF16";
    case DType::F64:
      return "F64";
    case DType::I64:
      return "I64";
    case DType::I32:
      return "I32";
    case DType::I8:
      return "I8";
    case DType::U8:
      return "U8";
  }
  return "?";
}

SafeTensors read_safetensors(const std::string& path) {
  return parse_safetensors(read_file(path, limits::kMaxModelFileBytes), path);
}

SafeTensors parse_safetensors(std::string_view file, const std::string& path) {
  if (file.size() > limits::kMaxModelFileBytes)
    throw file_error(path, 0,
                     "is over the limit of " + std::to_string(limits::kMaxModelFileBytes) + " bytes for a model file");
  const auto* bytes = reinterpret_cast<const unsigned char*>(file.data());
  if (file.size() < 8) throw file_error(path, 0, "too short for a safetensors file (no header length)");
  const uint64_t header_size = read_u64_le(bytes);
  if (header_size > kMaxHeaderBytes || header_size > file.size() - 8)
    throw file_error(path, 0,
                     "header length " + std::to_string(header_size) + " runs past the end of the " +
                         std::to_string(file.size()) + "-byte file");

  json header;
  try {
    header = json::parse(file.begin() + 8, file.begin() + 8 + std::ptrdiff_t(header_size));
  } catch (const json::exception& e) {
    throw file_error(path, 0, "header is not valid JSON: " + library_text(e.what()));
  }
  if (!header.is_object()) throw file_error(path, 0, "header is not a JSON object");

  SafeTensors result;
  const unsigned char* data = bytes + 8 + header_size;
  const uint64_t data_size = file.size() - 8 - header_size;
  std::vector<std::pair<uint64_t, std::string>> starts;  // to find overlapping tensors
  for (const auto& [name, entry] : header.items()) {
    if (name == "__metadata__") {
      if (!entry.is_object()) throw file_error(path, 0, "\"__metadata__\" is not an object");
      for (const auto& [key, value] : entry.items()) {
        if (!value.is_string())
          throw file_error(path, 0, "metadata " + quote_input(key) + " is not a string (safetensors requires strings)");
        result.metadata[key] = value.get<std::string>();
      }
      continue;
    }
    result.tensors[name] = parse_tensor(path, name, entry, data, data_size);
    starts.emplace_back(entry["data_offsets"][0].get<uint64_t>(), name);
  }

  std::sort(starts.begin(), starts.end());
  for (size_t i = 1; i < starts.size(); ++i) {
    const auto& prev = starts[i - 1];
    const uint64_t prev_end = prev.first + result.tensors[prev.second].bytes.size();
    if (starts[i].first < prev_end)
      throw file_error(path, 0,
                       "tensors " + quote_input(prev.second) + " and " + quote_input(starts[i].second) + " overlap");
  }
  return result;
}

void write_safetensors(const std::string& path, const SafeTensors& file) {
  json header = json::object();
  if (!file.metadata.empty()) header["__metadata__"] = file.metadata;
  uint64_t offset = 0;
  for (const auto& [name, tensor] : file.tensors) {  // std::map: sorted names, as safetensors does
    if (name == "__metadata__") throw file_error(path, 0, "a tensor may not be named __metadata__");
    if (uint64_t(tensor.size()) * uint64_t(dtype_bytes(tensor.dtype)) != tensor.bytes.size())
      throw file_error(path, 0, "tensor '" + name + "': byte count does not match its shape");
    header[name] = {{"dtype", dtype_name(tensor.dtype)},
                    {"shape", tensor.shape},
                    {"data_offsets", {offset, offset + tensor.bytes.size()}}};
    offset += tensor.bytes.size();
  }
  std::string text = header.dump();
  text.append((8 - text.size() % 8) % 8, ' ');  // pad so the data section is 8-byte aligned

  write_file_atomically(path, [&](std::ostream& out) {
    unsigned char length[8];
    for (int i = 0; i < 8; ++i) length[i] = static_cast<unsigned char>(uint64_t(text.size()) >> (8 * i));
    out.write(reinterpret_cast<const char*>(length), 8);
    out.write(text.data(), std::streamsize(text.size()));
    for (const auto& entry : file.tensors)
      out.write(reinterpret_cast<const char*>(entry.second.bytes.data()), std::streamsize(entry.second.bytes.size()));
  });
}

std::vector<float> tensor_to_floats(const Tensor& tensor, const std::string& where) {
  const size_t n = size_t(tensor.size());
  if (tensor.bytes.size() != n * size_t(dtype_bytes(tensor.dtype)))
    throw Error(where + ": byte count does not match its shape");
  std::vector<float> out(n);
  const uint8_t* p = tensor.bytes.data();
  for (size_t i = 0; i < n; ++i) {
    switch (tensor.dtype) {
      case DType::F32: {
        float v;
        std::memcpy(&v, p + 4 * i, 4);
        out[i] = v;
        break;
      }
      case DType::F64: {
        double v;
        std::memcpy(&v, p + 8 * i, 8);
        out[i] = float(v);
        break;
      }
      case DType::F16:
        out[i] = half_to_float(uint16_t(p[2 * i] | p[2 * i + 1] << 8));
        break;
      case DType::BF16:
        out[i] = bits_to_float(uint32_t(p[2 * i] | p[2 * i + 1] << 8) << 16);
        break;
      case DType::I8:
        out[i] = float(int8_t(p[i]));
        break;
      default:
        throw Error(where + ": dtype " + dtype_name(tensor.dtype) + " is not a floating-point type");
    }
  }
  return out;
}

Tensor tensor_from_floats(std::vector<int64_t> shape, const float* data, DType dtype) {
  Tensor tensor;
  tensor.dtype = dtype;
  tensor.shape = std::move(shape);
  const size_t n = size_t(tensor.size());
  tensor.bytes.resize(n * size_t(dtype_bytes(dtype)));
  uint8_t* p = tensor.bytes.data();
  for (size_t i = 0; i < n; ++i) {
    switch (dtype) {
      case DType::F32:
        std::memcpy(p + 4 * i, &data[i], 4);
        break;
      case DType::F64: {
        const double v = data[i];
        std::memcpy(p + 8 * i, &v, 8);
        break;
      }
      case DType::F16:
      case DType::BF16: {
        const uint16_t h = dtype == DType::F16 ? float_to_half(data[i]) : float_to_bf16(data[i]);
        p[2 * i] = uint8_t(h & 0xff);
        p[2 * i + 1] = uint8_t(h >> 8);
        break;
      }
      case DType::I8:
        if (!(data[i] >= -128 && data[i] <= 127 && data[i] == std::round(data[i])))
          throw Error("cannot store " + std::to_string(data[i]) + " as I8 (not an integer in [-128, 127])");
        p[i] = uint8_t(int8_t(data[i]));
        break;
      default:
        throw Error(std::string("cannot store floats as ") + dtype_name(dtype));
    }
  }
  return tensor;
}

}  // namespace flow
