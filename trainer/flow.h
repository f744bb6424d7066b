// flow.h — the K flow steps of docs/model.md for the three variants (MG, SMG, STMG), in libtorch.
// Parameter names are the model file's tensor names ("steps.3.cond.lstm.weight_ih_l0"), so export
// is a plain copy of named_parameters() and the buffers P and sign_s.
//
// All frames of a window are processed together (time-major rows, see cond.h Context); only the
// LSTM recurrence inside each step is sequential.
#pragma once
#include "trainer/actnorm.h"
#include "trainer/cond.h"
#include "trainer/invconv.h"
#include "trainer/predictor.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace flow::train {

// The engine's variant and hyperparameters (flow/model/contract.h): one definition for both sides.
struct FlowConfig {
  Variant variant = Variant::MG;
  Hyperparameters hyper = default_hyperparameters(Variant::MG);
};

Variant variant_from_name(const std::string& name);  // throws flow::Error unless MG, SMG or STMG
// The model file's `hyperparameters` JSON (contract.h parse_hyperparameters); throws flow::Error.
FlowConfig config_from_json(Variant variant, const nlohmann::json& hyperparameters);

// The last history frame (Context::newest) carried into frame t's body frame by c_t, standardized,
// (M, 63); zero for markers missing there (flow/model/flow_model.h carried_pose, the engine's twin).
torch::Tensor carried_pose(const Context& ctx, const Normalization& norm);

// (M, 21) bool: the markers of standardized poses (M, 63) that are observed, by the engine's rule (raw
// position off the origin: flow_model.h kMissingMarkerEpsilon).
torch::Tensor observed_markers(const torch::Tensor& poses, const Normalization& norm);

using LstmStates = std::vector<std::optional<LstmState>>;  // one per step; nullopt = zeros

struct StepImpl : torch::nn::Module {
  StepImpl(const FlowConfig& config, int index);
  // x (M, 63) -> y; adds this step's log-determinant (M) to logdet.
  torch::Tensor forward(const torch::Tensor& x, const Context& ctx, std::optional<LstmState>& state,
                        torch::Tensor& logdet);
  torch::Tensor inverse(const torch::Tensor& y, const Context& ctx, std::optional<LstmState>& state);

  CouplingLayout layout;
  ActNorm actnorm{nullptr};
  InvConv invconv{nullptr};
  CondNet cond{nullptr};
};
TORCH_MODULE(Step);

struct FlowNetImpl : torch::nn::Module {
  explicit FlowNetImpl(const FlowConfig& config);

  // Needed before forward/inverse with the predictor (the training data's, or a model file's).
  void set_normalization(const Normalization& norm);

  struct Latent {
    torch::Tensor z;       // (M, 63)
    torch::Tensor logdet;  // (M)
  };
  // x (M, 63) standardized poses of the frames of ctx -> z. `states` (K entries) carry the LSTM
  // states across calls; null: every step starts from zeros.
  Latent forward(const torch::Tensor& x, const Context& ctx, LstmStates* states = nullptr);
  torch::Tensor inverse(const torch::Tensor& z, const Context& ctx, LstmStates* states = nullptr);

  // ActNorm's data-dependent initialization: the next forward() initializes every step in turn.
  void request_actnorm_init();

  FlowConfig config;
  Stgcn encoder{nullptr};            // HistoryEncoder::Shared: "encoder.*"
  PosePredictor predictor{nullptr};  // hyper.predictor > 0: "predictor.*"
  std::vector<Step> flow_steps;      // K
  Normalization norm;

 private:
  Context encoded(const Context& ctx);  // ctx with the shared encoder's output
  PosePredictorImpl::Affine predict(const Context& ctx);
};
TORCH_MODULE(FlowNet);

// log p(x | context) per frame (M): Σ_i (-z_i²/2 - ½ log 2π) + logdet, nats.
torch::Tensor log_likelihood(const FlowNetImpl::Latent& latent);

}  // namespace flow::train
