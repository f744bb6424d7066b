// flow_model.h — the flowstep normalizing flow: MG, SMG and STMG as one model type (docs/model.md).
//
// z = f(x | context) is K steps of ActNorm -> invertible 1x1 -> affine coupling. The variants
// differ only in which blocks the conditioning network has (contract.h; Conditioner below):
//   MG    LSTM([x_b1, flatten(H_t), flatten(C_t)])               pose = 1 node x 63 channels
//   SMG   LSTM([SGCN(x_b1), E(H_t), flatten(C_t)])                pose = 21 nodes x 3 channels
//   STMG  LSTM([SGCN(x_b1), E(H_t), flatten(C_t)])
// E is the model's one history encoder, computed once per frame and read by every step: an ST-GCN
// for STMG, the same blocks with temporal kernel 1 (a graph network per frame) for SMG; SMG may also
// read the raw history and STMG have one ST-GCN per step (contract.h HistoryEncoder).
// The optional pose predictor (Hyperparameters::predictor) is a learnt affine below the steps.
//
// Running it: the model is read-only; a FlowState holds the carried LSTM state of B sequences (one
// per column) and a FlowWorkspace the scratch for up to max_batch columns. After make_*, forward and
// inverse never allocate. Both advance the LSTM states identically (the conditioning only sees x_b1,
// which the coupling passes through), so a generator can score what it generates.
//
// Contents:  variants and hyperparameters · the model · state and workspace · forward / inverse
#pragma once
#include "flow/model/contract.h"
#include "flow/model/layers/actnorm.h"
#include "flow/model/layers/coupling.h"
#include "flow/model/layers/invconv.h"
#include "flow/model/layers/linear.h"
#include "flow/model/layers/lstm.h"
#include "flow/model/layers/predictor.h"
#include "flow/model/layers/sgcn.h"
#include "flow/model/layers/stgcn.h"
#include "flow/motion/graph.h"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace flow {

// ---------------------------------------------------------------- the model
struct Normalization {
  Eigen::VectorXf pose_mean, pose_std;        // kPoseDim
  Eigen::VectorXf control_mean, control_std;  // kControlDim
};

// steps.{k}.cond: the blocks a variant does not have are empty.
struct Conditioner {
  Sgcn sgcn;    // SMG, STMG: over x_b1
  Stgcn stgcn;  // HistoryEncoder::PerStep only: this step's own ST-GCN over the history
  Lstm lstm;
  Linear out;  // H -> 2 * N * c2: [raw_s, b]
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
  std::vector<FlowStep> flow_steps;    // K
  Stgcn encoder;                       // HistoryEncoder::Shared: "encoder.*", read by every step
  PosePredictor predictor;             // hyper.predictor > 0: "predictor.*", below the steps
  Partition partition;                 // ST-GCN spatial partition (graph variants)

  Normalization norm;
  float fps = 20.0f;
  Eigen::VectorXf bone_lengths;   // kBones mean bone lengths, metres (bone b ends at marker b+1)
  Eigen::MatrixXf seed_poses;     // kPoseDim x S raw body-frame features of a real clip, S >= T_h
  Eigen::MatrixXf seed_controls;  // kControlDim x S
  std::string training = "{}";    // JSON: data source, license, train_steps, final NLL, command
  std::string license;

  int history() const { return hyper.history; }
  int history_rows() const { return kPoseDim * hyper.history; }           // flatten(H_t)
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
//         makes the couplings' scale and bias directly, so its rounding reaches the likelihood
//         unfiltered; it stays float16, for a small share of the bytes (docs/measurements.md).
// The pose predictor's two layers follow the output layers (F16 under I8).
void set_weight_format(FlowModel& model, WeightFormat format);
WeightFormat weight_format(const FlowModel& model);  // the LSTMs' (F32 when they differ or no steps)
std::optional<WeightFormat> parse_weight_format(std::string_view name);  // "f32", "f16", "int8"

// ---------------------------------------------------------------- state and workspace
// The history encoder's results for the window each column saw last, and that window, so that the
// next window, slid by one frame, costs a fraction of a new one (stgcn.h, StgcnCache). Only an
// optimization: a column's window is compared with the last one on every call.
struct HistoryWindows {
  std::vector<StgcnCache> caches;    // Shared: one; PerStep: one per flow step; Raw: none
  Eigen::MatrixXf last;              // history_rows x B
  std::vector<uint8_t> seen;         // per column: `last` holds its last window
  std::vector<WindowChange> change;  // per column, this call's window against the last
};

struct FlowState {
  std::vector<LstmState> lstm;  // one per flow step, H x B
  HistoryWindows windows;       // models with a history graph network
  int batch() const { return lstm.empty() ? 0 : int(lstm[0].h.cols()); }
};
FlowState make_flow_state(const FlowModel& model, int batch);
void reset(FlowState& state);  // every sequence starts again (LSTM state zero, no ST-GCN cache)

struct FlowWorkspace {
  int max_batch = 0;
  Buffer x, rotated, logdet, pass_through, lstm_input, gates, coupling;
  Buffer carried;          // kPoseDim x B: the predictor's carried pose
  Buffer mean, log_scale;  // kPoseDim x B: the predictor's affine
  PredictorScratch predictor;
  Buffer encoded;  // the shared encoder's output, (N F_p) x B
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
// one frame and fill log_likelihood for the x they saw or made. The predictor's log-determinant is
// -Σ s, so the likelihood is that of x itself.
using ConstMatrixRef = const Eigen::Ref<const Eigen::MatrixXf>&;
void forward(const FlowModel& model, ConstMatrixRef x, ConstMatrixRef history, ConstMatrixRef controls,
             FlowState& state, FlowWorkspace& work, Eigen::Ref<Eigen::MatrixXf> z,
             Eigen::Ref<Eigen::VectorXf> log_likelihood);
void inverse(const FlowModel& model, ConstMatrixRef z, ConstMatrixRef history, ConstMatrixRef controls,
             FlowState& state, FlowWorkspace& work, Eigen::Ref<Eigen::MatrixXf> x,
             Eigen::Ref<Eigen::VectorXf> log_likelihood);

// The previous pose carried into this frame, standardized (kPoseDim x B), the pose predictor's input:
// each marker of the last history frame carried into frame t's body frame by c_t (the last control of
// C_t): R_y(-turn) (p - (sideways, 0, forward)), a planted foot's position in the new frame. Zero for a
// marker missing there (its raw position within kMissingMarkerEpsilon of the origin, squared: how a
// zeroed marker reads back).
constexpr float kMissingMarkerEpsilon = 1e-10f;
void carried_pose(const FlowModel& model, ConstMatrixRef history, ConstMatrixRef controls,
                  Eigen::Ref<Eigen::MatrixXf> carried);

}  // namespace flow
