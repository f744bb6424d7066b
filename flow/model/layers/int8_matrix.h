// int8_matrix.h — a weight matrix kept as 8-bit integers with per-row scales, for the one-column
// (real-time) path.
//
// A generated frame reads every LSTM weight once (half_matrix.h), and on this kind of CPU a matrix
// that no longer fits the core's L2 cache streams far slower than from the L2, so bytes are time:
// int8 is half of float16. The weights are symmetric per row of each column block (the LSTM's
// [W_ih | W_hh] are two blocks): w = q * s, q an integer in [-127, 127].
//
// The product is integer arithmetic: x is rounded to 16-bit fixed point per segment of at most
// kSegmentColumns columns (error at most 2^-15 of the segment's largest |x|, far below the weights'
// own rounding), the dot products are exact in int32 (AVX-512 VNNI: one instruction per 32 weights,
// faster than widening to float32), and every kernel gives the same bits. Batches
// multiply the float32 matrix of the same weights; the two agree to a few 1e-5, relative.
#pragma once
#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <vector>

namespace flow {

struct Int8Matrix {
  static constexpr int kPanelRows = 64;
  static constexpr int kSegmentColumns = 1024;  // bounds the int32 sums: 127 * 16513 * 1024 < 2^31
  struct Segment {
    int first = 0, cols = 0;  // columns [first, first + cols) of one block
    int block = 0;            // whose row scales apply
    int pair_offset = 0;      // column pairs of the segments before it (each padded to whole pairs)
  };
  int rows = 0, cols = 0;
  int pairs = 0;   // column pairs of all segments
  int blocks = 0;  // column blocks, each with its own row scales
  std::vector<Segment> segments;
  // Segment after segment (segment s at pair_offset * panels * 2 * kPanelRows), each its panels in
  // turn, each panel its column pairs: pair c of panel p holds the int8s of the segment's columns
  // 2c, 2c+1 for row r side by side at [(p * segment pairs + c) * 2 * kPanelRows + 2 * r]. Rows past
  // the end and a padding column are 0.
  std::vector<int8_t, Eigen::aligned_allocator<int8_t>> panels;
  // Panel p, block b, row r at [(p * blocks + b) * kPanelRows + r].
  std::vector<float, Eigen::aligned_allocator<float>> scales;
  bool empty() const { return rows == 0; }
};

// The integer level of a weight on the grid of `scale`: round(weight / scale), clamped to [-127, 127].
inline float int8_level(float weight, float scale) {
  const float level = std::round(weight / scale);
  return level < -127.0f ? -127.0f : level > 127.0f ? 127.0f : level;
}

// Rounds every row of `block` to its int8 grid in place and writes the row scales:
// scale[r] = max_j |block(r, j)| / 127 (1 for a zero row), block(r, j) = round(block(r, j) / scale[r]) * scale[r].
void quantize_rows(Eigen::Ref<Eigen::MatrixXf> block, Eigen::Ref<Eigen::VectorXf> scale);

// The packed integers of `m`, whose columns [block_starts[b], next start) hold values on the grid of
// scales.col(b) (rows x blocks); values off the grid are rounded to it.
Int8Matrix pack_int8(const Eigen::MatrixXf& m, const std::vector<int>& block_starts, const Eigen::MatrixXf& scales);

// y = M x for one column: x holds m.cols floats, y receives m.rows floats (y must not alias x).
// A NaN or infinity in x makes the rows it reaches NaN, as a float product would.
void multiply(const Int8Matrix& m, const float* x, float* y);  // with best_int8_kernel()

// The kernels this build has (the compiler's target decides), so that tests can check each one.
enum class Int8Kernel { Portable, Avx2, Avx512Vnni };
const char* int8_kernel_name(Int8Kernel kernel);
bool available(Int8Kernel kernel);
Int8Kernel best_int8_kernel();
void multiply(const Int8Matrix& m, const float* x, float* y, Int8Kernel kernel);  // kernel: available

}  // namespace flow
