// augment.cpp — lateral mirroring and time reversal of features and clips (see augment.h).
#include "flow/motion/augment.h"

#include "flow/core/error.h"

#include <cmath>
#include <string>

namespace flow {
namespace {

// Swap left and right markers and negate x, frame by frame (body frame or world: the same rule).
Eigen::MatrixXf mirror_markers(const Eigen::MatrixXf& poses) {
  if (poses.rows() != kPoseDim)
    throw Error("mirror: poses have " + std::to_string(poses.rows()) + " rows, expected " + std::to_string(kPoseDim));
  Eigen::MatrixXf out(poses.rows(), poses.cols());
  for (int j = 0; j < kMarkers; ++j) {
    out.middleRows<3>(3 * j) = poses.middleRows<3>(3 * kMirror[j]);
    out.row(3 * j) *= -1.0f;
  }
  return out;
}

Eigen::MatrixXf mirror_controls(const Eigen::MatrixXf& controls) {
  if (controls.size() > 0 && controls.rows() != kControlDim)
    throw Error("mirror: controls have " + std::to_string(controls.rows()) + " rows, expected 3");
  Eigen::MatrixXf out = controls;
  if (out.size() > 0) out.bottomRows<2>() *= -1.0f;  // sideways and turn
  return out;
}

// c'_k = (-R(-dtheta) v, -dtheta) from c_{T-k}, v = (sideways, forward), c'_0 = c'_1.
Eigen::MatrixXf reverse_controls(const Eigen::MatrixXf& controls) {
  const int n = static_cast<int>(controls.cols());
  if (n == 0) return controls;
  if (controls.rows() != kControlDim)
    throw Error("time_reverse: controls have " + std::to_string(controls.rows()) + " rows, expected 3");
  Eigen::MatrixXf out(kControlDim, n);
  for (int k = 1; k < n; ++k) {
    const Eigen::Vector3d c = controls.col(n - k).cast<double>();
    const double turn = c[2], cs = std::cos(-turn), sn = std::sin(-turn);
    const double sideways = -(cs * c[1] + sn * c[0]), forward = -(-sn * c[1] + cs * c[0]);
    out.col(k) = Eigen::Vector3d(forward, sideways, -turn).cast<float>();
  }
  if (n > 1)
    out.col(0) = out.col(1);
  else
    out.col(0) = controls.col(0);
  return out;
}

Eigen::MatrixXf reverse_columns(const Eigen::MatrixXf& m) { return m.rowwise().reverse(); }

}  // namespace

Features mirror(const Features& features) {
  Features out = features;
  out.poses = mirror_markers(features.poses);
  out.controls = mirror_controls(features.controls);
  return out;
}

Features time_reverse(const Features& features) {
  Features out = features;
  out.poses = reverse_columns(features.poses);
  out.controls = reverse_controls(features.controls);
  if (features.frames() > 0) out.start = integrate_controls(features.start, features.controls).back();
  return out;
}

Clip mirror_x(const Clip& clip) {
  Clip out = clip;
  out.markers = mirror_markers(clip.markers);
  out.controls = mirror_controls(clip.controls);
  return out;
}

Clip time_reverse(const Clip& clip) {
  Clip out = clip;
  out.markers = reverse_columns(clip.markers);
  out.controls = reverse_controls(clip.controls);
  return out;
}

}  // namespace flow
