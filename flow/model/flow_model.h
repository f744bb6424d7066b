// flow_model.h — the flowstep normalizing flow: MG, SMG and STMG as one model type (docs/model.md).
//
// z = f(x | context) is K steps of ActNorm -> invertible 1x1 -> affine coupling. The variants differ
// only in which blocks the coupling's conditioning network has (Conditioner below):
//   MG    LSTM([x_b1, flatten(H_t), flatten(C_t)])           pose = 1 node x 63 channels
//   SMG   LSTM([SGCN(x_b1), flatten(H_t), flatten(C_t)])      pose = 21 nodes x 3 channels
//   STMG  LSTM([SGCN(x_b1), STGCN(H_t), flatten(C_t)])
//
// Running it: the model is read-only; a FlowState holds the carried LSTM state of B sequences (one
// per column) and a FlowWorkspace the scratch for up to max_batch columns. After make_*, forward and
// inverse never allocate. Both advance the LSTM states identically (the conditioning only sees x_b1,
// which the coupling passes through), so a generator can score what it generates.
//
// Contents:  variants and hyperparameters · the model · state and workspace · forward / inverse
#pragma once
#include "flow/motion/graph.h"
#include "flow/model/layers/actnorm.h"
#include "flow/model/layers/coupling.h"
#include "flow/model/layers/invconv.h"
#include "flow/model/layers/linear.h"
#include "flow/model/layers/lstm.h"
#include "flow/model/layers/sgcn.h"
#include "flow/model/layers/stgcn.h"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace flow {

// ---------------------------------------------------------------- variants and hyperparameters
enum class Variant { MG, SMG, STMG };
const char* variant_name(Variant variant);                   // "MG", "SMG", "STMG"
std::optional<Variant> parse_variant(std::string_view name);

struct Hyperparameters {
  int steps = 8;            // K
  int hidden = 128;         // LSTM units H
  int history = 10;         // T_h frames of context
  int sgcn_layers = 2;      // L_g (SMG, STMG)
  int sgcn_channels = 16;   // F_g
  int stgcn_layers = 2;     // L_p (STMG)
  int stgcn_channels = 8;   // F_p
};

// The shipped sizes, chosen for comparable parameter counts (~3.4 M each, ~13.5 MB as float32):
//   MG   K=8, H=128                  LSTM input 31|32 + 630 + 33
//   SMG  K=8, H=96,  F_g=16, L_g=2   LSTM input 336 + 630 + 33
//   STMG K=8, H=144, F_g=16, L_g=2, F_p=8, L_p=2   LSTM input 336 + 168 + 33
// STMG's history goes through a small ST-GCN instead of 630 raw numbers, which buys it a wider LSTM
// for the same bytes; F_p stays small because the ST-GCN is recomputed over the window every frame.
Hyperparameters default_hyperparameters(Variant variant);

// ---------------------------------------------------------------- the model
struct Normalization {
  Eigen::VectorXf pose_mean, pose_std;        // kPoseDim
  Eigen::VectorXf control_mean, control_std;  // kControlDim
};

// steps.{k}.cond: the blocks a variant does not have are empty.
struct Conditioner {
  Sgcn sgcn;    // SMG, STMG: over x_b1
  Stgcn stgcn;  // STMG: over the history
  Lstm lstm;
  Linear out;   // H -> 2 * N * c2: [raw_s, b]
};

struct FlowStep {
  ActNorm actnorm;
  InvConv invconv;
  Coupling coupling;
  Conditioner cond;
};

struct FlowModel {
  Variant variant = Variant::MG;
  Hyperparameters hyper;
  int nodes = 1, channels = kPoseDim;  // the pose as a graph: MG 1 x 63, SMG/STMG 21 x 3
  std::vector<FlowStep> steps;
  Partition partition;                 // ST-GCN spatial partition (graph variants)

  Normalization norm;
  float fps = 20.0f;
  Eigen::VectorXf bone_lengths;        // kBones mean bone lengths, metres (bone b ends at marker b+1)
  Eigen::MatrixXf seed_poses;          // kPoseDim x S raw body-frame features of a real clip, S >= T_h
  Eigen::MatrixXf seed_controls;       // kControlDim x S
  std::string training = "{}";         // JSON: data source, license, steps, final NLL, command
  std::string license;

