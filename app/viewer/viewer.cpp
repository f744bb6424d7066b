// viewer.cpp — the loop: input → fixed-step simulation → scenes → panels → screenshot/video.
//
// Contents: character sources · actions (clip, mode, compare, screenshot) · script and mouse ·
//           run_viewer (the loop, --record/--screenshot/--benchmark at the end)
#include "app/viewer/viewer.h"

#include "app/viewer/panels.h"
#include "app/viewer/viewer_benchmark.h"
#include "app/viewer/viewer_scene.h"
#include "engine/picking.h"
#include "engine/renderer.h"
#include "engine/ui_layer.h"
#include "engine/window.h"
#include "flow/core/error.h"
#include "flow/exchange/clip_io.h"
#include "flow/io/atomic_write.h"
#include "flow/io/output_path.h"
#include "flow/motion/synthetic_walk.h"

#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace app {
namespace {

// ---------------------------------------------------------------- character sources
// Without a model a slot plays poses along the driven root: the open clip's, else the procedural
// walker's. Reference bone lengths for such slots come from the same poses.
CharacterSource playback_source(const flow::Clip& clip) {
  if (clip.frames() <= 2) return make_synthetic_source();
  const flow::Features features = flow::to_features(clip);
  const float speed = features.controls.topRows(2).colwise().norm().mean() * features.fps;
  return make_playback_source(features.poses, speed, features.fps);
}

void assign_source(ViewerState& state, int s) {
  Slot& slot = state.slots[s];
  slot.source = slot.choice >= 0 ? make_source(state.models[slot.choice]) : playback_source(state.playback.clip);
  slot.color = kModelColors[s];
}

void update_reference_bones(ViewerState& state) {
  const flow::Clip& clip = state.playback.clip;
  state.reference_bones = flow::mean_bone_lengths(clip.frames() > 0 ? clip : flow::synthetic_walk().clip);
}

// Until the user picks a slot's model, the slot follows the view: compare mode drives the paper's
// STMG against MG; one character and Reconstruct run the robust models (marker dropout in training),
// the ones meant for missing markers.
int default_choice(const ViewerState& state, int s) {
  const bool paper = state.compare && state.mode != Mode::Reconstruct;
  return paper ? state.defaults.paper[s] : state.defaults.robust[s];
}

void follow_default_models(ViewerState& state) {
  for (int s = 0; s < 2; ++s) {
    const int want = default_choice(state, s);
    if (state.slot_picked[s] || want < 0 || state.slots[s].choice == want) continue;
    state.slots[s].choice = want;
    assign_source(state, s);
  }
}

// --model / --compare, else the bundled models, else (--random-models) development models; two
// models open side by side. Without any, both slots play back and the view says so.
void choose_models(ViewerState& state) {
  const ViewerOptions& o = state.options;
  if (!o.compare_model.empty() && o.model.empty()) throw flow::Error("--compare needs --model (the left character)");
  auto stem = [](const std::string& path) { return std::filesystem::path(path).stem().string(); };
  if (!o.model.empty()) {
    state.models.push_back({stem(o.model), o.model});
    if (!o.compare_model.empty()) state.models.push_back({stem(o.compare_model), o.compare_model});
  } else if (o.random_models) {
    state.models.push_back({"STMG (random weights)", "", flow::Variant::STMG});
    state.models.push_back({"MG (random weights)", "", flow::Variant::MG});
    state.models.push_back({"SMG (random weights)", "", flow::Variant::SMG});
  } else {
    state.models = bundled_models();
  }
  if (state.models.empty())
    state.note =
        "No trained models in assets/models: the characters play poses along the driven root "
        "(playback, not synthesis). Open a model with --model FILE.safetensors.";
  state.defaults = default_choices(state.models);
  state.compare = state.models.size() > 1 && (o.model.empty() || !o.compare_model.empty());
  for (int s = 0; s < 2; ++s) state.slots[s].choice = default_choice(state, s), assign_source(state, s);
}

// ---------------------------------------------------------------- script and mouse
void run_script_actions(ViewerState& state) {
  for (const ScriptAction* a : due_actions(state.script, state.clock)) {
    switch (a->kind) {
      case ScriptAction::Missing:
        state.missing = missing_from_text(a->argument, state.seed);
        break;
      case ScriptAction::Toggle: {
        const auto j = flow::marker_index(a->argument);
        if (!j) throw flow::file_error(state.options.script, a->line, "unknown marker '" + a->argument + "'");
        state.missing[*j] = !state.missing[*j];
        break;
      }
      case ScriptAction::Mode:
        set_mode(state, a->argument == "drive"      ? Mode::Drive
                        : a->argument == "playback" ? Mode::Playback
                                                    : Mode::Reconstruct);
        break;
      case ScriptAction::Compare:
        set_compare(state, a->argument == "on");
        break;
      case ScriptAction::Camera:
        state.camera.mode = a->argument == "follow"  ? engine::CameraMode::Follow
                            : a->argument == "orbit" ? engine::CameraMode::Orbit
                                                     : engine::CameraMode::Free;
        break;
      case ScriptAction::Pause:
        state.paused = a->argument == "on";
        break;
      case ScriptAction::LockFeet:
        state.lock_feet = a->argument == "on";
        break;
      case ScriptAction::RootMotion:
        state.root_motion = a->argument == "on";
        break;
      case ScriptAction::Screenshot:
        request_screenshot(state, a->argument);
        break;
      case ScriptAction::Record:
        state.pending_video = a->argument;
        break;
      case ScriptAction::Quit:
        state.quit = true;
        break;
      case ScriptAction::Author:
        run_author_action(state, a->argument, state.options.script + ":" + std::to_string(a->line));
        break;
      case ScriptAction::Hold:
        break;  // read continuously by scripted_axes
    }
  }
}

void handle_mouse(ViewerState& state, const std::vector<engine::Viewport>& views, float alpha) {
  const engine::MouseInput mouse = engine::read_mouse();
  if (author_mouse(state, views, mouse)) return;  // the path being drawn on the floor takes the mouse
  engine::camera_orbit(state.camera, -mouse.drag.x * 0.006f, mouse.drag.y * 0.006f);
  engine::camera_zoom(state.camera, mouse.wheel);
  if (!mouse.clicked) return;
  for (std::size_t v = 0; v < views.size(); ++v) {
    const engine::Viewport& vp = views[v];
    const glm::vec2 local = mouse.position - glm::vec2(vp.x, vp.y);
    if (local.x < 0 || local.y < 0 || local.x >= vp.width || local.y >= vp.height) continue;
    const auto pose = displayed_pose(state.slots[v], alpha);
    glm::vec3 centres[flow::kMarkers];
    for (int j = 0; j < flow::kMarkers; ++j) centres[j] = {pose[3 * j], pose[3 * j + 1], pose[3 * j + 2]};
    const engine::Ray ray =
        engine::screen_ray(engine::camera_view(state.camera), engine::camera_projection(state.camera, vp.aspect()),
                           local.x, local.y, static_cast<float>(vp.width), static_cast<float>(vp.height));
    const int hit = engine::pick_sphere(ray, centres, flow::kMarkers, kJointRadius * 1.6f);
    if (hit >= 0) {
      state.missing[hit] = !state.missing[hit];
      set_status(state, std::string(flow::kMarkerNames[hit]) + (state.missing[hit] ? " knocked out" : " restored"));
    }
  }
}

glm::vec3 follow_subject(const ViewerState& state, float alpha) {
  const auto pose = displayed_pose(state.slots[0], alpha);
  return {pose[3 * flow::Hip], 0.9f, pose[3 * flow::Hip + 2]};
}

void save_screenshot(ViewerState& state, const engine::Window& window) {
  const engine::Image image =
      engine::read_framebuffer(0, 0, window.framebuffer_width, window.framebuffer_height, window.framebuffer_height);
  const std::vector<std::uint8_t> png = engine::encode_png(image);
  flow::write_file_atomically(state.pending_screenshot, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  });
  set_status(state, "wrote " + state.pending_screenshot);
  state.pending_screenshot.clear();
}

