// viewer_state.h — everything the viewer knows, in plain structs; the panels read and edit it,
// viewer_sim.cpp advances it one model tick at a time, viewer_scene.cpp turns it into geometry.
//
// Contents: options · drive state · per-character slot (source, frames, plots, take) · playback ·
//           ViewerState · the simulation functions (viewer_sim.cpp)
#pragma once
#include "app/viewer/script.h"
#include "app/viewer/viewer_author.h"
#include "app/viewer/viewer_character.h"
#include "app/viewer/viewer_model.h"
#include "app/viewer/viewer_reconstruct.h"
#include "engine/camera.h"
#include "engine/capture.h"
#include "engine/input.h"
#include "flow/exchange/clip_io.h"
#include "flow/exchange/retarget.h"
#include "flow/motion/foot_contact.h"
#include "flow/motion/metrics.h"

#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace app {

constexpr float kModelFps = 20.0f;  // the simulation's fixed tick rate, decoupled from rendering
constexpr double kTickSeconds = 1.0 / kModelFps;

struct ViewerOptions {
  std::string model, compare_model, clip, missing, script, screenshot, record;
  std::string video;                     // record the run into this file (or PNG folder ending in '/')
  flow::UpAxis up = flow::UpAxis::Auto;  // of a BVH --clip
  int frames = 0;                        // > 0: quit after this many rendered frames
  int width = 1280, height = 720;
  int msaa = -1;  // samples; -1: 4 on a GPU, 0 under software OpenGL (llvmpipe)
  bool benchmark = false;
  bool random_models = false;  // development: STMG vs MG of random weights (labelled so)
  bool ui_cache = true;        // draw the docked panels again only where they change (engine/ui_layer.h)
};

enum class Mode { Drive, Playback, Reconstruct };

// The root driven by the user, through critically damped springs (engine/spring.h).
struct DriveState {
  glm::vec3 position{0.0f}, velocity{0.0f}, acceleration{0.0f};  // floor plane, m, m/s, m/s^2
  float heading = 0.0f, turn_rate = 0.0f, turn_acceleration = 0.0f;
  engine::DriveAxes axes;                                            // what was asked at the last tick
  float walk_speed = 1.4f, run_speed = 3.0f, sideways_speed = 0.9f;  // m/s
  float turn_speed = 1.75f;                                          // rad/s
  float halflife = 0.3f, turn_halflife = 0.2f;                       // s
  bool held = false;  // the last tick's command lay beyond the models' range and was held to it
};

// The last few seconds of one character, for the live plots.
struct PlotHistory {
  static constexpr int kCapacity = 200;  // 10 s at the model rate
  std::deque<float> time, left_heel_speed, right_heel_speed, bone_rmse, log_likelihood;
  std::array<float, flow::kBones> bone_deviation{};  // latest frame, metres
  flow::FootstepWindow footsteps = flow::make_footstep_window(10.0f, kModelFps);
  flow::SkateWindow skate = flow::make_skate_window(4.0f, kModelFps);  // the heels' skating, last 4 s
};

// The recorded take of one character: what --record and the export panel write.
struct Take {
  std::vector<float> markers, controls, log_likelihood;  // frame-major: 63, 3, 1 per frame
  std::vector<std::uint8_t> missing;                     // 21 per frame, 1 = missing
  int frames = 0;
  std::string model;           // the model that made it ("" for playback)
  bool feet_cleaned = false;   // markers went through foot_cleanup.h
  bool feet_locked = false;    // some frame was made with live foot locking
  bool root_followed = false;  // some frame's root followed its feet (root_follow.h)
};

struct Slot {
  CharacterSource source;
  int choice = -1;                   // index into ViewerState::models, -1 for playback
  CharacterFrame previous, current;  // the display interpolates between them
  bool frozen = false;               // diverged: stops until reset
  int frozen_tick = -1;              // the tick it diverged at
  double engine_ms = 0.0;            // time spent in source.tick at the last tick
  double engine_ms_average = 0.0;    // smoothed over about a second, for the HUD
  glm::vec4 color{1.0f};
  std::deque<glm::vec3> body_trail;  // the Hip on the floor: the path the model actually walked
  PlotHistory plots;
  Take take;
};

