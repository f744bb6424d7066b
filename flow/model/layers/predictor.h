// predictor.h — the pose predictor (optional, beyond the paper; contract.h, docs/model.md): one
// conditional affine below the flow, x' = (x - mu) * exp(-s), mu and s per coordinate from
//   e = [flatten(H_t), flatten(C_t), carried]     carried: the newest history frame moved by c_t
//   [u, a, raw_s] = out([relu(hidden e), e])       (out reads e beside the hidden layer: a linear
//   mu = u * carried + a,  s = 5 tanh(raw_s / 5)    prediction needs no hidden unit)
// All standardized, columns are sequences. Only the flow calls it (flow_model.cpp).
#pragma once
#include "flow/model/layers/linear.h"
#include "flow/model/layers/scratch.h"

namespace flow {

struct PosePredictor {
  Linear hidden;  // inputs -> width
  Linear out;     // width + inputs -> 3 * 63
  int inputs() const { return int(hidden.weight.cols()); }
  int width() const { return int(hidden.weight.rows()); }
};

PosePredictor make_pose_predictor(int history, int width);  // zeros: the identity
void prepare(PosePredictor& predictor);
void list_parameters(PosePredictor& predictor, const std::string& prefix, Parameters& out);

// [relu(hidden e); e] for up to max_batch columns, and out's rows.
struct PredictorScratch {
  Buffer stacked, out;
};
PredictorScratch make_predictor_scratch(const PosePredictor& predictor, int max_batch);

// mean and log_scale (63 x B each) of the B columns of history (63 T_h x B), controls (3 (T_h + 1) x B)
// and carried (63 x B).
void predict(const PosePredictor& predictor, const Eigen::Ref<const Eigen::MatrixXf>& history,
             const Eigen::Ref<const Eigen::MatrixXf>& controls, const Eigen::Ref<const Eigen::MatrixXf>& carried,
             PredictorScratch& scratch, Eigen::Ref<Eigen::MatrixXf> mean, Eigen::Ref<Eigen::MatrixXf> log_scale);

}  // namespace flow
