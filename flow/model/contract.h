// contract.h — the model contract, written once for the engine (flow/model) and the trainer (trainer/):
// the variants, their hyperparameters (JSON keys, defaults, ranges), which conditioning blocks a variant
// has, the coupling split and the layout of each step's LSTM input. docs/model.md is its prose.
//
// Contents:  variants · hyperparameters · blocks and layout · JSON
#pragma once
#include <nlohmann/json_fwd.hpp>

#include <optional>
#include <string_view>

namespace flow {

// ---------------------------------------------------------------- variants
enum class Variant { MG, SMG, STMG };
const char* variant_name(Variant variant);  // "MG", "SMG", "STMG"
std::optional<Variant> parse_variant(std::string_view name);

// How each step's LSTM sees the history H_t (T_h past poses):
//   Raw      the 63 T_h standardized numbers (MoGlow; SMG with --encoder raw)
//   PerStep  every step its own ST-GCN over H_t (STMG with --encoder per_step: K networks on one input)
//   Shared   one graph network over H_t per model, computed once per frame, its output in every
//            step's input: STMG an ST-GCN (temporal kernel 3), SMG the same blocks with temporal
//            kernel 1, i.e. a spatial graph network frame by frame and a readout over the T_h frames
enum class HistoryEncoder { Raw, PerStep, Shared };
const char* encoder_name(HistoryEncoder encoder);  // "raw", "per_step", "shared"

// The pose predictor (beyond the paper; Hyperparameters::predictor > 0): one conditional affine below
// the flow, x' = (x - mu) * exp(-s), mu and s per coordinate from a small network over the context and
// the previous pose carried into frame t by c_t (flow_model.h carried_pose): mu can carry a planted
// foot by the controls and leave a swinging one absolute, and s can make a planted foot's distribution
// narrow. Exact, with log-determinant -sum(s) (docs/model.md).
constexpr int kPredictorOutputs = 3 * 63;      // [u, a, raw_s] per coordinate: mu = u * carried + a
constexpr float kPredictorMaxLogScale = 5.0f;  // s = 5 tanh(raw_s / 5): the residual's scale within e^±5
// Its input e = [flatten(H_t), flatten(C_t), carried]: 63 T_h + 3 (T_h + 1) + 63 numbers.
int predictor_inputs(int history);

// ---------------------------------------------------------------- hyperparameters
struct Hyperparameters {
  int flow_steps = 8;                               // K
  int hidden = 128;                                 // LSTM units H
  int history = 10;                                 // T_h frames of context
  int sgcn_layers = 2;                              // L_g: the S-GCN over x_b1 (SMG, STMG)
  int sgcn_channels = 16;                           // F_g
  int stgcn_layers = 2;                             // L_p: the history's graph network (SMG and STMG when not Raw)
  int stgcn_channels = 16;                          // F_p
  HistoryEncoder encoder = HistoryEncoder::Shared;  // SMG and STMG; MG's history is always raw
  int predictor = 0;  // the pose predictor's hidden width (0: none; beyond the paper, below)
};

// The shipped sizes: MG K=8, H=128 on raw history; SMG and STMG K=8, H=128, F_g=16, L_g=2 and a shared
// history encoder of L_p=2 blocks of F_p=16 (the paper's models).
// The encoder a model has: hyper.encoder for SMG and STMG, Raw for MG whatever it says.
HistoryEncoder history_encoder(Variant variant, const Hyperparameters& hyper);
Hyperparameters default_hyperparameters(Variant variant);

// Throws flow::Error naming the hyperparameter, its value and its range, or a variant/encoder mismatch.
void validate(Variant variant, const Hyperparameters& hyper);

// ---------------------------------------------------------------- blocks and layout
bool has_pose_sgcn(Variant variant);   // S-GCN over each step's x_b1
int temporal_kernel(Variant variant);  // the history encoder's temporal kernel: STMG 3, SMG 1
int graph_nodes(Variant variant);      // the pose as a graph: MG 1 node x 63 channels, SMG/STMG 21 x 3
int node_channels(Variant variant);
// The coupling split of step k: c1 = floor(C/2) for even k, C - floor(C/2) for odd k (alternating).
int coupling_c1(int channels, int step);

// Step k's LSTM input e_t: the pass-through part (x_b1 or SGCN(x_b1)), the history part (raw, per-step or
// shared encoder output) and flatten(C_t), in that order.
struct InputLayout {
  int pass_through = 0, history = 0, controls = 0;
  int total() const { return pass_through + history + controls; }
};
InputLayout input_layout(Variant variant, const Hyperparameters& hyper, int step);

// ---------------------------------------------------------------- JSON
// The model file's `hyperparameters` metadata (and the trainer's checkpoints). Keys: K, hidden, history,
// sgcn_layers, sgcn_channels, stgcn_layers, stgcn_channels (integers), encoder ("raw" | "per_step" |
// "shared"), and optionally predictor (an integer; absent, 0). A "shift" other than false names the
// pose shift, which flowstep 0.8.0 had and this build does not: an error saying so.
// parse throws flow::Error("hyperparameters: ...").
nlohmann::json hyperparameters_json(Variant variant, const Hyperparameters& hyper);  // the encoder it has
Hyperparameters parse_hyperparameters(Variant variant, const nlohmann::json& j);

}  // namespace flow
