// resample.h — change a motion's frame rate by interpolation.
//
// BVH motion is resampled in joint space (slerp of each joint's local rotation, lerp of its local
// translation) and only then put through forward kinematics, so bones stay rigid; interpolating
// world positions would shorten bones wherever a limb swings. Marker clips without a skeleton (npz)
// get a plain linear resampler. Both keep the first frame and the clip's duration: the output has
// floor(duration * to_fps) + 1 frames, frame k at time k / to_fps.
#pragma once
#include "flow/io/bvh.h"

#include <Eigen/Core>

namespace flow {

int resampled_frame_count(int frames, double from_fps, double to_fps);

// World positions of every joint (3J x T', file units) at `fps`.
Eigen::MatrixXd resample_bvh_positions(const Bvh& bvh, double fps);

// Linear interpolation between columns (each column one frame).
Eigen::MatrixXf resample_linear(const Eigen::MatrixXf& frames, double from_fps, double to_fps);

}  // namespace flow
