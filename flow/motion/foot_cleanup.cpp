// foot_cleanup.cpp — one target per stance, eased in and out by springs (leg_ik.h); two-bone IK per leg.
//   stance targets · clean_feet
#include "flow/motion/foot_cleanup.h"

#include "flow/core/error.h"
#include "flow/motion/leg_ik.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace flow {
namespace {

using Vec3 = Eigen::Vector3f;

// ---------------------------------------------------------------- stance targets
// One marker's corrected track. The clip is known whole, so each stance (the planted frames of a
// contact: contact frames whose step ahead is slower than settle_mps; the first may still be the
// landing, the last the lift-off) gets one target where the foot is over the whole stance, the mean
// of its raw planted positions, not where it touched down: a foot sliding a distance L then moves
// at most ~L/2 either way instead of L, so one target holds a slide of up to twice the unlock radius.
// The correction (target - input) is exact on the stance and handed at both of its ends to a spring:
// forward after the last planted frame, backward before the first, so far from a stance the offset
// is zero and the foot arrives at its target already still. The springs of neighbouring stances add
// (each is continuous in position and velocity where it starts, so the sum is too); a swing of a
// few half-lives leaves the next target a residue of a few mm.
//
// The unlock radius stays a bound: no target is farther than unlock_radius_m from its raw marker.
// A stance whose mean lies farther than that from some of its frames (a slide of more than ~2
// radii, or a lopsided one) is centred on the smallest ball around its raw positions, and its target
// follows the raw marker on a leash of the radius: still while the marker stays inside it, dragged
// along (at the marker's own speed) only by the excess. For a straight slide L that moves the foot
// L - 2 radii in all, the least any track held within the radius can. Splitting the stance into
// several still targets would move it more, and in steps (a pop, or skating bunched into a few
// frames); releasing the target at the radius (the touch-down target's way) leaves the rest of the
// stance sliding at the raw speed.
struct PinTrack {
  std::vector<Vec3> out;          // per frame
  int stances = 0, followed = 0;  // stances cleaned; those whose target followed the leash somewhere
};

// The centre of (nearly) the smallest ball around `p`'s points [s, f] (Badoiu-Clarkson: step
// towards the farthest point by a shrinking share; within ~1% of the radius after 100 steps).
Vec3 enclosing_centre(const std::vector<Vec3>& p, int s, int f, Vec3 c) {
  for (int i = 1; i <= 100; ++i) {
    int far = s;
    for (int t = s; t <= f; ++t)
      if ((p[t] - c).squaredNorm() > (p[far] - c).squaredNorm()) far = t;
    c += (p[far] - c) / float(i + 1);
  }
  return c;
}

// `input`: the track the output eases from and back to; `raw`: the marker as the clip has it (the
// target is representative of it, and held within the radius of it).
PinTrack pin_track(const std::vector<Vec3>& input, const std::vector<Vec3>& raw, const std::vector<uint8_t>& contact,
                   const std::vector<float>& speed, float fps, const FootCleanupOptions& o) {
  const int frames = static_cast<int>(input.size());
  const float y = spring_damping(o.halflife_s), R = o.unlock_radius_m;
  const int reach =
      static_cast<int>(std::ceil(20.0f * o.halflife_s * fps));  // 20 half-lives: < 1e-10 of an offset is cut
  std::vector<Vec3> corr(size_t(frames), Vec3::Zero()), target(size_t(frames), Vec3::Zero());
  PinTrack track;
  for (int b = 0; b < frames;) {
    if (!contact[b]) {
      ++b;
      continue;
    }
    int e = b;
    while (e < frames && contact[e]) ++e;
    int s = e, f = b - 1, planted = 0;  // the stance: first to last planted frame of contact [b, e)
    Vec3 mean = Vec3::Zero();
    for (int t = b; t < e; ++t)
      if (speed[t] < o.settle_mps) s = std::min(s, t), f = t, mean += raw[t], ++planted;
    b = e;
    if (planted == 0) continue;
    ++track.stances;
    mean /= float(planted);
    float worst = 0;
    for (int t = s; t <= f; ++t) worst = std::max(worst, (raw[t] - mean).norm());
    if (worst > R) mean = enclosing_centre(raw, s, f, mean);
    // The target: still at the centre from the frame nearest it, leashed to the radius both ways.
    int anchor = s;
    for (int t = s; t <= f; ++t)
      if ((raw[t] - mean).squaredNorm() < (raw[anchor] - mean).squaredNorm()) anchor = t;
    bool leashed = false;
    const auto leash = [&](const Vec3& p, int t) {
      const Vec3 d = p - raw[t];
      if (d.norm() <= R) return p;
      leashed = true;
      return Vec3(raw[t] + d * (R / d.norm()));
    };
    target[anchor] = leash(mean, anchor);
    for (int t = anchor + 1; t <= f; ++t) target[t] = leash(target[t - 1], t);
    for (int t = anchor - 1; t >= s; --t) target[t] = leash(target[t + 1], t);
    track.followed += leashed;
    for (int t = s; t <= f; ++t) corr[t] += target[t] - input[t];
    // Hand the correction, position and velocity (of its last step inside), to the springs.
    const auto inside = [&](int t, int from) { return t >= s && t <= f ? target[t] : target[from]; };
    if (f + 1 < frames) {
      const Vec3 x0 = target[f] - input[f];
      const Vec3 v0 = f > 0 ? Vec3(((target[f] - inside(f - 1, f)) - (input[f] - input[f - 1])) * fps) : Vec3::Zero();
      for (int t = f + 1; t < std::min(frames, f + 1 + reach); ++t)
        corr[t] += spring_offset(x0, v0, y, float(t - f) / fps);
    }
    if (s > 0) {
      const Vec3 x0 = target[s] - input[s];
      const Vec3 v0 =
          s + 1 < frames ? Vec3(((target[s] - inside(s + 1, s)) - (input[s] - input[s + 1])) * fps) : Vec3::Zero();
      for (int t = s - 1; t >= std::max(0, s - reach); --t) corr[t] += spring_offset(x0, v0, y, float(s - t) / fps);
    }
  }
  track.out.resize(size_t(frames));
  for (int t = 0; t < frames; ++t) track.out[t] = input[t] + corr[t];
  return track;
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
    std::vector<Vec3> heel_raw(n), toe_raw(n);
    for (int t = 0; t < frames; ++t) heel_raw[t] = at(t, leg.heel), toe_raw[t] = at(t, leg.toe);
    const FootContacts heel_contacts = foot_contacts(clip, leg.heel, options.contacts);
    const PinTrack heels = pin_track(heel_raw, heel_raw, heel_contacts.in_contact,
                                     ahead_speed(clip.markers, leg.heel, clip.fps), clip.fps, options);
    std::vector<Vec3> heel_goal(n), knee_goal(n), toe_in(n);
    for (int t = 0; t < frames; ++t) {
      heel_goal[t] = heels.out[t];
      knee_goal[t] = at(t, leg.knee);
      if (heel_goal[t] != at(t, leg.heel) &&
          !two_bone_ik(at(t, leg.hip), at(t, leg.knee), at(t, leg.heel), heel_goal[t], knee_goal[t]))
        ++r.unreachable_frames;
      toe_in[t] = at(t, leg.toe) + (heel_goal[t] - at(t, leg.heel));  // a free toe keeps the raw foot's direction
    }
    // Toe: cleaned on its own stances where the raw toe is (eased from and back to a toe carried
    // along by the heel), placed at the foot's own length from the heel, pointing at its track.
    const auto place_toe = [&](int t, const Vec3& goal) {
      const Vec3 aim = goal - heel_goal[t], foot = at(t, leg.toe) - at(t, leg.heel);
      return aim.norm() > 1e-6f ? Vec3(heel_goal[t] + aim.normalized() * foot.norm()) : Vec3(heel_goal[t] + foot);
    };
    const FootContacts toe_contacts = foot_contacts(clip, leg.toe, options.contacts);
    const PinTrack toes = pin_track(toe_in, toe_raw, toe_contacts.in_contact,
                                    ahead_speed(clip.markers, leg.toe, clip.fps), clip.fps, options);
    r.heel_contacts += heels.stances;
    r.toe_contacts += toes.stances;
    r.followed += heels.followed + toes.followed;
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
