#include "trainer/flow.h"

#include "flow/core/error.h"
#include "flow/motion/skeleton.h"

#include <cmath>

namespace flow::train {

Variant variant_from_name(const std::string& name) {
  if (auto v = parse_variant(name)) return *v;
  throw Error("unknown variant '" + name + "' (expected MG, SMG or STMG)");
}

FlowConfig config_from_json(Variant variant, const nlohmann::json& j) {
  return {variant, parse_hyperparameters(variant, j)};
}

torch::Tensor observed_markers(const torch::Tensor& poses, const Normalization& norm) {
  const auto p =
      poses.view({poses.size(0), kMarkers, 3}) * norm.pose_std.view({kMarkers, 3}) + norm.pose_mean.view({kMarkers, 3});
  return p.square().sum(2) >= kMissingMarkerEpsilon;
}

torch::Tensor carried_pose(const Context& ctx, const Normalization& norm) {
  const int64_t rows = ctx.history.size(0);
  const auto mean = norm.pose_mean.view({kMarkers, 3}), std = norm.pose_std.view({kMarkers, 3});
  const auto newest = ctx.newest();
  const auto p = newest.view({rows, kMarkers, 3}) * std + mean;
  const auto c =
      ctx.controls.narrow(1, ctx.controls.size(1) - kControlDim, kControlDim) * norm.control_std + norm.control_mean;
  const auto forward = c.narrow(1, 0, 1), sideways = c.narrow(1, 1, 1), turn = c.narrow(1, 2, 1);  // (M, 1)
  const auto mx = p.select(2, 0) - sideways, my = p.select(2, 1), mz = p.select(2, 2) - forward;   // (M, 21)
  const auto cos_turn = torch::cos(turn), sin_turn = torch::sin(turn);
  const auto carried = torch::stack({cos_turn * mx - sin_turn * mz, my, sin_turn * mx + cos_turn * mz}, 2);
  const auto observed = observed_markers(newest, norm).unsqueeze(2).to(p.dtype());  // (M, 21, 1)
  return ((carried - mean) / std * observed).reshape({rows, kPoseDim});
}

StepImpl::StepImpl(const FlowConfig& config, int index) {
  const int64_t nodes = graph_nodes(config.variant), channels = node_channels(config.variant);
  layout = coupling_layout(nodes, channels, index);
  actnorm = register_module("actnorm", ActNorm(kPoseDim));
  invconv = register_module("invconv", InvConv(channels, nodes));
  cond = register_module("cond", CondNet(CondConfig{config.variant, config.hyper, index, layout}));
}

torch::Tensor StepImpl::forward(const torch::Tensor& x, const Context& ctx, std::optional<LstmState>& state,
                                torch::Tensor& logdet) {
  auto y = invconv->forward(actnorm->forward(x));
  auto [b1, b2] = split_channels(y, layout);
  auto params = affine_params(cond->forward(b1, ctx, state), layout);
  logdet = logdet + (actnorm->logdet() + invconv->logdet()) + coupling_logdet(params);
  return merge_channels(b1, couple(b2, params), layout);
}

torch::Tensor StepImpl::inverse(const torch::Tensor& y, const Context& ctx, std::optional<LstmState>& state) {
  auto [b1, y2] = split_channels(y, layout);
  auto params = affine_params(cond->forward(b1, ctx, state), layout);
  return actnorm->inverse(invconv->inverse(merge_channels(b1, uncouple(y2, params), layout)));
}

FlowNetImpl::FlowNetImpl(const FlowConfig& config_) : config(config_) {
  validate(config.variant, config.hyper);
  const Hyperparameters& h = config.hyper;
  if (history_encoder(config.variant, h) == HistoryEncoder::Shared)
    encoder =
        register_module("encoder", Stgcn(h.history, h.stgcn_channels, h.stgcn_layers, temporal_kernel(config.variant)));
  if (h.predictor > 0) predictor = register_module("predictor", PosePredictor(h.history, h.predictor));
  auto list = register_module("steps", torch::nn::ModuleList());
  for (int k = 0; k < config.hyper.flow_steps; ++k) {
    flow_steps.push_back(Step(config, k));
    list->push_back(flow_steps.back());
  }
}

void FlowNetImpl::set_normalization(const Normalization& n) { norm = n; }

Context FlowNetImpl::encoded(const Context& ctx) {
  Context out = ctx;
  if (encoder) out.encoded = encoder->forward(ctx.history);
  return out;
}

PosePredictorImpl::Affine FlowNetImpl::predict(const Context& ctx) {
  if (!norm.pose_std.defined()) throw Error("a model with the predictor needs its normalization (set_normalization)");
  // It carries the clean newest frame (Context::clean_newest): the engine carries its own last frame,
  // which no frame dropout or noise touches. Carried from the augmented (dropped or noisy) frame, the training
  // NLL lagged far behind the validation NLL (docs/measurements.md).
  return predictor->forward(ctx, carried_pose(ctx, norm));
}

FlowNetImpl::Latent FlowNetImpl::forward(const torch::Tensor& x, const Context& context, LstmStates* states) {
  LstmStates fresh(flow_steps.size());
  LstmStates& s = states ? *states : fresh;
  s.resize(flow_steps.size());
  const Context ctx = encoded(context);
  auto z = x;
  auto logdet = torch::zeros({x.size(0)}, x.options());
  if (predictor) {
    const auto [mean, log_scale] = predict(ctx);
    z = (z - mean) * torch::exp(-log_scale);
    logdet = logdet - log_scale.sum(1);
  }
  for (size_t k = 0; k < flow_steps.size(); ++k) z = flow_steps[k]->forward(z, ctx, s[k], logdet);
  return {z, logdet};
}

torch::Tensor FlowNetImpl::inverse(const torch::Tensor& z, const Context& context, LstmStates* states) {
  LstmStates fresh(flow_steps.size());
  LstmStates& s = states ? *states : fresh;
  s.resize(flow_steps.size());
  const Context ctx = encoded(context);
  auto x = z;
  for (size_t k = flow_steps.size(); k-- > 0;) x = flow_steps[k]->inverse(x, ctx, s[k]);
  if (predictor) {
    const auto [mean, log_scale] = predict(ctx);
    x = x * torch::exp(log_scale) + mean;
  }
  return x;
}

void FlowNetImpl::request_actnorm_init() {
  for (auto& step : flow_steps) step->actnorm->needs_init = true;
}

torch::Tensor log_likelihood(const FlowNetImpl::Latent& latent) {
  const double log_2pi = std::log(2.0 * M_PI);
  return (-0.5 * latent.z.square() - 0.5 * log_2pi).sum(1) + latent.logdet;
}

}  // namespace flow::train
