// walk_check.h — does a model walk? The shipped models' acceptance check, on top of an evaluation:
//   test-split walks   every test clip whose name says "walk", generated with a complete past from
//                      its own first frames and driven by its own controls (evaluation.h's
//                      "generation/<model>/complete" row, every seed): bone-length RMSE under 3 cm
//                      against the clip's own skeleton, footsteps per second within ±30 % of the
//                      clip's own, foot skating (the heels' median contact speed, foot_contact.h)
//                      at most 1.5x the clip's own, and no divergence
//   constant commands  60 s from the model's bundled seed with constant controls (a straight walk at
//                      1.3 m/s, a circle at 1.2 m/s and 30°/s): the hips' speed over the ground
//                      within ±20 % of the command
// The hips are a marker the model generates (relative to its root), so their speed measures the
// motion, not just the integrated controls.
//
// Its report section and JSON are written by report.h.
//
// Contents:  limits · results · running
#pragma once
#include "flow/eval/evaluation.h"

#include <string>
#include <vector>

namespace flow {

// ---------------------------------------------------------------- limits
struct WalkLimits {
  double bone_rmse_m = 0.03;    // largest bone-length RMSE
  double footstep_ratio = 0.3;  // |steps per second / the clip's − 1| at most this
  double skate_ratio = 1.5;     // foot skating / the clip's at most this
  double speed_ratio = 0.2;     // |hips speed / commanded speed − 1| at most this
  double constant_seconds = 60;
};

// ---------------------------------------------------------------- results
struct WalkClipCheck {
  int clip = 0, seed = 0;
  double bone_rmse_m = 0, steps_per_s = 0, truth_steps_per_s = 0;
  double skate_mps = 0, truth_skate_mps = 0;  // NaN where the heels never touch
  bool diverged = false;
  bool bones_ok = false, steps_ok = false, skate_ok = false;
  bool passed() const { return bones_ok && steps_ok && skate_ok && !diverged; }
};

struct ConstantCommand {
  std::string name;  // "straight", "circle"
  float forward_mps = 0, sideways_mps = 0, turn_dps = 0;
};
const std::vector<ConstantCommand>& constant_commands();  // the two of the acceptance check

struct ConstantRun {
  ConstantCommand command;
  int seed = 0;
  double hips_speed_mps = 0;  // mean over 1 s chords of the hips' horizontal path
  int diverged_at = -1;       // generated frame, or -1
  bool speed_ok = false;
  bool passed() const { return speed_ok && diverged_at < 0; }
};

struct ModelWalkCheck {
  int model = 0;                       // into Evaluation::models
  std::vector<WalkClipCheck> clips;    // every walk clip, every seed
  std::vector<ConstantRun> constants;  // every command, every seed
  int passed_clips() const;
  int passed_constants() const;
};

struct WalkCheck {
  WalkLimits limits;
  std::vector<int> walk_clips;  // into Evaluation::clips
  std::vector<ModelWalkCheck> models;
  bool all_passed() const;
};

// ---------------------------------------------------------------- running
// From a finished evaluation (its complete-generation rows and ground truth) plus the constant-command
// runs, at the evaluation's temperature and seeds. Throws flow::Error if the evaluation has no
// complete-generation rows.
WalkCheck check_walks(const Evaluation& eval, const WalkLimits& limits = {});

// One constant-command run from the model's seed.
ConstantRun run_constant(const FlowModel& model, const ConstantCommand& command, double seconds, int seed,
                         float temperature, const WalkLimits& limits = {});

// The hips' mean horizontal speed over chords of one second (sway averages out), m/s.
double hips_ground_speed(const Eigen::MatrixXf& world_markers, float fps);

}  // namespace flow