  int history() const { return hyper.history; }
  int history_rows() const { return kPoseDim * hyper.history; }          // flatten(H_t)
  int control_rows() const { return kControlDim * (hyper.history + 1); }  // flatten(C_t)
};

// The model of that shape with identity steps (zero output layers), unit normalization, no seed.
// Throws flow::Error for hyperparameters out of range.
FlowModel make_flow_model(Variant variant, const Hyperparameters& hyper);
void prepare(FlowModel& model);  // recompute the derived buffers after changing weights

// Every weight tensor, named and shaped as in the model file (not norm.* / seed.*).
Parameters list_parameters(FlowModel& model);
int64_t parameter_count(const FlowModel& model);
int64_t frame_weight_bytes(const FlowModel& model);  // bytes of weights one frame reads, either way

// The format of every conditioner's LSTM and output weights, ~96 % of a frame's bytes: rounds them
// to its grid (back to F32 keeps the rounded values). A single column then reads their packed copies;
// batches read the float32 matrices, which hold the same values.
//   F16   both float16: half the bytes of F32
//   I8    the LSTM int8 with per-row scales, the output layer float16: ~0.27 of F32. The output layer
//         makes the couplings' scale and bias directly; as int8 it cost the shipped STMG 0.46 nats per
//         frame of likelihood instead of 0.03 (on training-split clips), for 2 % of the bytes.
void set_weight_format(FlowModel& model, WeightFormat format);
WeightFormat weight_format(const FlowModel& model);  // the LSTMs' (F32 when they differ or no steps)
std::optional<WeightFormat> parse_weight_format(std::string_view name);  // "f32", "f16", "int8"

// ---------------------------------------------------------------- state and workspace
// STMG: each step's ST-GCN results for the window each column saw last, and that window, so that
// the next window, slid by one frame, costs a fraction of a new one (stgcn.h, StgcnCache). Only an
// optimization: a column's window is compared with the last one on every call.
struct HistoryWindows {
  std::vector<StgcnCache> steps;     // one per flow step
  Eigen::MatrixXf last;              // history_rows x B
  std::vector<uint8_t> seen;         // per column: `last` holds its last window
  std::vector<WindowChange> change;  // per column, this call's window against the last
};

struct FlowState {
  std::vector<LstmState> steps;  // one per flow step, H x B
  HistoryWindows windows;        // STMG only
  int batch() const { return steps.empty() ? 0 : int(steps[0].h.cols()); }
};
FlowState make_flow_state(const FlowModel& model, int batch);
void reset(FlowState& state);  // every sequence starts again (LSTM state zero, no ST-GCN cache)

struct FlowWorkspace {
  int max_batch = 0;
  Buffer x, rotated, logdet, pass_through, lstm_input, gates, coupling;
  SgcnScratch sgcn;
  StgcnScratch stgcn;
};
FlowWorkspace make_flow_workspace(const FlowModel& model, int max_batch);

// ---------------------------------------------------------------- forward / inverse
// For B columns (B <= work.max_batch, B == state.batch()), all standardized:
//   x, z              kPoseDim x B
//   history           history_rows() x B, flatten(H_t) per column (oldest frame first), contiguous
//   controls          control_rows() x B, flatten(C_t)
//   log_likelihood    B: log p(x | context) = log N(z; 0, I) + Σ logdet, nats, standardized units
// forward maps x -> z; inverse maps z -> x (to sample, z ~ N(0, τ² I)); both advance `state` by
// one frame and fill log_likelihood for the x they saw or made.
using ConstMatrixRef = const Eigen::Ref<const Eigen::MatrixXf>&;
void forward(const FlowModel& model, ConstMatrixRef x, ConstMatrixRef history, ConstMatrixRef controls,
             FlowState& state, FlowWorkspace& work, Eigen::Ref<Eigen::MatrixXf> z,
             Eigen::Ref<Eigen::VectorXf> log_likelihood);
void inverse(const FlowModel& model, ConstMatrixRef z, ConstMatrixRef history, ConstMatrixRef controls,
             FlowState& state, FlowWorkspace& work, Eigen::Ref<Eigen::MatrixXf> x,
             Eigen::Ref<Eigen::VectorXf> log_likelihood);

}  // namespace flow
