#include "app/viewer/viewer_scene.h"

#include "engine/spring.h"
#include "flow/core/error.h"

#include <cmath>

namespace app {

const glm::vec4 kModelColors[2] = {{0.96f, 0.58f, 0.24f, 1.0f}, {0.30f, 0.62f, 0.98f, 1.0f}};
const glm::vec4 kMissingColor{0.95f, 0.22f, 0.25f, 1.0f};
const glm::vec4 kReconstructedColor{0.45f, 0.90f, 0.55f, 1.0f};
const glm::vec4 kContactColor{0.98f, 0.92f, 0.35f, 1.0f};
const glm::vec4 kGhostColor{0.80f, 0.85f, 0.95f, 0.30f};
const glm::vec4 kDesiredColor{0.98f, 0.92f, 0.35f, 0.85f};

namespace {

glm::vec3 marker(const float* pose, int j) { return {pose[3 * j], pose[3 * j + 1], pose[3 * j + 2]}; }
glm::vec4 shade(const glm::vec4& c, float k) { return {glm::vec3(c) * k, c.a}; }

void add_skeleton(engine::Scene& scene, const float* pose, const MarkerMask& missing, const glm::vec4& color,
                  bool reconstructed, const bool contact[2]) {
  using namespace flow;
  for (int b = 0; b < kBones; ++b) {
    const int child = bone_child(b), parent = bone_parent(b);
    const bool gone = missing[child] || missing[parent];
    const float radius = (child == Head ? 0.05f : child >= LShoulder ? 0.018f : 0.024f);
    engine::Capsule c{marker(pose, parent), radius, marker(pose, child), engine::kSolid, shade(color, 0.82f)};
    if (gone)
      c.style = reconstructed ? engine::kSolid : engine::kGhost,
      c.color = reconstructed ? shade(kReconstructedColor, 0.8f) : glm::vec4(glm::vec3(kMissingColor), 0.35f);
    scene.capsules.push_back(c);
  }
  for (int j = 0; j < kMarkers; ++j) {
    engine::Capsule s{marker(pose, j), j == Head ? 0.1f : kJointRadius, marker(pose, j), engine::kSolid, color};
    if (missing[j]) {
      s.style = reconstructed ? engine::kSolid : engine::kHollow;
      s.color = reconstructed ? kReconstructedColor : kMissingColor;
      s.radius *= 1.25f;
    } else if ((j == LHeel && contact[0]) || (j == RHeel && contact[1])) {
      s.color = kContactColor;
    }
    scene.capsules.push_back(s);
  }
}

void add_ghost(engine::Scene& scene, const float* pose) {
  for (int b = 0; b < flow::kBones; ++b)
    scene.capsules.push_back(
        {marker(pose, flow::bone_parent(b)), 0.02f, marker(pose, flow::bone_child(b)), engine::kGhost, kGhostColor});
  for (int j = 0; j < flow::kMarkers; ++j)
    scene.capsules.push_back({marker(pose, j), 0.03f, marker(pose, j), engine::kGhost, kGhostColor});
}

// Where the root will go if the current command is held (the spring's own prediction).
void add_desired_path(const ViewerState& state, engine::Scene& scene) {
  const DriveState& d = state.drive;
  const engine::DriveAxes& a = d.axes;
  const float speed = d.walk_speed + (d.run_speed - d.walk_speed) * a.run;
  constexpr int kSteps = 40;  // 2 s
  glm::vec3 path[kSteps + 1];
  path[0] = d.position;
  glm::vec3 position = d.position, velocity = d.velocity, acceleration = d.acceleration;
  float heading = d.heading, turn_rate = d.turn_rate, turn_acceleration = d.turn_acceleration;
  for (int i = 1; i <= kSteps; ++i) {
    const glm::vec3 goal = glm::vec3(std::sin(heading), 0, std::cos(heading)) * (a.forward * speed) +
                           glm::vec3(std::cos(heading), 0, -std::sin(heading)) * (a.sideways * d.sideways_speed);
    engine::spring_character_update(position, velocity, acceleration, goal, d.halflife, 0.05f);
    engine::spring_character_update(heading, turn_rate, turn_acceleration, a.turn * d.turn_speed, d.turn_halflife,
                                    0.05f);
    path[i] = position;
  }
  engine::add_ground_path(scene, path, kSteps + 1, kDesiredColor, 0.05f, 0.4f);
  const glm::vec3 facing(std::sin(d.heading), 0.0f, std::cos(d.heading));
  const glm::vec3 arrow[2] = {d.position, d.position + 0.45f * facing};
  engine::add_ground_path(scene, arrow, 2, glm::vec4(1.0f, 1.0f, 1.0f, 0.55f), 0.025f);
}

// The authored path (viewer_author.h) on the floor: its curve, a ring at each waypoint (wider where
// the character stops), the first one brighter; drawn while it is being drawn and under its takes.
void add_author_path(const ViewerState& state, engine::Scene& scene) {
  const flow::Path& path = state.author.path;
  const glm::vec4 ring_color(1.0f, 0.85f, 0.3f, 0.9f), curve_color(1.0f, 0.85f, 0.3f, 0.6f);
  for (size_t i = 0; i < path.waypoints.size(); ++i) {
    const flow::Waypoint& w = path.waypoints[i];
    const float radius = w.stop_s > 0 ? 0.22f : 0.14f;
    engine::add_ground_ring(scene, {float(w.x), 0.0f, float(w.z)}, radius, i == 0 ? 0.045f : 0.03f, ring_color);
  }
  try {
    const flow::PathCurve curve = flow::make_curve(path, 0.1);
    std::vector<glm::vec3> points;
    for (const Eigen::Vector2d& p : curve.points) points.emplace_back(float(p.x()), 0.0f, float(p.y()));
    engine::add_ground_path(scene, points.data(), static_cast<int>(points.size()), curve_color, 0.035f);
  } catch (const flow::Error&) {  // fewer than two waypoints, or two on one spot: rings only
  }
}

}  // namespace

void build_slot_scene(const ViewerState& state, int slot_index, float alpha, engine::Scene& scene) {
  const Slot& slot = state.slots[slot_index];
  const auto pose = displayed_pose(slot, alpha);
  const PlotHistory& p = slot.plots;
  const bool contact[2] = {!p.left_heel_speed.empty() && p.left_heel_speed.back() < state.v_tol,
                           !p.right_heel_speed.empty() && p.right_heel_speed.back() < state.v_tol};
  const bool reconstructed = slot_index == 0 && showing_reconstruction(state);
  add_skeleton(scene, pose.data(), slot.current.missing, slot.color, reconstructed, contact);
  for (int side = 0; side < 2; ++side)
    if (contact[side]) {
      const glm::vec3 heel = marker(pose.data(), side ? flow::RHeel : flow::LHeel);
      engine::add_ground_ring(scene, {heel.x, 0.0f, heel.z}, 0.09f, 0.018f, glm::vec4(glm::vec3(kContactColor), 0.8f));
    }
  const bool has_truth = state.mode != Mode::Drive && state.playback.clip.frames() > 0;
  if (has_truth && state.show_ghost && state.mode == Mode::Reconstruct)
    add_ghost(scene, state.playback.clip.markers.col(static_cast<int>(state.playback.cursor)).data());
  if (slot_index == 0 && state.mode != Mode::Reconstruct) add_author_path(state, scene);
  if (state.mode == Mode::Drive && state.show_trails) {
    // The root the controls asked for (thin, pale) under the path the body actually took (its Hip).
    if (state.drive_trail.size() > 1) {
      std::vector<glm::vec3> past(state.drive_trail.rbegin(), state.drive_trail.rend());
      engine::add_ground_path(scene, past.data(), static_cast<int>(past.size()),
                              glm::vec4(glm::vec3(kDesiredColor), 0.45f), 0.018f, 0.0f);
    }
    if (slot.body_trail.size() > 1) {
      std::vector<glm::vec3> walked(slot.body_trail.rbegin(), slot.body_trail.rend());
      walked.insert(walked.begin(), glm::vec3(pose[3 * flow::Hip], 0.0f, pose[3 * flow::Hip + 2]));
      engine::add_ground_path(scene, walked.data(), static_cast<int>(walked.size()),
                              glm::vec4(glm::vec3(slot.color), 0.75f), 0.04f, 0.0f);
    }
    add_desired_path(state, scene);
  }
}

}  // namespace app
