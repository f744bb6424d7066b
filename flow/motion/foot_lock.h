// foot_lock.h — live foot locking: planted feet held still while a motion is being made, frame by frame.
//
// The online counterpart of foot_cleanup.h (which knows the whole clip), for the viewer and for
// streaming generation; as the foot locking of Holden's Motion-Matching demo. Per heel and toe:
//   1. contact, from the past only: the marker is low (under the ground + height_m, the ground being
//      the lowest height that marker kind had, left and right, over the last ground_window_s) and
//      its last step was slower than lock_mps; it stays in contact (hysteresis, so a jittering
//      stance is not let go and caught again) until it rises above the ground + release_height_m,
//      steps faster than release_mps or rises faster than release_rise_mps (a lift-off is let go on
//      its first frame, before the lock lags behind it);
//   2. on touch-down the marker is locked where it is shown (raw plus any offset still easing
//      out), so locking never jumps; while locked it is shown at its lock horizontally (its height
//      stays the raw one: a heel neither hovers nor sinks where the raw one settles), and the lock
//      follows the raw marker on a leash of unlock_radius_m (dragged by the excess only): a
//      generated stance that slides farther than the radius moves by the excess, a pivot is followed;
//   3. on lift-off the offset (lock - raw), position and velocity, is handed to a critically damped
//      spring (half-life halflife_s, leg_ik.h) and eases out;
//   4. the leg follows by the two-bone IK of foot_cleanup (hip fixed, every bone keeps this frame's
//      length); the toe is carried by the heel's correction, locked on its own contacts on a short
//      leash (toe_radius_m: a planted toe may hold while the heel rolls up, but never turns the foot
//      round) and placed at the foot's own length from the heel. Only the six leg markers below the
//      hip joints move.
// Locked output is labelled wherever it is shown (the viewer's HUD, `generate --lock-feet`, the NPZ
// metadata); the evaluation judges raw output. Nothing allocates after make_foot_lock.
//
// Contents:  options · state · per frame
#pragma once
#include "flow/motion/clip.h"

#include <array>

namespace flow {

// ---------------------------------------------------------------- options
struct FootLockOptions {
  float lock_mps = 0.7f;     // a low foot whose last step was slower is planted (a sliding generated stance is slower)
  float height_m = 0.03f;    // above the ground: higher is not planted
  float release_mps = 1.0f;  // a locked foot stepping faster has lifted off (foot_contact.h's swing speed)
  float release_height_m = 0.05f;  // a locked foot higher above the ground has lifted off
  float release_rise_mps = 0.25f;  // so has one rising faster (a planted generated heel bobs slower)
  float unlock_radius_m = 0.1f;    // a heel's lock never lies farther than this from the raw heel
  float toe_radius_m = 0.03f;      // a toe's lock never lies farther than this from where the heel carries the toe
  float halflife_s = 0.1f;         // of the offset eased out after lift-off
  float ground_window_s = 2.0f;    // the ground is the lowest height over this much past (at least a stride)
};

// ---------------------------------------------------------------- state
struct MarkerLock {
  bool locked = false;
  Eigen::Vector3f lock{0, 0, 0};                              // where it is held while locked
  Eigen::Vector3f offset{0, 0, 0}, offset_velocity{0, 0, 0};  // easing out after lift-off
  Eigen::Vector3f previous{0, 0, 0};                          // the raw marker one frame ago
  Eigen::Vector3f previous_input{0, 0, 0};  // what was locked one frame ago (a toe: carried by the heel)
};

struct FootLock {
  static constexpr int kGroundCapacity = 128;  // frames of ground history (6.4 s at 20 fps)
  FootLockOptions options;
  float fps = 20;
  int frames = 0;                     // frames seen since reset
  std::array<MarkerLock, 4> markers;  // LHeel, RHeel, LToe, RToe (kFootMarkers' order)
  std::array<std::array<float, kGroundCapacity>, 2>
      ground_heights{};   // heels, toes: the lower of left and right per frame
  int ground_frames = 0;  // of the window (fps * ground_window_s, at most the capacity)
  int locked_frames = 0;  // frames on which some foot marker was locked (a read-out)
};

// Throws flow::Error for options out of range or a frame rate that is not positive.
FootLock make_foot_lock(float fps, const FootLockOptions& options = {});
void reset(FootLock& lock);  // forget the past: the next frame starts unlocked

// ---------------------------------------------------------------- per frame
// The frame's world pose (kPoseDim floats, metres, y up) with its feet locked, in place. Frames
// must come in order at the lock's frame rate; after a cut (a restart, a teleport), reset().
void lock_feet(FootLock& lock, float* world_pose);

// Whether a foot marker (LHeel, RHeel, LToe or RToe) is held by its lock on the last frame.
bool is_locked(const FootLock& lock, int marker);

}  // namespace flow
