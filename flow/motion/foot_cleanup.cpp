// foot_cleanup.cpp — contact locks with decaying offsets, two-bone IK per leg.
//   offset spring · contact lock · two-bone IK · clean_feet
#include "flow/motion/foot_cleanup.h"

#include "flow/core/error.h"

#include <Eigen/Geometry>  // unitOrthogonal

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace flow {
namespace {

using Vec3 = Eigen::Vector3f;

struct Leg {
  int hip, knee, heel, toe;
};
constexpr Leg kLegs[2] = {{LHipJoint, LKnee, LHeel, LToe}, {RHipJoint, RKnee, RHeel, RToe}};

// ---------------------------------------------------------------- offset spring
// An offset (position and velocity) decaying to zero as a critically damped spring with the given
// half-life: exact over a step dt, so the decay is the same at any frame rate. `y` is half the
// damping, 2 ln 2 / half-life.
struct Offset {
  Vec3 x = Vec3::Zero(), v = Vec3::Zero();
};

void decay(Offset& o, float y, float dt) {
  const Vec3 j = o.v + o.x * y;
  const float e = std::exp(-y * dt);
  o.x = e * (o.x + j * dt);
  o.v = e * (o.v - j * y * dt);
}

// ---------------------------------------------------------------- contact lock
// One marker's corrected track, as the foot locking of Holden's Motion-Matching demo: the output
// is the tracked signal plus a decaying offset, where the tracked signal is the pin (still) while
// locked and the input otherwise. Each switch of the tracked signal adds the difference of the two
// signals (position and velocity) to the offset, so the output's position and velocity carry on
// through it and the difference then decays over the half-life: nothing jumps, at touch-down,
// lift-off or unlock. The marker is planted on contact frames whose step ahead is slower than
// settle_mps (a contact's first frames may still be the landing, its last the lift-off). Its first
// planted frame pins it where the output is then (already corrected); the first frame not planted,
// or a drift from the pin past the unlock radius, releases it, and that contact stays free after.
struct LockTrack {
  std::vector<Vec3> out;       // per frame
  int locks = 0, unlocks = 0;  // contacts pinned; locks released early by the radius
};

// A marker's horizontal speed over the step from each frame to the next (the last frame's: 0).
std::vector<float> ahead_speed(const Clip& clip, int marker) {
  std::vector<float> speed(size_t(clip.frames()), 0.0f);
  for (int t = 0; t + 1 < clip.frames(); ++t) {
    const Vec3 step = marker_at(clip.markers, t + 1, marker) - marker_at(clip.markers, t, marker);
    speed[t] = std::hypot(step.x(), step.z()) * clip.fps;
  }
  return speed;
}

// `drift(t, pin)`: how far pinning frame t at `pin` moves a marker from its raw place, metres.
template <typename Drift>
LockTrack lock_track(const std::vector<Vec3>& input, const std::vector<uint8_t>& contact,
                     const std::vector<float>& speed, float fps, const FootCleanupOptions& o, const Drift& drift) {
  const int frames = static_cast<int>(input.size());
  const float y = 2.0f * std::log(2.0f) / o.halflife_s;
  LockTrack track;
  track.out.resize(size_t(frames));
  Offset off;
  bool locked = false, spent = false;  // spent: this contact has had its lock
  Vec3 pin = Vec3::Zero();
  // The input's velocity over the step from frame a to a + 1 (none past the ends).
  const auto step = [&](int a) { return a >= 0 && a + 1 < frames ? Vec3((input[a + 1] - input[a]) * fps) : Vec3::Zero(); };
  for (int t = 0; t < frames; ++t) {
    if (t > 0) decay(off, y, 1.0f / fps);
    track.out[t] = (locked ? pin : input[t]) + off.x;
    // The velocity a switch hands over is that of the step the pin replaces: the step after a
    // touch-down (frame t is the last one free), the step before a release (frame t is the last
    // one pinned). Then the correction (output - input) keeps its velocity through the switch.
    const bool planted = contact[t] && speed[t] < o.settle_mps;
    if (!contact[t]) spent = false;
    const bool landed = planted && !locked && !spent;
    if (landed) {  // lock where the output is: the offset's position part becomes zero
      off.x += input[t] - track.out[t], off.v += step(t);
      locked = spent = true, pin = track.out[t], ++track.locks;
    } else if (locked && (!planted || drift(t, pin) > o.unlock_radius_m)) {
      if (planted) ++track.unlocks;
      off.x += pin - input[t], off.v -= step(t - 1);
      locked = false;
    }
  }
  return track;
}

// ---------------------------------------------------------------- two-bone IK
// The knee for a heel at `heel_goal`, with the hip fixed and the thigh and shin lengths of the raw
// frame; the knee stays on the side the raw knee bent to. Moves `heel_goal` in to the leg's reach
// when it lies beyond it (returns false then).
bool two_bone_ik(const Vec3& hip, const Vec3& knee, const Vec3& heel, Vec3& heel_goal, Vec3& knee_out) {
  const float thigh = (knee - hip).norm(), shin = (heel - knee).norm();
  Vec3 axis = heel_goal - hip;
  float reach = axis.norm();
  if (reach < 1e-6f) return knee_out = knee, false;
  axis /= reach;
  // The longest reach: the leg kept a little bent (a straight knee's position swings fast with the
  // reach), but never shorter than the raw leg, so a pin never jerks a straight leg, and at most
  // 2 cm longer (stretching a bent leg swings the knee forward by several times the stretch). Above `start`
  // the reach eases in exponentially, so the knee never kinks at the limit; `start` is never below
  // the raw reach, so the raw heel as its own goal is left where it is (no step where IK begins).
  const float raw_reach = (heel - hip).norm(), lo = std::abs(thigh - shin) + 1e-4f;
  const float hi = std::min(std::max(0.985f * (thigh + shin), std::min(raw_reach, thigh + shin - 1e-4f)), raw_reach + 0.02f);
  const float start = std::min(hi, std::max(hi - 0.02f * (thigh + shin), raw_reach)), soft = hi - start;
  const bool reachable = reach <= hi;
  if (reach > start) reach = soft > 1e-6f ? hi - soft * std::exp(-(reach - start) / soft) : hi;
  reach = std::max(reach, lo);
  heel_goal = hip + axis * reach;
  // Law of cosines: the knee's distance along the axis and away from it.
  const float along = (thigh * thigh - shin * shin + reach * reach) / (2.0f * reach);
  const float away = std::sqrt(std::max(thigh * thigh - along * along, 0.0f));
  Vec3 bend = (knee - hip) - axis * axis.dot(knee - hip);  // the raw knee's side of the axis
  if (bend.norm() < 1e-6f) bend = axis.unitOrthogonal();
  knee_out = hip + axis * along + bend.normalized() * away;
  return reachable;
}

}  // namespace

// ---------------------------------------------------------------- clean_feet
Clip clean_feet(const Clip& clip, const FootCleanupOptions& options, FootCleanupReport* report) {
  if (!(options.unlock_radius_m > 0 && options.unlock_radius_m <= 1))
    throw Error("foot cleanup: unlock_radius_m must be in (0, 1] m, got " + std::to_string(options.unlock_radius_m));
  if (!(options.halflife_s > 0 && options.halflife_s <= 1))
    throw Error("foot cleanup: halflife_s must be in (0, 1] s, got " + std::to_string(options.halflife_s));
  if (!(options.settle_mps > 0))
    throw Error("foot cleanup: settle_mps must be positive, got " + std::to_string(options.settle_mps));
  FootCleanupReport local;
  FootCleanupReport& r = report ? *report : local;
  r = {};
  Clip out = clip;
  const int frames = clip.frames();
  const size_t n = size_t(frames);
  const auto at = [&](int t, int m) { return marker_at(clip.markers, t, m); };
  for (const Leg& leg : kLegs) {
    // Heel: pinned while neither it nor the knee its IK bends (a stretched leg swings the knee
    // forward) moves farther than the radius.
    std::vector<Vec3> heel_in(n);
    for (int t = 0; t < frames; ++t) heel_in[t] = at(t, leg.heel);
    const auto heel_drift = [&](int t, const Vec3& pin) {
      Vec3 goal = pin, knee = at(t, leg.knee);
      two_bone_ik(at(t, leg.hip), at(t, leg.knee), at(t, leg.heel), goal, knee);
      return std::max((goal - at(t, leg.heel)).norm(), (knee - at(t, leg.knee)).norm());
    };
      const FootContacts heel_contacts = foot_contacts(clip, leg.heel, options.contacts);
    const LockTrack heels =
        lock_track(heel_in, heel_contacts.in_contact, ahead_speed(clip, leg.heel), clip.fps, options, heel_drift);
    std::vector<Vec3> heel_goal(n), knee_goal(n), toe_in(n);
    for (int t = 0; t < frames; ++t) {
      heel_goal[t] = heels.out[t], knee_goal[t] = at(t, leg.knee);
      if (heel_goal[t] != at(t, leg.heel) &&
          !two_bone_ik(at(t, leg.hip), at(t, leg.knee), at(t, leg.heel), heel_goal[t], knee_goal[t]))
        ++r.unreachable_frames;
      toe_in[t] = at(t, leg.toe) + (heel_goal[t] - at(t, leg.heel));  // a free toe keeps the raw foot's direction
    }
    // Toe: pinned on its own contacts, placed at the foot's own length from the heel, pointing at
    // its track; pinned while the toe so placed stays within the radius of the raw toe.
    const auto place_toe = [&](int t, const Vec3& goal) {
      const Vec3 aim = goal - heel_goal[t], foot = at(t, leg.toe) - at(t, leg.heel);
      return aim.norm() > 1e-6f ? Vec3(heel_goal[t] + aim.normalized() * foot.norm()) : Vec3(heel_goal[t] + foot);
    };
    const auto toe_drift = [&](int t, const Vec3& pin) { return (place_toe(t, pin) - at(t, leg.toe)).norm(); };
    const FootContacts toe_contacts = foot_contacts(clip, leg.toe, options.contacts);
    const LockTrack toes =
        lock_track(toe_in, toe_contacts.in_contact, ahead_speed(clip, leg.toe), clip.fps, options, toe_drift);
    r.heel_contacts += heels.locks, r.toe_contacts += toes.locks;
    r.unlocks += heels.unlocks + toes.unlocks;
    for (int t = 0; t < frames; ++t) {
      const Vec3 toe = place_toe(t, toes.out[t]);
      out.markers.block<3, 1>(3 * leg.knee, t) = knee_goal[t];
      out.markers.block<3, 1>(3 * leg.heel, t) = heel_goal[t];
      out.markers.block<3, 1>(3 * leg.toe, t) = toe;
      r.max_shift_m = std::max({r.max_shift_m, (knee_goal[t] - at(t, leg.knee)).norm(),
                                (heel_goal[t] - at(t, leg.heel)).norm(), (toe - at(t, leg.toe)).norm()});
    }
  }
  return out;
}

}  // namespace flow
