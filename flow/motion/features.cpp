// features.cpp — world clip <-> MoGlow features (see features.h for the conventions).
//
// Contents:  floor rotation and smoothing helpers · root and facing tracks · body<->world ·
//            to_features · integrate_controls · to_world · controls_from_rates
// Everything is computed in double and stored in float: the round trip stays well under 1 mm.
#include "flow/motion/features.h"

#include "flow/core/error.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace flow {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Floor {  // a floor-plane vector (x, z)
  double x = 0, z = 0;
};

// R_y(h) applied to (x, z): the body-frame vector in world axes (features.h).
Floor rotate(double h, double x, double z) {
  const double c = std::cos(h), s = std::sin(h);
  return {c * x + s * z, -s * x + c * z};
}

double wrap_angle(double a) {  // to (-pi, pi]
  a = std::remainder(a, 2 * kPi);
  return a <= -kPi ? a + 2 * kPi : a;
}

// Gaussian smoothing over time with point-reflected ends (x_{-k} = 2 x_0 - x_k), which keeps a
// constant-velocity path exactly unchanged instead of pulling its ends inward.
std::vector<Floor> smooth(const std::vector<Floor>& in, double sigma_frames) {
  const int n = static_cast<int>(in.size());
  if (sigma_frames < 1e-3 || n < 2) return in;
  const int radius = std::min(static_cast<int>(std::ceil(3 * sigma_frames)), n - 1);
  std::vector<double> weight(radius + 1);
  double total = 0;
  for (int k = 0; k <= radius; ++k) {
    weight[k] = std::exp(-0.5 * k * k / (sigma_frames * sigma_frames));
    total += k == 0 ? weight[k] : 2 * weight[k];
  }
  auto sample = [&](int t) -> Floor {
    if (t < 0) return {2 * in[0].x - in[-t].x, 2 * in[0].z - in[-t].z};
    if (t >= n) {
      const int m = 2 * (n - 1) - t;
      return {2 * in[n - 1].x - in[m].x, 2 * in[n - 1].z - in[m].z};
    }
    return in[t];
  };
  std::vector<Floor> out(n);
  for (int t = 0; t < n; ++t) {
    Floor acc;
    for (int k = -radius; k <= radius; ++k) {
      const Floor p = sample(t + k);
      acc.x += weight[std::abs(k)] * p.x;
      acc.z += weight[std::abs(k)] * p.z;
    }
    out[t] = {acc.x / total, acc.z / total};
  }
  return out;
}

Eigen::Vector3d marker(const Eigen::MatrixXf& poses, int t, int j) {
  return poses.block<3, 1>(3 * j, t).cast<double>();
}

// Per-frame facing (unit floor vector) from the hip and shoulder lines; frames where it is undefined
// (lines vertical or collapsed) take the last defined frame's facing (the first one's at the start).
std::vector<Floor> raw_facing(const Eigen::MatrixXf& markers) {
  const int n = static_cast<int>(markers.cols());
  std::vector<Floor> facing(n);
  std::vector<bool> defined(n, false);
  for (int t = 0; t < n; ++t) {
    Eigen::Vector3d across = Eigen::Vector3d::Zero();  // points from the left side to the right
    for (auto [left, right] : {std::pair{LHipJoint, RHipJoint}, std::pair{LShoulder, RShoulder}}) {
      const Eigen::Vector3d line = marker(markers, t, right) - marker(markers, t, left);
      if (line.norm() > 1e-9) across += line.normalized();
    }
    const double len = std::hypot(across.x(), across.z());
    if (len < 1e-6) continue;
    facing[t] = {across.z() / len, -across.x() / len};  // up x across
    defined[t] = true;
  }
  const auto first = std::find(defined.begin(), defined.end(), true);
  if (first == defined.end()) throw Error("to_features: no frame has a defined facing direction");
  int last = static_cast<int>(first - defined.begin());
  for (int t = 0; t < n; ++t) {
    if (defined[t])
      last = t;
    else
      facing[t] = facing[last];
  }
  return facing;
}

}  // namespace

// ---------------------------------------------------------------- body<->world
Eigen::Vector3d world_from_body(const RootState& root, const Eigen::Vector3d& body) {
  const Floor offset = rotate(root.heading, body.x(), body.z());
  return {root.x + offset.x, body.y(), root.z + offset.z};
}

Eigen::Vector3d body_from_world(const RootState& root, const Eigen::Vector3d& world) {
  const Floor local = rotate(-root.heading, world.x() - root.x, world.z() - root.z);
  return {local.x, world.y(), local.z};
}

void place_pose(const float* body_pose, const RootState& root, float* world_pose) {
  for (int j = 0; j < kMarkers; ++j)
    Eigen::Map<Eigen::Vector3f>(world_pose + 3 * j) =
        world_from_body(root, Eigen::Map<const Eigen::Vector3f>(body_pose + 3 * j).cast<double>()).cast<float>();
}

