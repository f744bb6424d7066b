// foot_cleanup.cpp — pins from contacts, blend weights, two-bone IK per leg.
//   pins and weights · two-bone IK · clean_feet
#include "flow/motion/foot_cleanup.h"

#include "flow/core/error.h"

#include <Eigen/Geometry>  // unitOrthogonal

#include <algorithm>
#include <cmath>
#include <vector>

namespace flow {
namespace {

using Vec3 = Eigen::Vector3f;

struct Leg {
  int hip, knee, heel, toe;
};
constexpr Leg kLegs[2] = {{LHipJoint, LKnee, LHeel, LToe}, {RHipJoint, RKnee, RHeel, RToe}};

// ---------------------------------------------------------------- pins and weights
// Per frame, where a marker is pinned and how strongly (0 = free, 1 = pinned). Each contact pins the
// marker where it touched down; its weight rises over `blend` frames before the contact and falls
// over `blend` frames after it (smoothstep). Where the fades of two contacts overlap, the target is
// their weighted mean, so the pin slides from one footprint to the next instead of jumping.
struct Pins {
  std::vector<Vec3> target;
  std::vector<float> weight;
};

float smoothstep(float x) {
  x = std::clamp(x, 0.0f, 1.0f);
  return x * x * (3.0f - 2.0f * x);
}

Pins pins_of(const Clip& clip, const FootContacts& foot, int marker, int blend) {
  const int frames = clip.frames();
  Pins pins{std::vector<Vec3>(size_t(frames), Vec3::Zero()), std::vector<float>(size_t(frames), 0.0f)};
  for (const FootContact& c : foot.contacts) {
    const Vec3 at = marker_at(clip.markers, c.begin, marker);
    for (int t = std::max(c.begin - blend, 0); t < std::min(c.end + blend, frames); ++t) {
      const float w = t < c.begin ? smoothstep(float(t - (c.begin - blend)) / float(blend + 1))
                    : t >= c.end  ? smoothstep(float(c.end + blend - t) / float(blend + 1))
                                  : 1.0f;
      pins.weight[t] += w;
      pins.target[t] += w * at;
    }
  }
  for (int t = 0; t < frames; ++t)
    if (pins.weight[t] > 0.0f) pins.target[t] /= pins.weight[t], pins.weight[t] = std::min(pins.weight[t], 1.0f);
  return pins;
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
  // reach), but never shorter than the raw leg, so a weak pin never jerks a straight leg. Past
  // `soft` below it the reach eases in exponentially, so the knee never kinks at the limit.
  const float lo = std::abs(thigh - shin) + 1e-4f;
  const float hi = std::max(0.985f * (thigh + shin), std::min((heel - hip).norm(), thigh + shin - 1e-4f));
  const float soft = 0.02f * (thigh + shin);
  const bool reachable = reach <= hi;
  if (reach > hi - soft) reach = hi - soft * std::exp(-(reach - (hi - soft)) / soft);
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
  if (!(options.blend_s >= 0 && options.blend_s <= 2))
    throw Error("foot cleanup: blend_s must be in [0, 2] s, got " + std::to_string(options.blend_s));
  FootCleanupReport local;
  FootCleanupReport& r = report ? *report : local;
  r = {};
  Clip out = clip;
  const int frames = clip.frames();
  const int blend = static_cast<int>(std::lround(options.blend_s * clip.fps));
  for (const Leg& leg : kLegs) {
    const FootContacts heel_contacts = foot_contacts(clip, leg.heel, options.contacts);
    const FootContacts toe_contacts = foot_contacts(clip, leg.toe, options.contacts);
    r.heel_contacts += static_cast<int>(heel_contacts.contacts.size());
    r.toe_contacts += static_cast<int>(toe_contacts.contacts.size());
    const Pins heel_pins = pins_of(clip, heel_contacts, leg.heel, blend);
    const Pins toe_pins = pins_of(clip, toe_contacts, leg.toe, blend);
    for (int t = 0; t < frames; ++t) {
      const float wh = heel_pins.weight[t], wt = toe_pins.weight[t];
      if (wh <= 0.0f && wt <= 0.0f) continue;
      const Vec3 hip = marker_at(clip.markers, t, leg.hip), knee = marker_at(clip.markers, t, leg.knee);
      const Vec3 heel = marker_at(clip.markers, t, leg.heel), toe = marker_at(clip.markers, t, leg.toe);
      Vec3 heel_goal = heel + wh * (heel_pins.target[t] - heel), new_knee = knee;
      if (wh > 0.0f && !two_bone_ik(hip, knee, heel, heel_goal, new_knee)) ++r.unreachable_frames;
      if (wh <= 0.0f) heel_goal = heel;
      // The foot keeps its length; it turns toward the toe's pin as far as the toe's weight says.
      const Vec3 foot = toe - heel;
      Vec3 aim = foot;
      if (wt > 0.0f) aim = foot + wt * ((toe_pins.target[t] - heel_goal) - foot);
      const Vec3 new_toe = aim.norm() > 1e-6f ? Vec3(heel_goal + aim.normalized() * foot.norm()) : Vec3(heel_goal + foot);
      out.markers.block<3, 1>(3 * leg.knee, t) = new_knee;
      out.markers.block<3, 1>(3 * leg.heel, t) = heel_goal;
      out.markers.block<3, 1>(3 * leg.toe, t) = new_toe;
      r.max_shift_m = std::max({r.max_shift_m, (new_knee - knee).norm(), (heel_goal - heel).norm(), (new_toe - toe).norm()});
    }
  }
  return out;
}

}  // namespace flow
