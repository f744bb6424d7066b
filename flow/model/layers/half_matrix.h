// half_matrix.h — a weight matrix kept as float16 for the one-column (real-time) path.
//
// Generating a frame reads every LSTM and output weight once, in one matrix-vector product per
// layer, so its time is the weights' bytes over the memory bandwidth (bench/bench_flow.cpp). Float16
// halves those bytes. The matrix is packed in panels of kPanelRows rows, each panel column after
// column, so that the product streams memory strictly in order and keeps a panel's 64 sums in
// registers; halves are widened in registers (F16C) and accumulated in float32.
#pragma once
#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace flow {

struct HalfMatrix {
  static constexpr int kPanelRows = 64;
  int rows = 0, cols = 0;
  // Panel p, column j, row r of the panel at [(p * cols + j) * kPanelRows + r]; rows past the end are 0.
  std::vector<uint16_t, Eigen::aligned_allocator<uint16_t>> panels;
  bool empty() const { return rows == 0; }
};

// Each value rounded to the nearest float16 (exact for values that are float16 already).
HalfMatrix pack_half(const Eigen::MatrixXf& m);

// What a layer's prepare() does with its weight matrix: for a float16 layer (`half`), rounds it in
// place to float16 values, so that batches multiply the same numbers, and returns the packed copy
// (none when this build has only the portable kernel); otherwise an empty one.
HalfMatrix prepare_half(Eigen::MatrixXf& weight, bool half);

// y = M x for one column: x holds m.cols floats, y receives m.rows floats (y must not alias x).
void multiply(const HalfMatrix& m, const float* x, float* y);  // with best_half_kernel()

// The kernels this build has (the compiler's target decides), so that tests can check each one.
enum class HalfKernel { Portable, Avx2, Avx512 };
const char* kernel_name(HalfKernel kernel);
bool available(HalfKernel kernel);
HalfKernel best_half_kernel();
void multiply(const HalfMatrix& m, const float* x, float* y, HalfKernel kernel);  // kernel: available

}  // namespace flow