void body_pose_of(const float* world_pose, const RootState& root, float* body_pose) {
  for (int j = 0; j < kMarkers; ++j)
    Eigen::Map<Eigen::Vector3f>(body_pose + 3 * j) =
        body_from_world(root, Eigen::Map<const Eigen::Vector3f>(world_pose + 3 * j).cast<double>()).cast<float>();
}

RootState advance_root(const RootState& prev, const float* control) {
  const double forward = control[0], sideways = control[1], turn = control[2];
  const Floor step = rotate(prev.heading, sideways, forward);
  return {prev.x + step.x, prev.z + step.z, prev.heading + turn};
}

Features to_features(const Clip& clip, const FeatureOptions& options) {
  const int n = clip.frames();
  if (clip.markers.rows() != kPoseDim)
    throw Error("to_features: markers have " + std::to_string(clip.markers.rows()) + " rows, expected " +
                std::to_string(kPoseDim));
  if (n < 2) throw Error("to_features: a clip needs at least 2 frames, got " + std::to_string(n));
  if (!clip.markers.allFinite()) throw Error("to_features: markers contain NaN or infinite values");
  if (!(clip.fps > 0)) throw Error("to_features: fps must be positive");

  const double sigma = static_cast<double>(options.smoothing_s) * clip.fps;
  std::vector<Floor> root(n);
  for (int t = 0; t < n; ++t) root[t] = {clip.markers(3 * Hip, t), clip.markers(3 * Hip + 2, t)};
  root = smooth(root, sigma);
  std::vector<Floor> facing = smooth(raw_facing(clip.markers), sigma);

  std::vector<double> heading(n);
  for (int t = 0; t < n; ++t) {
    if (std::hypot(facing[t].x, facing[t].z) < 1e-9) facing[t] = t > 0 ? facing[t - 1] : Floor{0, 1};
    heading[t] = std::atan2(facing[t].x, facing[t].z);
  }

  Features f;
  f.fps = clip.fps;
  f.start = {root[0].x, root[0].z, heading[0]};
  f.poses.resize(kPoseDim, n);
  f.controls.resize(kControlDim, n);
  for (int t = 0; t < n; ++t) {
    body_pose_of(clip.markers.col(t).data(), {root[t].x, root[t].z, heading[t]}, f.poses.col(t).data());
    if (t == 0) continue;
    const Eigen::Vector3f control =
        control_between({root[t - 1].x, root[t - 1].z, heading[t - 1]}, {root[t].x, root[t].z, heading[t]});
    for (int i = 0; i < kControlDim; ++i) f.controls(i, t) = control[i];
  }
  f.controls.col(0) = f.controls.col(1);
  return f;
}

std::vector<RootState> integrate_controls(const RootState& start, const Eigen::MatrixXf& controls) {
  if (controls.rows() != kControlDim)
    throw Error("integrate_controls: controls have " + std::to_string(controls.rows()) + " rows, expected 3");
  if (!controls.allFinite()) throw Error("integrate_controls: controls contain NaN or infinite values");
  std::vector<RootState> states(controls.cols());
  if (states.empty()) return states;
  states[0] = start;
  for (size_t t = 1; t < states.size(); ++t)
    states[t] = advance_root(states[t - 1], controls.col(Eigen::Index(t)).data());
  return states;
}

Clip to_world(const Features& features) {
  const int n = features.frames();
  if (features.poses.rows() != kPoseDim)
    throw Error("to_world: poses have " + std::to_string(features.poses.rows()) + " rows, expected " +
                std::to_string(kPoseDim));
  if (features.controls.cols() != n)
    throw Error("to_world: " + std::to_string(features.controls.cols()) + " controls for " + std::to_string(n) +
                " frames");
  if (!features.poses.allFinite()) throw Error("to_world: poses contain NaN or infinite values");

  const std::vector<RootState> root = integrate_controls(features.start, features.controls);
  Clip clip;
  clip.fps = features.fps;
  clip.controls = features.controls;
  clip.markers.resize(kPoseDim, n);
  for (int t = 0; t < n; ++t) place_pose(features.poses.col(t).data(), root[t], clip.markers.col(t).data());
  return clip;
}

Eigen::Vector3f control_between(const RootState& from, const RootState& to) {
  const Floor step = rotate(-from.heading, to.x - from.x, to.z - from.z);
  return Eigen::Vector3d(step.z, step.x, wrap_angle(to.heading - from.heading)).cast<float>();
}

Eigen::Vector3f controls_from_rates(float forward_mps, float sideways_mps, float turn_dps, float fps) {
  if (!(fps > 0)) throw Error("controls_from_rates: fps must be positive, got " + std::to_string(fps));
  return Eigen::Vector3f(forward_mps / fps, sideways_mps / fps, static_cast<float>(turn_dps * kPi / 180.0 / fps));
}

}  // namespace flow
