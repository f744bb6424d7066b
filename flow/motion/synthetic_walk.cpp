// synthetic_walk.cpp — the synthetic walker (see synthetic_walk.h).
#include "flow/motion/synthetic_walk.h"

#include <algorithm>
#include <cmath>

namespace flow {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

RootState walk_path_at(const WalkOptions& o, double time) {
  const double w = o.turn_dps * kPi / 180.0, h = o.heading0 + w * time;
  if (std::abs(w) < 1e-12) return {o.x0 + o.speed * time * std::sin(h), o.z0 + o.speed * time * std::cos(h), h};
  const double r = o.speed / w;  // facing (sin h, cos h) is the direction of motion
  return {o.x0 + r * (std::cos(o.heading0) - std::cos(h)), o.z0 + r * (std::sin(h) - std::sin(o.heading0)), h};
}

Walk synthetic_walk(const WalkOptions& o) {
  const int frames = static_cast<int>(std::lround(o.seconds * o.fps));
  Walk walk;
  walk.clip.fps = o.fps;
  walk.clip.markers.resize(kPoseDim, frames);
  // Body-frame offsets (x left, y up, z forward) of the upper body; legs are placed per frame.
  struct Offset {
    int marker;
    double x, y, z;
  };
  const Offset upper[] = {{LowerBack, 0, 1.05, 0},  {Spine, 0, 1.25, 0},           {Neck, 0, 1.5, 0},
                          {Head, 0, 1.65, 0.05},    {LShoulder, 0.18, 1.45, 0},    {LElbow, 0.2, 1.2, 0},
                          {LHand, 0.2, 0.95, 0.05}, {LHandIndex, 0.2, 0.87, 0.07}, {RShoulder, -0.18, 1.45, 0},
                          {RElbow, -0.2, 1.2, 0},   {RHand, -0.2, 0.95, 0.05},     {RHandIndex, -0.2, 0.87, 0.07}};
  for (int t = 0; t < frames; ++t) {
    const double time = t / static_cast<double>(o.fps);
    const RootState s = walk_path_at(o, time);
    walk.path.push_back(s);
    const double sway = o.sway_m * std::sin(2 * kPi * time / o.cycle_s);
    auto put = [&](int m, const Eigen::Vector3d& p) { walk.clip.markers.block<3, 1>(3 * m, t) = p.cast<float>(); };
    put(Hip, world_from_body(s, {sway, 0.95, 0}));
    for (const Offset& u : upper) put(u.marker, world_from_body(s, {u.x + sway, u.y, u.z}));
    for (int side = 0; side < 2; ++side) {
      const double lateral = side == 0 ? 0.1 : -0.1;
      const double cycle = time / o.cycle_s - 0.5 * side;  // right foot half a cycle later
      const double k = std::floor(cycle), u = cycle - k;
      // Heel position of stance `step` at stance phase u in [0, 0.6]: planted at mid-stance, sliding
      // forward through it at slide_mps.
      auto footprint = [&](double step, double u) {
        const RootState at = walk_path_at(o, (step + 0.3 + 0.5 * side) * o.cycle_s);
        return world_from_body(at, {lateral, 0.08, o.slide_mps * (u - 0.3) * o.cycle_s});
      };
      const bool stance = u < 0.6;
      Eigen::Vector3d heel = footprint(k, std::min(u, 0.6));
      if (!stance) {
        const double a = (u - 0.6) / 0.4, smooth = a * a * (3 - 2 * a);
        heel = (1 - smooth) * footprint(k, 0.6) + smooth * footprint(k + 1, 0.0);
        heel.y() += 0.1 * std::sin(kPi * a);
      }
      walk.contact[side].push_back(stance);
      const int hip = side == 0 ? LHipJoint : RHipJoint, knee = side == 0 ? LKnee : RKnee;
      const int heel_m = side == 0 ? LHeel : RHeel, toe = side == 0 ? LToe : RToe;
      const Eigen::Vector3d hip_p = world_from_body(s, {lateral + sway, 0.9, 0});
      const Eigen::Vector3d forward(std::sin(s.heading), 0, std::cos(s.heading));
      put(hip, hip_p);
      put(knee, 0.5 * (hip_p + heel) + 0.05 * forward);
      put(heel_m, heel);
      put(toe, heel + Eigen::Vector3d(0, -0.05, 0) + 0.15 * forward);
    }
  }
  return walk;
}

int count_stances(const std::vector<bool>& contact, int min_frames) {
  int runs = 0, length = 0;
  for (size_t i = 0; i <= contact.size(); ++i) {
    if (i < contact.size() && contact[i])
      ++length;
    else {
      runs += length >= min_frames;
      length = 0;
    }
  }
  return runs;
}

}  // namespace flow
