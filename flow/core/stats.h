// stats.h — the per-row mean and floored standard deviation that normalize poses and controls.
//
// Sums run in double (a dataset has ~10^5-10^6 frames of float data); the deviation is floored so
// that no feature is degenerate (a constant feature would divide by zero when standardized).
#pragma once
#include <Eigen/Core>

#include <cstdint>

namespace flow {

struct RowMoments {  // running sums over the columns seen so far
  Eigen::VectorXd sum, sum_sq;
  int64_t count = 0;
};

inline void add_columns(RowMoments& m, const Eigen::Ref<const Eigen::MatrixXf>& columns) {
  if (m.sum.size() == 0) m.sum = m.sum_sq = Eigen::VectorXd::Zero(columns.rows());
  const Eigen::MatrixXd block = columns.cast<double>();
  m.sum += block.rowwise().sum();
  m.sum_sq += block.array().square().matrix().rowwise().sum();
  m.count += columns.cols();
}

struct RowStats {
  Eigen::VectorXf mean, std;
};

// Mean and population standard deviation (at least `std_floor`); count must be positive.
inline RowStats floored_stats(const RowMoments& m, float std_floor) {
  const Eigen::VectorXd mean = m.sum / double(m.count);
  const Eigen::VectorXd var = (m.sum_sq / double(m.count) - mean.cwiseProduct(mean)).cwiseMax(0.0);
  return {mean.cast<float>(), var.cwiseSqrt().cast<float>().cwiseMax(std_floor)};
}

// The same over all columns of a matrix (at least one).
inline RowStats floored_stats(const Eigen::Ref<const Eigen::MatrixXf>& columns, float std_floor) {
  RowMoments m;
  add_columns(m, columns);
  return floored_stats(m, std_floor);
}

}  // namespace flow
