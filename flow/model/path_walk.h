// path_walk.h — a take that walks a path: the streaming generator driven by the path controller.
//
// The model's seed is moved rigidly on the floor so that its last frame stands at the first waypoint
// facing the second; then each frame the controller (flow/motion/path_follow.h) reads the root the
// generator reached and gives the next frame's control, until it has stood at the last waypoint
// (or the frame budget runs out: a model that does not follow its controls). The clip holds the
// generated frames only, as `flowstep generate` writes them, with the controls that made them.
#pragma once
#include "flow/model/flow_model.h"
#include "flow/motion/clip.h"
#include "flow/motion/path_follow.h"

#include <cstdint>

namespace flow {

struct PathWalkOptions {
  float temperature = 0.8f;
  uint64_t seed = 0;
  bool lock_feet = false;  // foot_lock.h, live, as `generate --lock-feet`
  FollowOptions follow;
  int max_frames = 0;  // 0: follow_frame_budget
};

struct PathWalk {
  Clip clip;                       // world markers and the controls that made them
  Eigen::VectorXf log_likelihood;  // per frame, NaN once diverged
  int diverged_at = -1;            // the generated frame that diverged, or -1
  bool arrived = false;            // stood at the last waypoint before the budget ran out
  int locked_frames = 0;           // frames on which the foot lock held a foot
};

// Throws flow::Error for an invalid path.
PathWalk walk_path(const FlowModel& model, const Path& path, const PathWalkOptions& options = {});

// The floor position (x, z) of each frame's Hip marker, 2 x T.
Eigen::Matrix2Xd hip_track(const Clip& clip);

}  // namespace flow