struct Playback {
  flow::Clip clip;
  std::string path;
  flow::ClipOrigin origin;  // its metadata's: a generated clip is not labelled ground truth
  double cursor = 0.0;      // frame
  bool playing = true;
};

struct ViewerState {
  ViewerOptions options;
  Mode mode = Mode::Drive;
  bool compare = false, paused = false, tick_once = false;
  float temperature = 0.8f;
  std::uint64_t seed = 1;
  float v_tol = 0.15f;  // m/s: heel contact when slower

  DriveState drive;
  std::vector<glm::vec3> drive_trail;  // the root's past positions
  Slot slots[2];
  std::vector<ModelChoice> models;  // what a slot can run (bundled, --model/--compare, development)
  DefaultChoices defaults;          // what each slot runs, by view, until the user picks (viewer_model.h)
  bool slot_picked[2] = {false, false};
  std::string note;  // shown over the view when no model is running, and why
  MarkerMask missing{};
  Playback playback;
  ReconstructState reconstruction;
  AuthorState author;               // the path, the takes and their edits (viewer_author.h)
  Eigen::VectorXf reference_bones;  // metres, kBones: for sources without their own

  engine::Camera camera;
  Script script;
  double clock = 0.0;        // viewer time, seconds
  double accumulator = 0.0;  // unsimulated time
  int ticks = 0, rendered_frames = 0;
  bool show_ghost = true, show_trails = true, show_ui = true;
  // Foot-contact cleanup of what the Export panel writes (flow/motion/foot_cleanup.h): the user's
  // choice once made, else on for one character and off in compare mode (models compared raw).
  std::optional<bool> clean_feet;
  // Live foot locking of the driven models (flow/motion/foot_lock.h; beyond the paper): the same
  // rule, on for one character and off in compare mode until chosen.
  std::optional<bool> lock_feet;
  // Root motion of the driven models (flow/motion/root_follow.h; beyond the paper): each character's
  // root follows its planted feet near the driven root; the same rule as lock_feet.
  std::optional<bool> root_motion;

  std::deque<float> frame_ms;  // recent frame times for the HUD
  std::string status;          // last message (export written, error)
  double status_until = 0.0;
  std::string pending_screenshot;
  engine::VideoRecorder video;
  std::string pending_video;  // a recording to start ("stop": to finish) at the end of this frame
  bool quit = false;
};

int slot_count(const ViewerState& state);  // 2 in compare mode
inline bool clean_feet_on(const ViewerState& state) { return state.clean_feet.value_or(!state.compare); }
inline bool lock_feet_on(const ViewerState& state) { return state.lock_feet.value_or(!state.compare); }
inline bool root_motion_on(const ViewerState& state) { return state.root_motion.value_or(!state.compare); }
void set_status(ViewerState& state, const std::string& message);

// viewer_sim.cpp
void reset_simulation(ViewerState& state);
// The reference bone lengths of a slot: its model's, else the viewer's.
const Eigen::VectorXf& slot_reference_bones(const ViewerState& state, const Slot& slot);
// Reconstruct mode shows the fill when one of the open clip is ready.
bool showing_reconstruction(const ViewerState& state);
void simulation_tick(ViewerState& state, const engine::DriveAxes& axes);  // one 1/20 s tick
// Missing markers in flow/model/marker_set.h's MARKERS syntax (also left_arm and random30, drawn
// with `seed`); throws flow::Error naming the unknown item.
MarkerMask missing_from_text(const std::string& text, std::uint64_t seed);
// The displayed pose of a slot, interpolated between its last two frames (alpha in [0, 1]).
std::array<float, flow::kPoseDim> displayed_pose(const Slot& slot, float alpha);

}  // namespace app
