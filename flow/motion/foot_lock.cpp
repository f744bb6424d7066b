// foot_lock.cpp — live foot locking: contact from the past, a leashed lock, the offset eased out, leg IK.
//   ground · one marker's lock · lock_feet
#include "flow/motion/foot_lock.h"

#include "flow/core/error.h"
#include "flow/motion/foot_contact.h"
#include "flow/motion/leg_ik.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace flow {
namespace {

using Vec3 = Eigen::Vector3f;

float horizontal_distance(const Vec3& a, const Vec3& b) { return std::hypot(a.x() - b.x(), a.z() - b.z()); }

void check(bool ok, const std::string& what) {
  if (!ok) throw Error("foot lock: " + what);
}

// ---------------------------------------------------------------- ground
// The lowest height of a marker kind (heels: kind 0, toes: 1) over the window, this frame included.
float ground_of(FootLock& f, int kind, float left, float right) {
  auto& ring = f.ground_heights[size_t(kind)];
  ring[size_t(f.frames % FootLock::kGroundCapacity)] = std::min(left, right);
  const int count = std::min(f.frames + 1, f.ground_frames);
  float ground = std::numeric_limits<float>::infinity();
  for (int i = 0; i < count; ++i)
    ground = std::min(ground, ring[size_t((f.frames - i + FootLock::kGroundCapacity) % FootLock::kGroundCapacity)]);
  return ground;
}

// ---------------------------------------------------------------- one marker's lock
// Where one foot marker is shown this frame. `input` is what the lock holds (the raw marker, or a
// toe carried by its heel's correction); `raw` is what decides contact.
Vec3 track(FootLock& f, MarkerLock& m, const Vec3& input, const Vec3& raw, float ground, float radius) {
  const FootLockOptions& o = f.options;
  const bool has_past = f.frames > 0;
  // The leash first: the lock is dragged horizontally by the input's distance beyond the radius,
  // so what a lift-off hands to the spring is never more than the radius.
  const float away = horizontal_distance(input, m.lock);
  if (m.locked && away > radius) {
    const float pull = 1.0f - radius / away;
    m.lock.x() += (input.x() - m.lock.x()) * pull;
    m.lock.z() += (input.z() - m.lock.z()) * pull;
  }
  const float speed = has_past ? horizontal_distance(raw, m.previous) * f.fps : std::numeric_limits<float>::infinity();
  const float height = raw.y() - ground, rise = has_past ? (raw.y() - m.previous.y()) * f.fps : 0.0f;
  const bool planted = m.locked ? height < o.release_height_m && speed < o.release_mps && rise < o.release_rise_mps
                                : height < o.height_m && speed < o.lock_mps;
  if (!m.locked) spring_offset_step(m.offset, m.offset_velocity, spring_damping(o.halflife_s), 1.0f / f.fps);
  if (m.locked && !planted) {  // lift-off: hand what the lock held, position and velocity, to the spring
    m.locked = false;
    m.offset = Vec3(m.lock.x() - input.x(), 0.0f, m.lock.z() - input.z());
    m.offset_velocity = has_past ? Vec3(-(input - m.previous_input) * f.fps) : Vec3::Zero();
    m.offset_velocity.y() = 0;
  } else if (!m.locked && planted) {  // touch-down: locked where it is shown
    m.locked = true;
    m.lock = input + m.offset;
    m.offset.setZero(), m.offset_velocity.setZero();
  }
  m.previous = raw;
  m.previous_input = input;
  return m.locked ? Vec3(m.lock.x(), input.y(), m.lock.z()) : Vec3(input + m.offset);
}

}  // namespace

FootLock make_foot_lock(float fps, const FootLockOptions& options) {
  check(std::isfinite(fps) && fps > 0, "the frame rate must be positive, got " + std::to_string(fps));
  const FootLockOptions& o = options;
  check(
      o.lock_mps > 0 && o.release_mps >= o.lock_mps,
      "need 0 < lock_mps <= release_mps, got " + std::to_string(o.lock_mps) + " and " + std::to_string(o.release_mps));
  check(o.height_m > 0 && o.release_height_m >= o.height_m, "need 0 < height_m <= release_height_m, got " +
                                                                std::to_string(o.height_m) + " and " +
                                                                std::to_string(o.release_height_m));
  check(o.release_rise_mps > 0, "release_rise_mps must be positive, got " + std::to_string(o.release_rise_mps));
  check(o.unlock_radius_m > 0 && o.unlock_radius_m <= 1,
        "unlock_radius_m must be in (0, 1] m, got " + std::to_string(o.unlock_radius_m));
  check(o.toe_radius_m > 0 && o.toe_radius_m <= 1,
        "toe_radius_m must be in (0, 1] m, got " + std::to_string(o.toe_radius_m));
  check(o.halflife_s > 0 && o.halflife_s <= 1, "halflife_s must be in (0, 1] s, got " + std::to_string(o.halflife_s));
  check(o.ground_window_s > 0, "ground_window_s must be positive, got " + std::to_string(o.ground_window_s));
  FootLock lock;
  lock.options = options;
  lock.fps = fps;
  lock.ground_frames = std::clamp(int(std::lround(fps * o.ground_window_s)), 1, FootLock::kGroundCapacity);
  return lock;
}

void reset(FootLock& lock) {
  lock.frames = 0;
  lock.locked_frames = 0;
  lock.markers = {};
}

bool is_locked(const FootLock& lock, int marker) {
  for (size_t i = 0; i < kFootMarkers.size(); ++i)
    if (kFootMarkers[i] == marker) return lock.markers[i].locked;
  return false;
}

// ---------------------------------------------------------------- lock_feet
void lock_feet(FootLock& f, float* pose) {
  const auto at = [&](int m) { return Vec3(pose[3 * m], pose[3 * m + 1], pose[3 * m + 2]); };
  const auto put = [&](int m, const Vec3& p) { pose[3 * m] = p.x(), pose[3 * m + 1] = p.y(), pose[3 * m + 2] = p.z(); };
  const float heel_ground = ground_of(f, 0, at(LHeel).y(), at(RHeel).y());
  const float toe_ground = ground_of(f, 1, at(LToe).y(), at(RToe).y());
  bool any_locked = false;
  for (int side = 0; side < 2; ++side) {
    const Leg& leg = kLegs[side];
    const Vec3 hip = at(leg.hip), knee = at(leg.knee), heel = at(leg.heel), toe = at(leg.toe);
    Vec3 heel_goal = track(f, f.markers[size_t(side)], heel, heel, heel_ground, f.options.unlock_radius_m);
    Vec3 knee_goal = knee;
    if (heel_goal != heel) two_bone_ik(hip, knee, heel, heel_goal, knee_goal);
    // The toe: carried by the heel's correction, locked on its own contacts, at the foot's own length.
    const Vec3 toe_track =
        track(f, f.markers[size_t(2 + side)], toe + (heel_goal - heel), toe, toe_ground, f.options.toe_radius_m);
    const Vec3 aim = toe_track - heel_goal, foot = toe - heel;
    put(leg.knee, knee_goal);
    put(leg.heel, heel_goal);
    put(leg.toe, aim.norm() > 1e-6f ? Vec3(heel_goal + aim.normalized() * foot.norm()) : Vec3(heel_goal + foot));
    any_locked = any_locked || f.markers[size_t(side)].locked || f.markers[size_t(2 + side)].locked;
  }
  f.locked_frames += any_locked ? 1 : 0;
  ++f.frames;
}

}  // namespace flow
