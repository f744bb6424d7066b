// viewer_sim.cpp — the fixed-step simulation: drive springs → controls → characters → plots, take.
#include "app/viewer/viewer_state.h"

#include "engine/spring.h"
#include "flow/core/error.h"
#include "flow/model/control_range.h"
#include "flow/model/marker_set.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>
#include <sstream>

namespace app {
namespace {

glm::vec3 forward_of(float heading) { return {std::sin(heading), 0.0f, std::cos(heading)}; }
glm::vec3 left_of(float heading) { return {std::cos(heading), 0.0f, -std::sin(heading)}; }

// What every shown model was trained on (flow/model/control_range.h); unbounded for playback.
flow::ControlRange drive_range(const ViewerState& state) {
  flow::ControlRange range;
  for (int s = 0; s < slot_count(state); ++s)
    if (const auto& model = state.slots[s].source.model) range = flow::intersect(range, flow::control_range(*model));
  return range;
}

// Moves the driven root one tick; returns the control c_t (per-frame units, features.h). The goal
// rates are held to `range`; `d.held` says whether they had to be.
Eigen::Vector3f update_drive(DriveState& d, const engine::DriveAxes& axes, float dt, const flow::ControlRange& range) {
  d.axes = axes;
  const float speed = d.walk_speed + (d.run_speed - d.walk_speed) * axes.run;
  const Eigen::Vector3f asked(axes.forward * speed, axes.sideways * d.sideways_speed, axes.turn * d.turn_speed);
  const Eigen::Vector3f rates = range.clamp(asked);
  d.held = rates != asked;
  const glm::vec3 goal = forward_of(d.heading) * rates[0] + left_of(d.heading) * rates[1];
  const glm::vec3 old_position = d.position;
  const float old_heading = d.heading;
  engine::spring_character_update(d.position, d.velocity, d.acceleration, goal, d.halflife, dt);
  engine::spring_character_update(d.heading, d.turn_rate, d.turn_acceleration, rates[2], d.turn_halflife, dt);
  const glm::vec3 moved = d.position - old_position;
  return {glm::dot(moved, forward_of(old_heading)), glm::dot(moved, left_of(old_heading)), d.heading - old_heading};
}

float heel_speed(const CharacterFrame& a, const CharacterFrame& b, int heel) {
  const float dx = b.markers[3 * heel] - a.markers[3 * heel], dz = b.markers[3 * heel + 2] - a.markers[3 * heel + 2];
  return std::sqrt(dx * dx + dz * dz) * kModelFps;
}

template <class T>
void push_limited(std::deque<T>& q, T value) {
  q.push_back(value);
  if (static_cast<int>(q.size()) > PlotHistory::kCapacity) q.pop_front();
}

void record_plots(ViewerState& state, Slot& slot) {
  PlotHistory& p = slot.plots;
  const Eigen::Map<const Eigen::MatrixXf> pose(slot.current.markers.data(), flow::kPoseDim, 1);
  const auto lengths = flow::bone_lengths_at(pose, 0);
  double squared = 0.0;
  const Eigen::VectorXf& bones = slot_reference_bones(state, slot);
  for (int b = 0; b < flow::kBones; ++b) {
    const float reference = bones.size() == flow::kBones ? bones[b] : lengths[b];
    p.bone_deviation[b] = lengths[b] - reference;
    squared += p.bone_deviation[b] * p.bone_deviation[b];
  }
  push_limited(p.time, static_cast<float>(state.ticks * kTickSeconds));
  push_limited(p.left_heel_speed, heel_speed(slot.previous, slot.current, flow::LHeel));
  push_limited(p.right_heel_speed, heel_speed(slot.previous, slot.current, flow::RHeel));
  push_limited(p.bone_rmse, static_cast<float>(std::sqrt(squared / flow::kBones)));
  push_limited(p.log_likelihood, slot.current.log_likelihood);
  flow::push_pose(p.footsteps, slot.current.markers.data());
  flow::analyze(p.footsteps);  // once per model frame, not per rendered frame: the sweep is 800 passes
  flow::push_pose(p.skate, slot.current.markers.data());
  flow::analyze(p.skate);
}

// A diverged character stops on its last good pose; the rest of the app goes on.
void freeze(ViewerState& state, Slot& slot) {
  slot.frozen = true;
  slot.frozen_tick = state.ticks;
  slot.current = slot.previous;
  slot.current.diverged = true;
  std::fprintf(stderr, "flowstep: %s diverged at t = %.2f s; frozen until reset\n", slot.source.name.c_str(),
               state.ticks * kTickSeconds);
}

void record_take(Take& take, const CharacterFrame& frame, const Eigen::Vector3f& control) {
  take.markers.insert(take.markers.end(), frame.markers.begin(), frame.markers.end());
  take.controls.insert(take.controls.end(), control.data(), control.data() + 3);
  take.log_likelihood.push_back(frame.log_likelihood);
  for (bool m : frame.missing) take.missing.push_back(m ? 1 : 0);
  take.feet_locked = take.feet_locked || frame.feet_locked;
  take.root_followed = take.root_followed || frame.root_followed;
  ++take.frames;
}

void tick_playback(ViewerState& state) {
  Playback& pb = state.playback;
  const int frames = pb.clip.frames();
  if (frames == 0) return;
  if (pb.playing) pb.cursor = std::fmod(pb.cursor + pb.clip.fps * kTickSeconds, static_cast<double>(frames));
  Slot& slot = state.slots[0];
  slot.previous = slot.current;
  const int frame = static_cast<int>(pb.cursor);
  // Reconstruct mode plays the fill once it is there; until then the clip with its holes.
  const bool filled = showing_reconstruction(state);
  const flow::Reconstruction& fill = state.reconstruction.result.fill;
  const Eigen::MatrixXf& markers = filled ? fill.clip.markers : pb.clip.markers;
  std::copy_n(markers.col(frame).data(), flow::kPoseDim, slot.current.markers.begin());
  slot.current.missing = filled ? state.reconstruction.key.missing : state.missing;
  slot.current.log_likelihood = filled ? fill.log_likelihood[frame] : std::numeric_limits<float>::quiet_NaN();
  if (pb.playing) record_plots(state, slot);
}

}  // namespace

int slot_count(const ViewerState& state) { return state.compare && state.mode == Mode::Drive ? 2 : 1; }

const Eigen::VectorXf& slot_reference_bones(const ViewerState& state, const Slot& slot) {
  return slot.source.bone_lengths.size() == flow::kBones ? slot.source.bone_lengths : state.reference_bones;
}

bool showing_reconstruction(const ViewerState& state) {
  const ReconstructState& r = state.reconstruction;
  return state.mode == Mode::Reconstruct && r.ready && r.key.clip == state.playback.clip.markers.data() &&
         r.key.frames == state.playback.clip.frames() && r.result.fill.clip.frames() == state.playback.clip.frames();
}

void set_status(ViewerState& state, const std::string& message) {
  state.status = message;
  state.status_until = state.clock + 6.0;
}

void reset_simulation(ViewerState& state) {
  state.drive = DriveState{};
  state.drive_trail.clear();
  state.ticks = 0;
  for (Slot& slot : state.slots) {
    if (slot.source.reset) slot.source.reset(state.seed, state.missing);
    slot.frozen = false;
    slot.frozen_tick = -1;
    slot.body_trail.clear();
    slot.plots = PlotHistory{};
    slot.take = Take{};
    slot.take.model = slot.source.is_model ? slot.source.name : "";
    CharacterInput still;  // the first frame, standing at the origin
    still.missing = state.missing;
    still.temperature = state.temperature;
    still.lock_feet = lock_feet_on(state);
    still.root_motion = root_motion_on(state);
    slot.current = CharacterFrame{};
    if (slot.source.tick) slot.source.tick(still, slot.current);
    slot.previous = slot.current;
    if (slot.current.diverged) freeze(state, slot);
  }
}

void simulation_tick(ViewerState& state, const engine::DriveAxes& axes) {
  if (state.mode != Mode::Drive) {
    tick_playback(state);
    ++state.ticks;
    return;
  }
  const flow::ControlRange range = drive_range(state);
  const bool was_held = state.drive.held;
  const Eigen::Vector3f control = update_drive(state.drive, axes, static_cast<float>(kTickSeconds), range);
  if (state.drive.held && !was_held) set_status(state, "held to the models' range: " + flow::describe(range));
  CharacterInput input;
  input.control = control;
  input.root = {state.drive.position.x, state.drive.position.z, state.drive.heading};
  input.missing = state.missing;
  input.temperature = state.temperature;
  input.lock_feet = lock_feet_on(state);
  input.root_motion = root_motion_on(state);
  auto step_slot = [&input](Slot& slot) {
    slot.previous = slot.current;
    if (slot.frozen || !slot.source.tick) return;
    const auto start = std::chrono::steady_clock::now();
    slot.source.tick(input, slot.current);  // both slots see the same controls, mask and seed
    slot.engine_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    slot.engine_ms_average += (slot.engine_ms - slot.engine_ms_average) * (slot.engine_ms_average > 0.0 ? 0.05 : 1.0);
  };
  // Two characters step on two threads: each slot owns its generator (viewer_model.cpp), and
  // between frames the rasterizer's threads leave the second core idle.
  std::future<void> second;
  if (slot_count(state) > 1) second = std::async(std::launch::async, step_slot, std::ref(state.slots[1]));
  step_slot(state.slots[0]);
  if (second.valid()) second.get();
  for (int s = 0; s < slot_count(state); ++s) {
    Slot& slot = state.slots[s];
    if (slot.frozen || !slot.source.tick) continue;
    if (slot.current.diverged) {
      freeze(state, slot);
      continue;
    }
    record_plots(state, slot);
    record_take(slot.take, slot.current, control);
    const float* hip = &slot.current.markers[3 * flow::Hip];
    slot.body_trail.push_back({hip[0], 0.0f, hip[2]});
    if (slot.body_trail.size() > 240) slot.body_trail.pop_front();
  }
  state.drive_trail.push_back(state.drive.position);
  if (state.drive_trail.size() > 240) state.drive_trail.erase(state.drive_trail.begin());
  ++state.ticks;
}

MarkerMask missing_from_text(const std::string& text, std::uint64_t seed) {
  // flow/model/marker_set.h's syntax, plus the viewer's older spellings (left_arm, random30).
  std::string spelled;
  std::istringstream items(text);
  for (std::string item; std::getline(items, item, ',');) {
    if (item == "random30")
      item = "random:0.3:" + std::to_string(seed);
    else if (!flow::marker_index(item))
      std::replace(item.begin(), item.end(), '_', '-');
    spelled += (spelled.empty() ? "" : ",") + item;
  }
  return flow::parse_markers(spelled.empty() ? "none" : spelled);
}

std::array<float, flow::kPoseDim> displayed_pose(const Slot& slot, float alpha) {
  std::array<float, flow::kPoseDim> pose;
  for (int i = 0; i < flow::kPoseDim; ++i)
    pose[i] = slot.previous.markers[i] + alpha * (slot.current.markers[i] - slot.previous.markers[i]);
  return pose;
}

}  // namespace app
