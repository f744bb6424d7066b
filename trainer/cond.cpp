#include "trainer/cond.h"

#include "flow/motion/skeleton.h"

namespace flow::train {

CondNetImpl::CondNetImpl(const CondConfig& config_) : config(config_) {
  const auto& layout = config.layout;
  if (config.variant != Variant::MG)
    sgcn = register_module("sgcn", Sgcn(layout.c1, config.sgcn_channels, config.sgcn_layers));
  if (config.variant == Variant::STMG)
    stgcn = register_module("stgcn", Stgcn(config.history, config.stgcn_channels, config.stgcn_layers));
  lstm = register_module("lstm", torch::nn::LSTM(torch::nn::LSTMOptions(input_size(), config.hidden)));
  const int64_t outputs = 2 * layout.nodes * layout.c2();
  out = register_module("out", torch::nn::Linear(config.hidden, outputs));
  torch::NoGradGuard no_grad;  // every step starts as the identity
  out->weight.zero_();
  out->bias.zero_();
}

int64_t CondNetImpl::input_size() const {
  const bool graph = config.variant != Variant::MG;
  const int64_t pose = graph ? kMarkers * config.sgcn_channels : config.layout.nodes * config.layout.c1;
  const int64_t past = config.variant == Variant::STMG ? kMarkers * config.stgcn_channels : kPoseDim * config.history;
  return pose + past + kControlDim * (config.history + 1);
}

torch::Tensor CondNetImpl::forward(const torch::Tensor& x_b1, const Context& ctx, std::optional<LstmState>& state) {
  const int64_t rows = x_b1.size(0);
  auto pose = sgcn ? sgcn->forward(x_b1) : x_b1;
  auto past = stgcn ? stgcn->forward(ctx.history) : ctx.history.reshape({rows, -1});
  auto e = torch::cat({pose, past, ctx.controls}, 1).view({ctx.frames, rows / ctx.frames, -1});
  auto [seq, next] = state ? lstm->forward(e, *state) : lstm->forward(e);
  state = next;
  return out->forward(seq.reshape({rows, config.hidden}));
}

}  // namespace flow::train
