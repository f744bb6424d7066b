// root_follow.h — the character's root follows its planted feet (root motion), kept near the
// simulated root that the user's command moves exactly (beyond the paper).
//
// A generated pose lives in the body frame of its root; integrating the command moves that root
// whatever the legs do, so a stride shorter than the command asks for shows as a planted heel
// sliding forward. Here, as in Holden's Motion-Matching demo, two roots are kept apart:
//   simulated  integrates the user's command exactly (where the user asked the character to be);
//   character  where the frame is shown: the commanded step, then moved so that a planted heel
//              stays where it was shown last frame, and pulled back to within clamp_m of the
//              simulated root.
// The character's lag behind the simulated root is fed back into the command the model sees
// (feedback_per_frame of the lag in metres, added per frame in its body frame), so that a model
// asked to catch up takes longer or quicker steps and the achieved speed tracks the user's.
// A heel is planted when it is low (under its ground + planted_height_m, the ground being the lower
// heel's lowest height over ground_window_s) and its step since last frame is slower than planted_mps.
// Headings are not corrected: the turn is the command's.
// Nothing allocates after make_root_follow.
//
// Contents:  options and state · per frame
#pragma once
#include "flow/motion/features.h"

#include <array>

namespace flow {

// ---------------------------------------------------------------- options and state
struct RootFollowOptions {
  float clamp_m = 0.15f;            // the character's root stays this close to the simulated one
  float feedback_per_frame = 0.3f;  // fraction of the lag added to each frame's command
  float planted_mps = 0.7f;         // a low heel stepping slower is planted
  float planted_height_m = 0.03f;   // above the ground: higher is not planted
  float ground_window_s = 2.0f;     // the ground is the lowest heel height over this much past
};

struct RootFollow {
  static constexpr int kGroundCapacity = 128;
  RootFollowOptions options;
  float fps = 20;
  RootState simulated, character;
  std::array<Eigen::Vector3f, 2> heels{};  // LHeel, RHeel as shown last frame (world)
  bool has_heels = false;
  std::array<float, kGroundCapacity> ground_heights{};  // the lower heel per frame, a ring
  int ground_frames = 0, ground_next = 0;
};

// Throws flow::Error for options out of range or a frame rate that is not positive.
RootFollow make_root_follow(float fps, const RootFollowOptions& options = {});
// Both roots at `root`, the past forgotten (after seeding or a cut).
void reset(RootFollow& follow, const RootState& root);

// ---------------------------------------------------------------- per frame
// The per-frame control (features.h units) the model is given: the user's plus the feedback.
Eigen::Vector3f command_for_model(const RootFollow& follow, const float* user_control);

// Where a frame whose body-frame pose is `body_pose` stands: stepped by `model_control` from the
// character's root, moved with its planted heels, clamped to the simulated root after `user_control`.
// Const: the caller may still change the pose (lock its feet) before committing it.
RootState followed_root(const RootFollow& follow, const float* user_control, const float* model_control,
                        const float* body_pose);

// Commits the frame shown at `root` (followed_root's, usually): the simulated root advances by the
// user's control, the character's root becomes `root`, the heels and the ground are remembered.
void commit(RootFollow& follow, const float* user_control, const RootState& root, const float* body_pose);

}  // namespace flow
