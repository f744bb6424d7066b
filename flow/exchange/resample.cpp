#include "flow/exchange/resample.h"

#include <algorithm>
#include <cmath>

namespace flow {
namespace {

// Source frame index and blend weight for output frame k.
struct Blend {
  int i = 0;
  double a = 0;
};

Blend source_position(int k, int frames, double from_fps, double to_fps) {
  const double s = k * from_fps / to_fps;
  Blend b;
  b.i = std::min(static_cast<int>(std::floor(s)), std::max(frames - 2, 0));
  b.a = frames > 1 ? std::clamp(s - b.i, 0.0, 1.0) : 0.0;
  return b;
}

}  // namespace

int resampled_frame_count(int frames, double from_fps, double to_fps) {
  if (frames <= 1) return frames;
  // A BVH's "Frame Time: 0.033333" is 30.0003 fps: resampling it to 30 must keep every frame, so
  // an output frame that lands within a thousandth of a source frame of the end still counts.
  const double last_source_frame = (frames - 1) * to_fps / from_fps;
  return static_cast<int>(std::floor(last_source_frame + 1e-3)) + 1;
}

Eigen::MatrixXd resample_bvh_positions(const Bvh& bvh, double fps) {
  const int count = resampled_frame_count(bvh.frames, bvh.fps(), fps);
  const size_t joints = bvh.joints.size();
  Eigen::MatrixXd world(3 * joints, count);
  LocalPose p0, p1, blended;
  blended.rotation.resize(joints);
  blended.translation.resize(joints);
  for (int k = 0; k < count; ++k) {
    const Blend b = source_position(k, bvh.frames, bvh.fps(), fps);
    local_pose(bvh, b.i, p0);
    local_pose(bvh, std::min(b.i + 1, bvh.frames - 1), p1);
    for (size_t j = 0; j < joints; ++j) {
      blended.rotation[j] = p0.rotation[j].slerp(b.a, p1.rotation[j]);
      blended.translation[j] = (1 - b.a) * p0.translation[j] + b.a * p1.translation[j];
    }
    forward_kinematics(bvh, blended, world.col(k));
  }
  return world;
}

Eigen::MatrixXf resample_linear(const Eigen::MatrixXf& frames, double from_fps, double to_fps) {
  const int n = static_cast<int>(frames.cols());
  const int count = resampled_frame_count(n, from_fps, to_fps);
  Eigen::MatrixXf out(frames.rows(), count);
  for (int k = 0; k < count; ++k) {
    const Blend b = source_position(k, n, from_fps, to_fps);
    const int j = std::min(b.i + 1, n - 1);
    out.col(k) = (1.0f - static_cast<float>(b.a)) * frames.col(b.i) + static_cast<float>(b.a) * frames.col(j);
  }
  return out;
}

}  // namespace flow
