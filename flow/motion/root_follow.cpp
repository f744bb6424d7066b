#include "flow/motion/root_follow.h"

#include "flow/core/error.h"

#include <algorithm>
#include <cmath>

namespace flow {
namespace {

constexpr std::array<int, 2> kHeels = {LHeel, RHeel};

Eigen::Vector3f heel_in_world(const float* body_pose, const RootState& root, int marker) {
  return world_from_body(root, Eigen::Map<const Eigen::Vector3f>(body_pose + 3 * marker).cast<double>()).cast<float>();
}

float ground_height(const RootFollow& f) {
  float ground = INFINITY;
  for (int i = 0; i < f.ground_frames; ++i) ground = std::min(ground, f.ground_heights[size_t(i)]);
  return ground;
}

int window_frames(const RootFollow& f) {
  return std::clamp(int(std::lround(f.options.ground_window_s * f.fps)), 1, RootFollow::kGroundCapacity);
}

}  // namespace

RootFollow make_root_follow(float fps, const RootFollowOptions& options) {
  const RootFollowOptions& o = options;
  if (!(fps > 0) || !std::isfinite(fps)) throw Error("root follow: the frame rate must be positive");
  if (!(o.clamp_m >= 0 && o.clamp_m <= 10) || !(o.feedback_per_frame >= 0 && o.feedback_per_frame <= 1) ||
      !(o.planted_mps > 0 && o.planted_mps <= 10) || !(o.planted_height_m > 0 && o.planted_height_m <= 1) ||
      !(o.ground_window_s > 0 && o.ground_window_s <= 60))
    throw Error(
        "root follow: an option is out of range (clamp 0-10 m, feedback 0-1, planted speed 0-10 m/s, "
        "height 0-1 m, ground window 0-60 s)");
  RootFollow f;
  f.options = options;
  f.fps = fps;
  return f;
}

void reset(RootFollow& follow, const RootState& root) {
  follow.simulated = follow.character = root;
  follow.has_heels = false;
  follow.ground_frames = follow.ground_next = 0;
}

Eigen::Vector3f command_for_model(const RootFollow& f, const float* user_control) {
  // The lag, simulated minus character, in the character's body frame: x sideways, z forward.
  const Eigen::Vector3d lag = body_from_world(f.character, {f.simulated.x, 0.0, f.simulated.z});
  const float gain = f.options.feedback_per_frame;
  return {user_control[0] + gain * float(lag.z()), user_control[1] + gain * float(lag.x()), user_control[2]};
}

RootState followed_root(const RootFollow& f, const float* user_control, const float* model_control,
                        const float* body_pose) {
  RootState root = advance_root(f.character, model_control);
  if (f.has_heels) {
    const float ground = ground_height(f), step_limit = f.options.planted_mps / f.fps;
    Eigen::Vector2d correction(0, 0);
    int planted = 0;
    for (size_t h = 0; h < kHeels.size(); ++h) {
      const Eigen::Vector3f now = heel_in_world(body_pose, root, kHeels[h]);
      const Eigen::Vector2d slip(f.heels[h].x() - now.x(), f.heels[h].z() - now.z());
      if (now.y() < ground + f.options.planted_height_m && slip.norm() < step_limit) {
        correction += slip;
        ++planted;
      }
    }
    if (planted > 0) {
      root.x += correction.x() / planted;
      root.z += correction.y() / planted;
    }
  }
  // Never farther than clamp_m from where the user asked: the simulated root after this frame.
  const RootState asked = advance_root(f.simulated, user_control);
  const Eigen::Vector2d away(root.x - asked.x, root.z - asked.z);
  const double distance = away.norm();
  if (distance > f.options.clamp_m) {
    root.x = asked.x + away.x() * f.options.clamp_m / distance;
    root.z = asked.z + away.y() * f.options.clamp_m / distance;
  }
  return root;
}

void commit(RootFollow& f, const float* user_control, const RootState& root, const float* body_pose) {
  f.simulated = advance_root(f.simulated, user_control);
  f.character = root;
  float lower = INFINITY;
  for (size_t h = 0; h < kHeels.size(); ++h) {
    f.heels[h] = heel_in_world(body_pose, root, kHeels[h]);
    lower = std::min(lower, f.heels[h].y());
  }
  f.has_heels = true;
  f.ground_heights[size_t(f.ground_next)] = lower;
  const int window = window_frames(f);
  f.ground_next = (f.ground_next + 1) % window;
  f.ground_frames = std::min(f.ground_frames + 1, window);
}

}  // namespace flow
