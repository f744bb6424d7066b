// cond.h — the conditioning network of one flow step (docs/model.md, "Conditioning network"):
// e_t = [x_b1 | SGCN(x_b1)] ++ [flatten(H_t) | E(H_t)] ++ flatten(C_t), then an LSTM over the frames of
// a window, then a zero-initialized linear layer giving the coupling's [raw_s, b]. E(H_t) is the model's
// shared history encoder (computed once by the flow, Context::encoded) or, in per-step STMG models, the
// step's own ST-GCN.
#pragma once
#include "flow/model/flow_model.h"
#include "trainer/coupling.h"
#include "trainer/sgcn.h"
#include "trainer/stgcn.h"

#include <optional>

namespace flow::train {

using flow::Variant;  // the engine's: one list of variants for both sides

// The context of M = T·B frames, time-major (row t·B + b is frame t of sequence b).
struct Context {
  torch::Tensor history;   // (M, T_h, 63) standardized poses, oldest first
  torch::Tensor controls;  // (M, 3·(T_h+1)) standardized controls, frame-major, oldest first
  int64_t frames = 1;      // T; the batch is M / T
  torch::Tensor encoded;   // (M, 21·F_p): the shared history encoder's output (set by the flow)
  // (M, 63) the newest history frame as the engine would see it: its missing markers masked, no frame
  // dropout, no noise (undefined: the history's own newest frame). What the pose predictor and the
  // planted-foot losses carry into frame t, so that training's data dropout regularizes what conditions
  // the flow without moving what the predictor starts from.
  torch::Tensor clean_newest;
  torch::Tensor newest() const { return clean_newest.defined() ? clean_newest : history.select(1, -1); }  // (M, 63)
};

// The standardization, which carried_pose needs to carry raw positions (each a 1-D float tensor).
struct Normalization {
  torch::Tensor pose_mean, pose_std, control_mean, control_std;  // (63), (63), (3), (3)
};

using LstmState = std::tuple<torch::Tensor, torch::Tensor>;  // (h, c), each (1, B, H)

struct CondConfig {
  Variant variant = Variant::MG;
  Hyperparameters hyper;
  int step = 0;  // k: its coupling split
  CouplingLayout layout;
};

struct CondNetImpl : torch::nn::Module {
  explicit CondNetImpl(const CondConfig& config);

  int64_t input_size() const;  // E

  // x_b1 (M, G·c1) -> h (M, 2·G·c2). The LSTM runs over the T frames of ctx; `state` is the state
  // before the first of them (nullopt: zeros) and is replaced by the state after the last.
  torch::Tensor forward(const torch::Tensor& x_b1, const Context& ctx, std::optional<LstmState>& state);

  CondConfig config;
  Sgcn sgcn{nullptr};
  Stgcn stgcn{nullptr};
  torch::nn::LSTM lstm{nullptr};
  torch::nn::Linear out{nullptr};
};
TORCH_MODULE(CondNet);

}  // namespace flow::train
