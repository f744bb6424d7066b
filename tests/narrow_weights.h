// narrow_weights.h — the checks a model with narrow weights (float16, int8) must pass against its
// float32 original: over a few generated frames, its one-column path (the packed copies) agrees with
// its batched path (the float32 matrices of the same values) and differs a little from the original;
// and the one-column path is exact in both directions.
#pragma once
#include "flow/model/flow_model.h"

#include <catch2/catch.hpp>

#include <random>

namespace testnarrow {

struct Tolerances {
  float one_vs_batch;  // relative, one column against the batch's column
  float model_change;  // relative, the most the narrow model's frames may differ from the original's
};

inline Eigen::MatrixXf randn(Eigen::Index rows, Eigen::Index cols, std::mt19937& rng) {
  std::normal_distribution<float> normal(0.0f, 1.0f);
  Eigen::MatrixXf m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
  return m;
}

inline float rel_error(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) { return (a - b).norm() / b.norm(); }

inline void check_against_original(const flow::FlowModel& narrow, const flow::FlowModel& full, Tolerances t) {
  std::mt19937 rng(5);
  const int B = 2;
  const Eigen::MatrixXf history = randn(narrow.history_rows(), B, rng), controls = randn(narrow.control_rows(), B, rng);
  const Eigen::MatrixXf z = randn(flow::kPoseDim, B, rng) * 0.8f;
  flow::FlowWorkspace work = flow::make_flow_workspace(narrow, B);
  flow::FlowState batch = flow::make_flow_state(narrow, B), one = flow::make_flow_state(narrow, 1);
  flow::FlowState one_full = flow::make_flow_state(full, 1);
  Eigen::MatrixXf x(flow::kPoseDim, B), x1(flow::kPoseDim, 1), x_full(flow::kPoseDim, 1), back(flow::kPoseDim, 1);
  Eigen::VectorXf ll(B), ll1(1), ll_full(1), ll_back(1);
  for (int frame = 0; frame < 4; ++frame) {
    flow::inverse(narrow, z, history, controls, batch, work, x, ll);                       // float32 products
    flow::inverse(narrow, z.col(0), history.col(0), controls.col(0), one, work, x1, ll1);  // packed, one column
    CHECK(rel_error(x1, x.col(0)) < t.one_vs_batch);
    CHECK(ll1[0] == Approx(ll[0]).epsilon(t.one_vs_batch));
    flow::inverse(full, z.col(0), history.col(0), controls.col(0), one_full, work, x_full, ll_full);
    CHECK(rel_error(x1, x_full) > 0.0f);  // narrowing the weights is a (small) change of model
    CHECK(rel_error(x1, x_full) < t.model_change);
  }
  // Exact in both directions through the packed path: the conditioning sees the same x_b1 either way.
  flow::FlowState a = flow::make_flow_state(narrow, 1), b = flow::make_flow_state(narrow, 1);
  flow::inverse(narrow, z.col(1), history.col(1), controls.col(1), a, work, x1, ll1);
  flow::forward(narrow, x1, history.col(1), controls.col(1), b, work, back, ll_back);
  CHECK(rel_error(back, z.col(1)) < 1e-5f);
  CHECK(ll_back[0] == Approx(ll1[0]).epsilon(1e-5));
}

}  // namespace testnarrow
