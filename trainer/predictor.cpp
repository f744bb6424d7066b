#include "trainer/predictor.h"

namespace flow::train {

PosePredictorImpl::PosePredictorImpl(int history, int width) {
  const int64_t inputs = predictor_inputs(history);
  hidden = register_module("hidden", torch::nn::Linear(inputs, width));
  out = register_module("out", torch::nn::Linear(width + inputs, kPredictorOutputs));
  torch::NoGradGuard no_grad;  // the identity until trained: mu = 0, s = 0
  out->weight.zero_();
  out->bias.zero_();
}

PosePredictorImpl::Affine PosePredictorImpl::forward(const Context& ctx, const torch::Tensor& carried) {
  const int64_t rows = carried.size(0);
  const auto e = torch::cat({ctx.history.reshape({rows, -1}), ctx.controls, carried}, 1);
  const auto h = out->forward(torch::cat({torch::relu(hidden->forward(e)), e}, 1));
  const auto u = h.narrow(1, 0, kPoseDim), a = h.narrow(1, kPoseDim, kPoseDim);
  const auto raw_s = h.narrow(1, 2 * kPoseDim, kPoseDim);
  return {u * carried + a, kPredictorMaxLogScale * torch::tanh(raw_s / kPredictorMaxLogScale)};
}

}  // namespace flow::train
