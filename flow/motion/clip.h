// clip.h — a motion clip in world space, the currency between importers, the engine and the viewer.
#pragma once
#include "flow/motion/skeleton.h"

#include <Eigen/Core>

namespace flow {

// Column t of each matrix is frame t (so a matrix is exactly a C-order (T, 63) / (T, 3) array).
struct Clip {
  float fps = 20.0f;
  Eigen::MatrixXf markers;   // kPoseDim x T: world positions, metres, Y up, marker-major
  Eigen::MatrixXf controls;  // kControlDim x T (or empty): see features.h for the convention
  int frames() const { return static_cast<int>(markers.cols()); }
};

inline Eigen::Vector3f marker_at(const Eigen::MatrixXf& poses, int frame, int marker) {
  return poses.block<3, 1>(3 * marker, frame);
}

}  // namespace flow
