// features.h — MoGlow's representation: body-frame poses plus per-frame root controls, and back.
//
// Root: the Hip projected to the floor (y = 0), smoothed over time with a Gaussian filter, so the
// Hip keeps its natural sway in the body frame (an exactly-zero feature would make the likelihood
// degenerate). Heading: the facing direction, perpendicular to the mean of the hip line
// (RHipJoint - LHipJoint) and the shoulder line, smoothed the same way.
// Body frame at frame t: rotate by -heading_t about Y around root_t. Local axes: x = the character's
// left (sideways), y = up, z = forward.  world = root + R_y(heading) * local,
// R_y(h) = [[cos h, 0, sin h], [0, 1, 0], [-sin h, 0, cos h]], so heading 0 faces +z.
//
// Controls c_t (3 per frame, per-frame units, not per second):
//   c_t = (forward, sideways, turn): the root displacement from frame t-1 to t expressed in the body
//   frame of t-1 (forward = local z, sideways = local x, metres per frame) and the heading change
//   heading_t - heading_{t-1} (radians per frame, wrapped to (-pi, pi]). c_0 = c_1 by convention.
// Integrating the controls from the start state reproduces the root trajectory (to_world).
// The body<->world transforms below are the only ones: the generator, the viewer and the exporters
// place poses with them (in double; a pose is stored in float).
#pragma once
#include "flow/motion/clip.h"

#include <vector>

namespace flow {

struct RootState {
  double x = 0, z = 0, heading = 0;  // floor position (metres) and heading (radians)
};

struct Features {
  float fps = 20.0f;
  Eigen::MatrixXf poses;     // kPoseDim x T: markers in the body frame of their own frame
  Eigen::MatrixXf controls;  // kControlDim x T
  RootState start;           // root at frame 0
  int frames() const { return static_cast<int>(poses.cols()); }
};

struct FeatureOptions {
  float smoothing_s = 0.1f;  // Gaussian sigma (seconds) of the root-position and facing filters
};

Features to_features(const Clip& clip, const FeatureOptions& options = {});
Clip to_world(const Features& features);  // markers and controls

// The root trajectory (one RootState per frame) from a start state and controls.
std::vector<RootState> integrate_controls(const RootState& start, const Eigen::MatrixXf& controls);
// One frame of it: the root after control c = (forward, sideways, turn) from `prev`.
RootState advance_root(const RootState& prev, const float* control);
// Its inverse: the control that steps `from` to `to` (the turn wrapped to (-pi, pi]).
Eigen::Vector3f control_between(const RootState& from, const RootState& to);

// world = root + R_y(heading) * body, and back; one point.
Eigen::Vector3d world_from_body(const RootState& root, const Eigen::Vector3d& body);
Eigen::Vector3d body_from_world(const RootState& root, const Eigen::Vector3d& world);
// The same for the 21 markers of one pose (kPoseDim floats, marker-major xyz).
void place_pose(const float* body_pose, const RootState& root, float* world_pose);
void body_pose_of(const float* world_pose, const RootState& root, float* body_pose);

// Controls in per-frame model units from physical rates (m/s, m/s, degrees/s) at a frame rate.
Eigen::Vector3f controls_from_rates(float forward_mps, float sideways_mps, float turn_dps, float fps);

}  // namespace flow
