// clip.h — a motion clip in world space, the currency between importers, the engine and the viewer.
#pragma once
#include "flow/motion/skeleton.h"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace flow {

// Column t of each matrix is frame t (so a matrix is exactly a C-order (T, 63) / (T, 3) array).
struct Clip {
  float fps = 20.0f;
  Eigen::MatrixXf markers;   // kPoseDim x T: world positions, metres, Y up, marker-major
  Eigen::MatrixXf controls;  // kControlDim x T (or empty): see features.h for the convention
  // Gaps of a mocap take (gaps.h): per frame, true for a marker that was not seen (NaN in an NPZ,
  // an empty CSV cell). Empty = every marker seen. Under a gap `markers` holds a placeholder (the
  // linear fill between the seen frames around it), never data.
  std::vector<std::array<bool, kMarkers>> unseen;
  int frames() const { return static_cast<int>(markers.cols()); }
  bool has_gaps() const { return !unseen.empty(); }
};

// Frames [begin, end) of a clip (0 <= begin < end <= frames): markers, controls and gaps.
inline Clip clip_span(const Clip& clip, int begin, int end) {
  Clip out;
  out.fps = clip.fps;
  out.markers = clip.markers.middleCols(begin, end - begin);
  if (clip.controls.cols() == clip.markers.cols()) out.controls = clip.controls.middleCols(begin, end - begin);
  if (clip.has_gaps()) out.unseen.assign(clip.unseen.begin() + begin, clip.unseen.begin() + end);
  return out;
}

inline Eigen::Vector3f marker_at(const Eigen::MatrixXf& poses, int frame, int marker) {
  return poses.block<3, 1>(3 * marker, frame);
}

}  // namespace flow
