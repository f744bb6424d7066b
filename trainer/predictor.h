// predictor.h — the pose predictor (optional, beyond the paper; docs/model.md "The pose predictor"):
// one conditional affine below the flow, x' = (x - mu) * exp(-s), per coordinate,
//   [u, a, raw_s] = out([relu(hidden(e)), e]),  e = [flatten(H_t), flatten(C_t), carried]
//   mu = u * carried + a,  s = 5 tanh(raw_s / 5)
// where `carried` is the newest history frame carried into frame t by c_t (flow.h carried_pose).
// `out` reads the input beside the hidden layer, so a linear prediction (a planted foot carried back by
// the root's step) needs no hidden unit. Zero-initialized `out`: a new predictor is the identity, and
// adding one to a trained model starts from that model exactly.
#pragma once
#include "trainer/cond.h"

namespace flow::train {

struct PosePredictorImpl : torch::nn::Module {
  PosePredictorImpl(int history, int hidden);

  struct Affine {
    torch::Tensor mean, log_scale;  // (M, 63) each: mu and s
  };
  // ctx's history and controls as the flow's conditioning sees them; carried (M, 63) standardized.
  Affine forward(const Context& ctx, const torch::Tensor& carried);

  torch::nn::Linear hidden{nullptr}, out{nullptr};
};
TORCH_MODULE(PosePredictor);

}  // namespace flow::train
