// parameter.h — a named, shaped view of a layer's weights, so loading, saving and random
// initialization all walk one list instead of repeating every tensor name and shape.
//
// A view maps a C-order tensor of `shape` onto the layer's own buffer with per-axis `strides`
// (in floats), so weights land directly in the layout the hot path reads (e.g. the LSTM's fused
// [W_ih W_hh] matrix, or a graph convolution's stacked partitions) without a second copy.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace flow {

// How a layer keeps a weight matrix, in memory and in the model file: float32, float16, or int8 with
// a float32 scale per row (int8_matrix.h). The hot path reads the packed narrow copy.
enum class WeightFormat : uint8_t { F32, F16, I8 };
inline const char* weight_format_name(WeightFormat format) {
  return format == WeightFormat::F16 ? "f16" : format == WeightFormat::I8 ? "int8" : "f32";
}

struct ParameterView {
  std::string name;              // e.g. "steps.3.cond.lstm.weight_ih_l0"
  std::vector<int64_t> shape;    // as in the model file (C order)
  std::vector<int64_t> strides;  // floats between neighbours along each axis of `data`
  float* data = nullptr;
  WeightFormat* format = nullptr;  // the layer's format, for weights it may keep narrower than float32
  float* scale = nullptr;          // int8: the tensor's shape[0] row scales, for weights it may keep as int8

  int64_t size() const {
    int64_t n = 1;
    for (int64_t d : shape) n *= d;
    return n;
  }
};
using Parameters = std::vector<ParameterView>;

// A contiguous C-order view: the strides of a row-major tensor.
inline ParameterView contiguous_view(std::string name, std::vector<int64_t> shape, float* data) {
  std::vector<int64_t> strides(shape.size(), 1);
  for (int i = int(shape.size()) - 2; i >= 0; --i) strides[i] = strides[i + 1] * shape[i + 1];
  return {std::move(name), std::move(shape), std::move(strides), data};
}

// Visits the C-order element index i (0 .. size-1) and its offset in `data`.
template <typename F>
void for_each_element(const ParameterView& view, F&& visit) {
  const int rank = int(view.shape.size());
  std::vector<int64_t> index(rank, 0);
  const int64_t n = view.size();
  for (int64_t i = 0; i < n; ++i) {
    int64_t offset = 0;
    for (int a = 0; a < rank; ++a) offset += index[a] * view.strides[a];
    visit(i, offset);
    for (int a = rank - 1; a >= 0; --a) {  // odometer increment, last axis fastest
      if (++index[a] < view.shape[a]) break;
      index[a] = 0;
    }
  }
}

}  // namespace flow