// Starts or stops the recording asked for this frame; adds the frame to a running one. `now`: the
// frame's capture time (the virtual clock in scripted runs, the wall clock live).
void update_video(ViewerState& state, const engine::Window& window, double now) {
  if (state.pending_video == "stop" || (!state.pending_video.empty() && state.video.width > 0)) {
    const int frames = state.video.frames, fps = state.video.fps;
    const std::string written = engine::finish_video(state.video);
    if (!written.empty()) {
      set_status(state, "wrote " + written);
      std::fprintf(stderr, "%s: %d frames at %d fps (%.2f s)\n", written.c_str(), frames, fps, double(frames) / fps);
    }
  }
  if (!state.pending_video.empty() && state.pending_video != "stop") {
    check_video_path(state.pending_video, state.options);
    state.video = engine::start_video(state.pending_video, window.framebuffer_width, window.framebuffer_height, 60);
    set_status(state, "recording " + state.pending_video);
  }
  state.pending_video.clear();
  if (state.video.width > 0)
    engine::add_video_frame(
        state.video,
        engine::read_framebuffer(0, 0, window.framebuffer_width, window.framebuffer_height, window.framebuffer_height),
        now);
}

engine::UiRect ui_rect(const engine::Viewport& v) {
  return {float(v.x), float(v.y), float(v.x + v.width), float(v.y + v.height)};
}

