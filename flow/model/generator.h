// generator.h — the streaming generator: a FlowModel run autoregressively over B sequences at once.
//
// Per sequence (column b) it keeps the context windows, the world root, a marker mask, an Rng and
// a divergence flag. Seeded with T_h raw body-frame poses and their controls, each step takes one
// raw control per sequence (features.h units: metres and radians per frame), samples
// z ~ N(0, τ² I), inverts the flow and appends the pose to the history.
//   - Missing markers: every pose entering the history (seed or generated) has its masked markers
//     set to (0, 0, 0) in the body frame before standardization (docs/model.md, "Data"), so their
//     standardized value is -mean/std. Generated poses themselves are complete. A mask change
//     applies to poses entering from then on.
//   - Divergence: a generated pose with NaN/Inf or a bone longer than bone_ratio_limit times (or
//     shorter than 1/bone_ratio_limit of) the model's bone length marks its sequence diverged: it
//     stops advancing and keeps its last good pose until restart().
//   - Determinism: sequence b draws only from its own Rng, so a sequence gives the same frames
//     whether it runs alone or in a batch (up to the float rounding of batched products).
// Windows slide (shift by one frame) instead of wrapping around: the flow reads each sequence's
// history as one contiguous block, and moving 2.5 KB per frame is nothing next to the weights read.
// Nothing is allocated after make_generator.
//
// Contents:  options and state · seeding · stepping · scoring (teacher forcing)
#pragma once
#include "flow/core/rng.h"
#include "flow/model/flow_model.h"
#include "flow/model/marker_set.h"
#include "flow/motion/features.h"
#include "flow/motion/foot_lock.h"
#include "flow/motion/root_follow.h"

#include <cstdint>
#include <vector>

namespace flow {

// ---------------------------------------------------------------- options and state
struct GeneratorOptions {
  float temperature = 1.0f;       // τ: z ~ N(0, τ² I); 0 gives z = 0 and draws nothing
  float bone_ratio_limit = 3.0f;  // the divergence guard's bound on length / model length
  // Root motion (root_follow.h; beyond the paper): each sequence's root follows its planted heels near
  // the root its controls move exactly, the lag fed back into the controls the model sees, and the
  // history's controls are the root's actual steps. Off: the root integrates the controls exactly.
  bool follow_feet = false;
  RootFollowOptions follow;
};

struct Generator {
  const FlowModel* model = nullptr;
  GeneratorOptions options;
  int batch = 0;
  FlowState state;
  FlowWorkspace work;

  // Context, standardized, one column per sequence (the layouts forward/inverse take).
  Eigen::MatrixXf history;   // history_rows() x B: [x_{t-T_h} ... x_{t-1}]
  Eigen::MatrixXf controls;  // control_rows() x B: [c_{t-T_h} ... c_t], the last slot is this frame's

  // This frame, per column.
  Eigen::MatrixXf z, x;            // kPoseDim x B: latent and standardized pose
  Eigen::MatrixXf control;         // kControlDim x B: its raw controls as the model saw them
  Eigen::MatrixXf pose;            // kPoseDim x B: raw body-frame pose (the last good one if diverged)
  Eigen::MatrixXf last_pose;       // kPoseDim x B: the newest committed pose of each sequence
  Eigen::MatrixXf world;           // kPoseDim x B: `pose` placed at `root`
  Eigen::VectorXf log_likelihood;  // B: log p(pose | context), nats in standardized units; NaN if diverged

  // Per sequence.
  std::vector<RootState> root;      // the world root of the newest pose
  std::vector<RootState> upcoming;  // the root this frame is shown at (set by sample_frame)
  std::vector<RootFollow> follow;   // used while options.follow_feet (set_follow_feet switches it)
  Eigen::MatrixXf command;          // kControlDim x B: the caller's controls this frame (before feedback)
  std::vector<MarkerMask> missing;
  std::vector<Rng> rng;
  std::vector<int> frames;        // frames generated since the seed
  std::vector<int> diverged_at;   // the generated frame that diverged, or -1
  Eigen::MatrixXf seed_poses;     // (kPoseDim * T_h) x B raw, kept for restart()
  Eigen::MatrixXf seed_controls;  // (kControlDim * T_h) x B raw
  std::vector<RootState> seed_root;
  std::vector<uint64_t> seed;

  bool diverged(int column) const { return diverged_at[size_t(column)] >= 0; }
};

// `model` must outlive the generator. Every sequence starts from the model's bundled seed (or, for a
// model without one, standing still in its mean pose), sequence b with Rng seed b.
Generator make_generator(const FlowModel& model, int batch, const GeneratorOptions& options = {});

// ---------------------------------------------------------------- seeding
// Sequence `column` starts over from T_h raw body-frame poses (kPoseDim x T_h) and their controls
// (kControlDim x T_h), the first seed pose standing at `root` (features.h); its Rng from `seed`.
// Throws flow::Error on a wrong shape or non-finite values.
void start(Generator& gen, int column, const Eigen::Ref<const Eigen::MatrixXf>& poses,
           const Eigen::Ref<const Eigen::MatrixXf>& controls, const RootState& root, uint64_t seed);
void start_from_model_seed(Generator& gen, int column, uint64_t seed);  // its first T_h frames, root 0
void restart(Generator& gen, int column, uint64_t seed);                // the same seed poses; clears divergence
void set_missing(Generator& gen, int column, const MarkerMask& missing);
// Root motion on or off for every sequence from the next frame (GeneratorOptions::follow_feet); switching
// on starts each sequence's simulated root where its root is.
void set_follow_feet(Generator& gen, bool on);

// ---------------------------------------------------------------- stepping
// One frame for every sequence; `controls` is kControlDim x B, raw per-frame units. Diverged
// sequences are computed with the batch but do not advance.
void step(Generator& gen, const Eigen::Ref<const Eigen::MatrixXf>& controls);

// step() in two halves, for generation conditioned on observations (reconstruct.h):
// sample_frame fills z, x, pose and log_likelihood of the new frame; the caller may overwrite
// columns of `pose`; commit_frame guards, appends `pose` (masked) to the history, advances the root.
void sample_frame(Generator& gen, const Eigen::Ref<const Eigen::MatrixXf>& controls);
void commit_frame(Generator& gen);

// Between the two halves: the sampled pose of sequence `column` placed at `root`, its feet locked
// there (foot_lock.h) and carried back into the body frame, so that the locked pose is what joins
// the history (beyond the paper: the model then conditions on planted feet, and its own samples
// slide less). `root` is where the caller shows the frame: next_root for the generator's own.
// A diverged sequence or a non-finite sample is left alone (the lock does not see it).
RootState next_root(const Generator& gen, int column);  // the root commit_frame will advance to (upcoming)
void lock_sampled_feet(Generator& gen, int column, FootLock& lock, const RootState& root);

// step() with every sequence's feet locked at its own next root: one FootLock per column, or
// none for the raw step. (The viewer keeps the three calls: it locks at the root it drives.)
void step(Generator& gen, const Eigen::Ref<const Eigen::MatrixXf>& controls, std::vector<FootLock>& locks);

// ---------------------------------------------------------------- scoring
// Teacher forcing: log p(x_t | context) of every frame t >= T_h of each clip (NaN before), in nats
// in standardized units, with `missing` applied to the history. Clips run as columns of one batch.
// Throws flow::Error if a clip has no more than T_h frames.
std::vector<Eigen::VectorXf> score(const FlowModel& model, const std::vector<Features>& clips,
                                   const MarkerMask& missing = {});

}  // namespace flow
