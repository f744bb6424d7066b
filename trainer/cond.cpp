#include "trainer/cond.h"

#include "flow/motion/skeleton.h"

namespace flow::train {

CondNetImpl::CondNetImpl(const CondConfig& config_) : config(config_) {
  const auto& layout = config.layout;
  const Hyperparameters& h = config.hyper;
  if (has_pose_sgcn(config.variant)) sgcn = register_module("sgcn", Sgcn(layout.c1, h.sgcn_channels, h.sgcn_layers));
  if (history_encoder(config.variant, h) == HistoryEncoder::PerStep)
    stgcn =
        register_module("stgcn", Stgcn(h.history, h.stgcn_channels, h.stgcn_layers, temporal_kernel(config.variant)));
  lstm = register_module("lstm", torch::nn::LSTM(torch::nn::LSTMOptions(input_size(), h.hidden)));
  const int64_t outputs = 2 * layout.nodes * layout.c2();
  out = register_module("out", torch::nn::Linear(h.hidden, outputs));
  torch::NoGradGuard no_grad;  // every step starts as the identity
  out->weight.zero_();
  out->bias.zero_();
}

int64_t CondNetImpl::input_size() const { return input_layout(config.variant, config.hyper, config.step).total(); }

torch::Tensor CondNetImpl::forward(const torch::Tensor& x_b1, const Context& ctx, std::optional<LstmState>& state) {
  const int64_t rows = x_b1.size(0);
  auto pose = sgcn ? sgcn->forward(x_b1) : x_b1;
  auto past = stgcn                   ? stgcn->forward(ctx.history)
              : ctx.encoded.defined() ? ctx.encoded
                                      : ctx.history.reshape({rows, -1});
  auto e = torch::cat({pose, past, ctx.controls}, 1).view({ctx.frames, rows / ctx.frames, -1});
  auto [seq, next] = state ? lstm->forward(e, *state) : lstm->forward(e);
  state = next;
  return out->forward(seq.reshape({rows, int64_t(config.hyper.hidden)}));
}

}  // namespace flow::train
