#include "trainer/flow.h"

#include "flow/core/error.h"
#include "flow/motion/skeleton.h"

#include <cmath>

namespace flow::train {

Variant variant_from_name(const std::string& name) {
  if (auto v = parse_variant(name)) return *v;
  throw Error("unknown variant '" + name + "' (expected MG, SMG or STMG)");
}

nlohmann::json hyperparameters_json(const Hyperparameters& c) {
  return {{"K", c.steps},
          {"hidden", c.hidden},
          {"history", c.history},
          {"sgcn_layers", c.sgcn_layers},
          {"sgcn_channels", c.sgcn_channels},
          {"stgcn_layers", c.stgcn_layers},
          {"stgcn_channels", c.stgcn_channels}};
}

FlowConfig config_from_json(Variant variant, const nlohmann::json& j) {
  FlowConfig config{variant, {}};
  Hyperparameters& c = config.hyper;
  try {
    c.steps = j.at("K").get<int>();
    c.hidden = j.at("hidden").get<int>();
    c.history = j.at("history").get<int>();
    c.sgcn_layers = j.at("sgcn_layers").get<int>();
    c.sgcn_channels = j.at("sgcn_channels").get<int>();
    c.stgcn_layers = j.at("stgcn_layers").get<int>();
    c.stgcn_channels = j.at("stgcn_channels").get<int>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("hyperparameters: ") + e.what());
  }
  validate(config);
  return config;
}

void validate(const FlowConfig& config) {
  const Hyperparameters& c = config.hyper;
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw Error("model hyperparameters: " + what);
  };
  require(c.steps >= 1 && c.steps <= 256, "K must be 1..256");
  require(c.hidden >= 1 && c.hidden <= 8192, "hidden must be 1..8192");
  require(c.history >= 1 && c.history <= 1000, "history must be 1..1000");
  if (config.variant != Variant::MG)
    require(c.sgcn_layers >= 1 && c.sgcn_channels >= 1, "SMG/STMG need sgcn_layers >= 1 and sgcn_channels >= 1");
  if (config.variant == Variant::STMG)
    require(c.stgcn_layers >= 1 && c.stgcn_channels >= 1, "STMG needs stgcn_layers >= 1 and stgcn_channels >= 1");
}

StepImpl::StepImpl(const FlowConfig& config, int index) {
  const bool graph = config.variant != Variant::MG;
  const int64_t nodes = graph ? kMarkers : 1, channels = graph ? 3 : kPoseDim;
  layout = coupling_layout(nodes, channels, index);
  actnorm = register_module("actnorm", ActNorm(kPoseDim));
  invconv = register_module("invconv", InvConv(channels, nodes));
  const Hyperparameters& h = config.hyper;
  CondConfig cond_config{config.variant, layout, h.history, h.hidden, h.sgcn_layers, h.sgcn_channels,
                         h.stgcn_layers, h.stgcn_channels};
  cond = register_module("cond", CondNet(cond_config));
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
  validate(config);
  auto list = register_module("steps", torch::nn::ModuleList());
  for (int k = 0; k < config.hyper.steps; ++k) {
    steps.push_back(Step(config, k));
    list->push_back(steps.back());
  }
}

FlowNetImpl::Latent FlowNetImpl::forward(const torch::Tensor& x, const Context& ctx, LstmStates* states) {
  LstmStates fresh(steps.size());
  LstmStates& s = states ? *states : fresh;
  s.resize(steps.size());
  auto z = x;
  auto logdet = torch::zeros({x.size(0)}, x.options());
  for (size_t k = 0; k < steps.size(); ++k) z = steps[k]->forward(z, ctx, s[k], logdet);
  return {z, logdet};
}

torch::Tensor FlowNetImpl::inverse(const torch::Tensor& z, const Context& ctx, LstmStates* states) {
  LstmStates fresh(steps.size());
  LstmStates& s = states ? *states : fresh;
  s.resize(steps.size());
  auto x = z;
  for (size_t k = steps.size(); k-- > 0;) x = steps[k]->inverse(x, ctx, s[k]);
  return x;
}

void FlowNetImpl::request_actnorm_init() {
  for (auto& step : steps) step->actnorm->needs_init = true;
}

torch::Tensor log_likelihood(const FlowNetImpl::Latent& latent) {
  const double log_2pi = std::log(2.0 * M_PI);
  return (-0.5 * latent.z.square() - 0.5 * log_2pi).sum(1) + latent.logdet;
}

}  // namespace flow::train