engine::Viewport pixel_rect(const engine::UiRect& r) {
  const int x0 = static_cast<int>(std::floor(r.x)), y0 = static_cast<int>(std::floor(r.y));
  return {x0, y0, static_cast<int>(std::ceil(r.z)) - x0, static_cast<int>(std::ceil(r.w)) - y0};
}

// The 3D views, what the UI layer drew again and the overlays; everything when the layer is off.
void present_frame(engine::Window& window, const engine::Viewport& scene, const engine::UiLayer& ui_layer,
                   std::vector<engine::Viewport>& regions) {
  if (!ui_layer.enabled) return engine::present(window);
  regions.assign(1, scene);
  for (const auto* rects : {&ui_layer.damage, &ui_layer.live_bounds})
    for (const engine::UiRect& r : *rects) regions.push_back(pixel_rect(r));
  engine::present_regions(window, regions.data(), static_cast<int>(regions.size()));
}

}  // namespace

// ---------------------------------------------------------------- actions
void open_clip(ViewerState& state, const std::string& path) {
  flow::LoadOptions load;  // at the model rate
  load.up = state.options.up;
  flow::LoadNotes notes;
  state.playback.clip = flow::load_clip(path, load, &notes);
  if (!notes.warnings.empty()) set_status(state, notes.warnings.front());
  state.playback.path = path;
  state.playback.origin = notes.origin;
  state.playback.cursor = 0.0;
  for (int s = 0; s < 2; ++s)
    if (state.slots[s].choice < 0) assign_source(state, s);
  update_reference_bones(state);
  reset_simulation(state);
}

void set_slot_model(ViewerState& state, int slot, int choice) {
  Slot& target = state.slots[slot];
  if (target.choice == choice) return;
  const int previous = target.choice;
  target.choice = choice;
  state.slot_picked[slot] = true;  // the slot no longer follows the view's default
  try {
    assign_source(state, slot);
  } catch (const flow::Error&) {
    target.choice = previous;
    throw;
  }
  reset_simulation(state);  // both characters start together again
}

void set_mode(ViewerState& state, Mode mode) {
  if (state.mode == mode) return;
  state.mode = mode;
  follow_default_models(state);
  reset_simulation(state);
}

void set_compare(ViewerState& state, bool on) {
  if (state.compare == on) return;
  state.compare = on;
  follow_default_models(state);
  reset_simulation(state);  // both characters start together, from the same seed
}

void request_screenshot(ViewerState& state, const std::string& path) {
  check_screenshot_path(path, state.options);
  state.pending_screenshot = path;
}

namespace {

std::vector<std::string> viewer_inputs(const ViewerOptions& o) { return {o.model, o.compare_model, o.clip, o.script}; }

// Ctrl-C or a TERM ends the run as closing the window does (the take is recorded, the screenshot
// taken); a second one kills as usual (SA_RESETHAND).
volatile std::sig_atomic_t g_interrupted = 0;
void on_interrupt(int) { g_interrupted = 1; }
void catch_interrupts() {
  struct sigaction action = {};
  action.sa_handler = on_interrupt;
  action.sa_flags = SA_RESETHAND;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  std::signal(SIGPIPE, SIG_IGN);  // a dying ffmpeg is an error to report, not a silent exit 141
}

// No display (a server, an ssh session without X) is the user's situation to fix, not an internal error.
engine::Window open_viewer_window(const ViewerOptions& options, bool virtual_clock) {
  try {
    return engine::open_window({"flowstep", options.width, options.height, options.msaa, !virtual_clock, 1.0f});
  } catch (const std::runtime_error& e) {
    const char* display = std::getenv("DISPLAY");
    const char* wayland = std::getenv("WAYLAND_DISPLAY");
    if ((display == nullptr || *display == 0) && (wayland == nullptr || *wayland == 0))
      throw flow::Error(
          "no display: DISPLAY is not set, so the viewer cannot open a window (on a machine without a screen "
          "run it under xvfb-run, e.g. xvfb-run -a flowstep view --frames 60 --screenshot out.png)");
    throw flow::Error(std::string("the viewer cannot open a window on display ") + (display ? display : wayland) +
                      ": " + e.what());
  }
}

// Every file a script will write, checked before the run starts.
void check_script_outputs(const ViewerState& state) {
  for (const ScriptAction& a : state.script.actions) {
    if (a.kind == ScriptAction::Screenshot) check_screenshot_path(a.argument, state.options);
    if (a.kind == ScriptAction::Record && a.argument != "stop") check_video_path(a.argument, state.options);
  }
}

}  // namespace

