// small_matvec.h — y += W v for the graph networks' tiny matrices (C of 1-16 rows), one output
// column at a time. Rows is the row count when known at compile time, so a column of W and the
// accumulator are single vector registers; Eigen::Dynamic otherwise (bounded, on the stack).
#pragma once
#include <Eigen/Core>

namespace flow {

constexpr int kMaxSmallRows = 512;

template <int Rows>
using SmallVector = Eigen::Matrix<float, Rows, 1, 0, Rows == Eigen::Dynamic ? kMaxSmallRows : Rows, 1>;

// sum += W[:, 0:count] v, W column-major with leading dimension ld, sum a fixed or bounded vector
// (SmallVector). Four independent accumulators hide the multiply-add latency, which a single chain
// over 24-80 terms would be bound by.
template <typename Sum>
inline void multiply_add(const float* W, Eigen::Index ld, const float* v, int count, Sum& sum) {
  using Column = Eigen::Map<const Eigen::Matrix<float, Sum::RowsAtCompileTime, 1>>;
  const Eigen::Index rows = sum.size();
  Sum s1 = Sum::Zero(rows), s2 = s1, s3 = s1;
  int k = 0;
  for (; k + 4 <= count; k += 4) {
    sum += Column(W + k * ld, rows) * v[k];
    s1 += Column(W + (k + 1) * ld, rows) * v[k + 1];
    s2 += Column(W + (k + 2) * ld, rows) * v[k + 2];
    s3 += Column(W + (k + 3) * ld, rows) * v[k + 3];
  }
  for (; k < count; ++k) sum += Column(W + k * ld, rows) * v[k];
  sum += (s1 + s2) + s3;
}

// The column j of a C x cols view as a fixed-size vector (plain stores, no alignment peeling).
template <int Rows, typename View>
inline Eigen::Map<Eigen::Matrix<float, Rows, 1>> column(View& view, Eigen::Index j) {
  return Eigen::Map<Eigen::Matrix<float, Rows, 1>>(view.col(j).data(), view.rows());
}

}  // namespace flow
