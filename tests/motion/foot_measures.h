// foot_measures.h — what the tests of foot cleanup and foot locking measure on a corrected clip
// against its raw one: bone changes, added acceleration, the largest move, pooled heel skating.
#pragma once
#include "flow/motion/clip.h"
#include "flow/motion/foot_contact.h"
#include "flow/motion/skeleton.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace footmeasures {

constexpr int kLegMarkers[] = {flow::LKnee, flow::LHeel, flow::LToe, flow::RKnee, flow::RHeel, flow::RToe};

// The largest change of any bone's length on any frame, metres.
inline float bone_change(const flow::Clip& a, const flow::Clip& b) {
  float worst = 0;
  for (int t = 0; t < a.frames(); ++t)
    for (int bone = 0; bone < flow::kBones; ++bone) {
      const int c = flow::bone_child(bone), p = flow::bone_parent(bone);
      const float la = (flow::marker_at(a.markers, t, c) - flow::marker_at(a.markers, t, p)).norm();
      const float lb = (flow::marker_at(b.markers, t, c) - flow::marker_at(b.markers, t, p)).norm();
      worst = std::max(worst, std::abs(la - lb));
    }
  return worst;
}

// The largest acceleration the cleanup added to any marker, m/s^2: the second difference of the
// correction (cleaned - raw).
inline float added_acceleration(const flow::Clip& raw, const flow::Clip& clean) {
  const Eigen::MatrixXf d = clean.markers - raw.markers;
  float worst = 0;
  for (int t = 1; t + 1 < raw.frames(); ++t)
    for (int m = 0; m < flow::kMarkers; ++m) {
      const Eigen::Vector3f a =
          (d.block<3, 1>(3 * m, t + 1) - 2 * d.block<3, 1>(3 * m, t) + d.block<3, 1>(3 * m, t - 1));
      worst = std::max(worst, a.norm() * raw.fps * raw.fps);
    }
  return worst;
}

// The largest raw acceleration of the leg markers, m/s^2 (what the motion itself does).
inline float leg_acceleration(const flow::Clip& clip) {
  float worst = 0;
  for (int t = 1; t + 1 < clip.frames(); ++t)
    for (int m : kLegMarkers) {
      const Eigen::Vector3f a = flow::marker_at(clip.markers, t + 1, m) - 2 * flow::marker_at(clip.markers, t, m) +
                                flow::marker_at(clip.markers, t - 1, m);
      worst = std::max(worst, a.norm() * clip.fps * clip.fps);
    }
  return worst;
}

// The largest move of any marker, metres.
inline float max_shift(const flow::Clip& raw, const flow::Clip& clean) {
  return (clean.markers - raw.markers).reshaped(3, Eigen::Index(raw.markers.size() / 3)).colwise().norm().maxCoeff();
}

inline flow::SkateStats heel_skating(const std::vector<flow::Clip>& clips) {
  flow::SkatePool pool;
  for (const flow::Clip& clip : clips) {
    const flow::FootSkating s = flow::foot_skating(clip);
    add(pool, s.feet[0]);
    add(pool, s.feet[1]);
  }
  return flow::finish(pool);
}

// Raw clips and their corrected versions, with the worst of each measure over all of them.
struct Corrections {
  std::vector<flow::Clip> raw, out;
  float worst_shift = 0, worst_bone = 0, worst_added = 0, worst_leg = 0;
  float added = 0, leg = 0;  // of the clip added last

  void add(flow::Clip before, flow::Clip after) {
    raw.push_back(std::move(before)), out.push_back(std::move(after));
    added = added_acceleration(raw.back(), out.back());
    leg = leg_acceleration(raw.back());
    worst_shift = std::max(worst_shift, max_shift(raw.back(), out.back()));
    worst_bone = std::max(worst_bone, bone_change(raw.back(), out.back()));
    worst_added = std::max(worst_added, added);
    worst_leg = std::max(worst_leg, leg);
  }

  // For INFO: the heel skating before and after, and the worst of each measure.
  std::string summary(const char* before, const char* after) const {
    const flow::SkateStats r = heel_skating(raw), c = heel_skating(out);
    std::ostringstream s;
    s << "heel skating, median / mean m/s: " << before << " " << r.median_mps << " / " << r.mean_mps << ", " << after
      << " " << c.median_mps << " / " << c.mean_mps << "; max shift " << 100 * worst_shift
      << " cm; bones changed by at most " << 1000 * worst_bone << " mm; added acceleration at most " << worst_added
      << " m/s^2 (the raw legs' largest " << worst_leg << ")";
    return s.str();
  }
};

}  // namespace footmeasures