void check_screenshot_path(const std::string& path, const ViewerOptions& options) {
  flow::check_output(path, {{".png"}, viewer_inputs(options), false, "screenshot"});
}

void check_take_path(const std::string& path, const ViewerOptions& options) {
  flow::check_output(path, {{".npz", ".csv", ".bvh"}, viewer_inputs(options), false, "take"});
}

void check_video_path(const std::string& path, const ViewerOptions& options) {
  if (engine::is_png_sequence_path(path)) {
    flow::check_output(path.substr(0, path.size() - 1), {{}, viewer_inputs(options), true, "video"});
    return;
  }
  flow::check_output(path, {{".mp4", ".mkv", ".mov"}, viewer_inputs(options), false, "video"});
  if (!engine::have_ffmpeg())
    throw flow::file_error(path, 0,
                           "cannot record video: ffmpeg is not installed (scripts/install-deps.sh "
                           "installs it); a path ending in '/' records a PNG sequence instead");
  flow::remove_stale_temporaries(path);  // a killed recording's "<path>.tmp-<pid>.<ext>"
}

// ---------------------------------------------------------------- the loop
namespace {

// The fixed-tick simulation catches up with the clock; paused, it takes only a requested single tick.
void advance_simulation(ViewerState& state, const engine::DriveAxes& axes, double dt) {
  if (!state.paused) {
    state.accumulator += dt;
  } else if (state.tick_once) {
    state.accumulator += kTickSeconds;
    state.tick_once = false;
  }
  while (state.accumulator >= kTickSeconds) {
    simulation_tick(state, axes);
    state.accumulator -= kTickSeconds;
  }
}

// What the loop draws with, made once: the renderer, the UI layer and a scene per view, reused
// frame to frame.
struct Drawing {
  engine::Renderer renderer;
  engine::UiLayer ui_layer;
  std::vector<engine::Viewport> present_regions;
  engine::Scene scenes[engine::kMaxViews];
  engine::View views[engine::kMaxViews];
};

void draw_views(ViewerState& state, Drawing& d, const std::vector<engine::Viewport>& views, float alpha,
                int framebuffer_height) {
  const int view_count = std::min(static_cast<int>(views.size()), engine::kMaxViews);
  for (int v = 0; v < view_count; ++v) {
    d.scenes[v].clear();
    build_slot_scene(state, v, alpha, d.scenes[v]);
    engine::View& view = d.views[v];
    view.viewport = views[size_t(v)];
    view.view = engine::camera_view(state.camera);
    view.projection = engine::camera_projection(state.camera, views[size_t(v)].aspect());
    view.eye = engine::camera_eye(state.camera);
    view.focus = state.camera.mode == engine::CameraMode::Free ? view.eye : state.camera.target;
  }
  engine::draw_scenes(d.renderer, d.scenes, d.views, view_count, framebuffer_height);
}

// The viewer loop: input, simulation, panels, scenes, capture, one frame at a time until the window
// closes, a script quits or --frames is reached. `clock` times every frame; what --benchmark says of
// the window and the UI layer is returned.
BenchmarkSetting run_loop(ViewerState& state, engine::Window& window, bool virtual_clock, FrameClock& clock) {
  const ViewerOptions& options = state.options;
  const int frame_limit = options.frames > 0 ? options.frames : options.benchmark ? 600 : 0;
  BenchmarkSetting setting;
  setting.renderer = window.renderer;
  setting.samples = window.samples;
  Drawing d;
  d.renderer = engine::create_renderer();
  d.ui_layer = engine::create_ui_layer(options.ui_cache && window.partial_present);
  engine::UiLayer& ui_layer = d.ui_layer;
  clock.last = std::chrono::steady_clock::now();

  while (!engine::window_should_close(window) && !state.quit) {
    engine::begin_frame(window);
    const double measured = measure_frame(clock, state.rendered_frames);
    state.frame_ms.push_back(static_cast<float>(measured * 1000.0));
    if (state.frame_ms.size() > 60) state.frame_ms.pop_front();
    const double dt = virtual_clock ? 1.0 / 60.0 : std::min(measured, 0.1);
    state.clock += dt;

    run_script_actions(state);
    if (state.mode == Mode::Reconstruct)
      update_reconstruction(state.reconstruction, state.slots[0].source.model, state.playback.clip, state.missing,
                            virtual_clock);
    engine::DriveAxes axes = engine::resolve_axes(
        engine::combine_axes(engine::read_keyboard_axes(window.handle), engine::read_gamepad_axes()),
        scripted_axes(state.script, state.clock));
    if (options.benchmark) axes = {1.0f, 0.0f, 0.35f, 0.0f};
    advance_simulation(state, axes, dt);
    const float alpha = static_cast<float>(state.accumulator / kTickSeconds);

    const Layout layout = compute_layout(window.framebuffer_width, window.framebuffer_height, state.show_ui);
    handle_mouse(state, engine::split_viewports(layout.scene, slot_count(state)), alpha);
    engine::camera_follow(state.camera, follow_subject(state, alpha), static_cast<float>(dt));
    engine::camera_fly(state.camera, engine::read_fly_keys(window.handle, 3.0f), static_cast<float>(dt));

    // The panels first: what they change shows in this frame's 3D, and the UI layer learns what to
    // draw again before anything is drawn (engine/ui_layer.h).
    if (state.show_ui) {
      draw_sidebar(state, layout.sidebar);
      draw_plots_panel(state, layout.plots);
      draw_timeline(state, layout.scene);
    }
    const std::vector<engine::Viewport> views = engine::split_viewports(layout.scene, slot_count(state));
    draw_hud(state, views);
    ImGui::Render();
    ++state.rendered_frames;
    // However the run ends (--frames, a script's quit, the window closed, Ctrl-C), this is its last
    // frame, and --screenshot shows it.
    const bool last_frame = (frame_limit > 0 && state.rendered_frames >= frame_limit) || state.quit || g_interrupted ||
                            engine::window_should_close(window);
    if (last_frame && !options.screenshot.empty()) request_screenshot(state, options.screenshot);

    if (!ui_layer.enabled)
      engine::clear_window(window);
    else
      for (const engine::Viewport& strip : engine::uncovered_strips(layout.scene, views))
        engine::clear_region(window, strip);  // the gaps between views; the views paint their own pixels
    const engine::UiRect panels[] = {ui_rect(layout.sidebar), ui_rect(layout.plots)};
    engine::update_ui_layer(ui_layer, *ImGui::GetDrawData(), panels, state.show_ui ? 2 : 0,
                            ImGui::GetStyle().Colors[ImGuiCol_WindowBg], window.needs_full_present);
    draw_views(state, d, views, alpha, window.framebuffer_height);
    engine::draw_ui_layer(ui_layer, *ImGui::GetDrawData());

    if (!state.pending_screenshot.empty()) save_screenshot(state, window);
    try {
      update_video(state, window,
                   virtual_clock ? state.clock : std::chrono::duration<double>(clock.last.time_since_epoch()).count());
    } catch (const std::runtime_error& e) {
      if (!options.video.empty() || !options.script.empty())
        throw flow::Error(e.what());  // a run that asked for it fails
      set_status(state, std::string("error: ") + e.what());
    }
    present_frame(window, layout.scene, ui_layer, d.present_regions);
    if (last_frame) state.quit = true;
  }
  if (state.video.width > 0) {
    state.pending_video = "stop";
    update_video(state, window, 0.0);
  }
  setting.ui_cached = ui_layer.enabled;
  setting.ui_redrawn = ui_layer.area_pixels > 0.0 ? ui_layer.redrawn_pixels / ui_layer.area_pixels : 1.0;
  engine::destroy_renderer(d.renderer);
  return setting;
}

}  // namespace

int run_viewer(const ViewerOptions& options) {
  ViewerState state;
  state.options = options;
  if (!options.screenshot.empty()) check_screenshot_path(options.screenshot, options);
  if (!options.record.empty()) check_take_path(options.record, options);
  if (!options.video.empty()) check_video_path(options.video, options);
  if (!options.script.empty()) state.script = load_script(options.script);
  check_script_outputs(state);
  if (!options.missing.empty()) state.missing = missing_from_text(options.missing, state.seed);
  choose_models(state);
  update_reference_bones(state);
  if (!options.clip.empty()) open_clip(state, options.clip);
  reset_simulation(state);
  if (options.benchmark) set_compare(state, true);
  state.pending_video = options.video;
  catch_interrupts();
  const bool virtual_clock = options.frames > 0 || !options.script.empty() || options.benchmark;
  engine::Window window = open_viewer_window(options, virtual_clock);
  FrameClock clock;
  const BenchmarkSetting setting = run_loop(state, window, virtual_clock, clock);
  engine::close_window(window);

  if (!options.record.empty()) export_take(state.slots[0].take, options.record);
  if (options.benchmark) print_benchmark(state, clock, setting);
  return 0;
}

}  // namespace app
