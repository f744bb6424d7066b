// path_follow.h — a look-ahead controller that turns a path into per-frame controls.
//
// Each frame it reads where the character's root actually is (whatever moved it: the generator's
// integration of the controls, or a root-motion controller that follows the feet) and returns the
// control for the next frame (features.h units: forward and sideways metres and turn radians per
// frame, in the body frame of that root):
//   - progress: the root projected on the curve near the progress so far (never backwards much, so
//     an S-bend that comes close to itself is not skipped);
//   - desired velocity: the path's direction a short time ahead (the spring's own lag, so the sprung
//     velocity turns when the path does) plus a pull back onto the curve, at the waypoint's speed,
//     braked to arrive at a stop or the end with zero speed;
//   - the commanded velocity follows the desired one through a critically damped spring, so a speed
//     change (walk to run) or a corner is a smooth change of velocity, as the viewer's drive keys are;
//   - heading: the character faces where it is going (through its own spring); standing at a stop it
//     turns to the waypoint's facing, if it has one.
// The character starts at the first waypoint facing the second (path_start); the follow is done after
// standing at the last waypoint for its stop plus a short settle.
#pragma once
#include "flow/motion/features.h"
#include "flow/motion/path.h"

namespace flow {

struct FollowOptions {
  float halflife_s = 0.25f;       // the velocity spring
  float turn_halflife_s = 0.15f;  // the heading spring
  float pull_per_s = 2.0f;        // the velocity back onto the curve, m/s per metre off it
  float brake_mps2 = 1.0f;        // deceleration into a stop, the end and a tight bend
  float lateral_mps2 = 3.0f;      // sideways acceleration a bend may ask for: tighter bends are taken slower
  float arrive_m = 0.12f;         // within this of a stop's waypoint (and slow) counts as arrived
  float settle_s = 0.5f;          // standing at the end before the follow is done
};

struct PathFollower {
  Path path;
  PathCurve curve;
  FollowOptions options;
  double progress = 0;    // arc length reached
  size_t next_stop = 0;   // the next waypoint to stop at (one with a stop, or the last)
  bool standing = false;  // at next_stop, for stop_left more seconds
  double stop_left = 0;
  bool done = false;
  Eigen::Vector2d velocity{0, 0};      // the commanded floor velocity (x, z), m/s
  Eigen::Vector2d acceleration{0, 0};  // its rate of change, the spring's state
  double turn_rate = 0;                // rad/s, the heading spring's state
  int frames = 0;
};

// Throws flow::Error for an invalid path (validate_path).
PathFollower make_follower(const Path& path, const FollowOptions& options = {});

// The root at the first waypoint facing the second.
RootState path_start(const Path& path);

// The control for the frame after `root`, at `fps`. After done, standing still.
Eigen::Vector3f follow_step(PathFollower& follower, const RootState& root, float fps);

// Frames enough to walk the path at half its speeds, stand at every stop, and settle: a bound for
// a take that never arrives (a model that will not follow the controls).
int follow_frame_budget(const Path& path, float fps);

}  // namespace flow
