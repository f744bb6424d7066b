// viewer_author.cpp — the viewer's authoring actions (see viewer_author.h).
#include "app/viewer/viewer_author.h"

#include "app/viewer/viewer.h"
#include "engine/camera.h"
#include "engine/picking.h"
#include "flow/core/error.h"
#include "flow/io/file_hash.h"
#include "flow/model/model_file.h"
#include "flow/model/path_walk.h"
#include "flow/model/take_edit.h"

#include <imgui.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>

namespace app {
namespace {

namespace fs = std::filesystem;

// The model file an action generates with: the one that made the selected take when it is there, else
// slot 0's, else the first model file the viewer has.
std::string model_file_for(const ViewerState& state, const flow::Take* take) {
  if (take && !take->provenance.model.empty() && fs::exists(take->provenance.model)) return take->provenance.model;
  const int choice = state.slots[0].choice;
  if (choice >= 0 && !state.models[size_t(choice)].path.empty()) return state.models[size_t(choice)].path;
  for (const ModelChoice& m : state.models)
    if (!m.path.empty()) return m.path;
  throw flow::Error("no model file to generate with (open one with --model)");
}

// Loaded once per file: an edit should not wait for a model already in memory.
const flow::FlowModel& model_at(const std::string& file) {
  static std::string loaded_file;
  static std::unique_ptr<flow::FlowModel> loaded;
  if (!loaded || loaded_file != file) {
    loaded = std::make_unique<flow::FlowModel>(flow::load_model(file));
    loaded_file = file;
  }
  return *loaded;
}

flow::SpanFillOptions fill_options(const ViewerState& state) {
  flow::SpanFillOptions o;
  o.temperature = state.temperature;
  o.seed = uint64_t(std::max(0, state.author.edit_seed));
  return o;
}

const flow::Take& require_selected(const ViewerState& state) {
  const flow::Take* take = selected_take(state);
  if (!take) throw flow::Error("no take selected (walk a path or load a session first)");
  return *take;
}

flow::FrameSpan selected_span(const ViewerState& state, const flow::Take& take) {
  const flow::Session& s = state.author.session;
  return flow::span_frames(take.clip, s.selection_begin_s, s.selection_end_s, "the selection");
}

void show_take(ViewerState& state) {
  const flow::Take* take = selected_take(state);
  if (!take) return;
  if (state.mode != Mode::Playback) set_mode(state, Mode::Playback);
  state.playback.clip = take->clip;
  state.playback.path = state.author.session.takes[size_t(state.author.session.selected_take)].name;
  state.playback.origin = take->origin;
  state.playback.cursor = 0.0;
  reset_simulation(state);
}

// A new take from an edit of the selected one (or a recording, parent -1): listed, selected, shown.
void add_take(ViewerState& state, flow::Take take, const std::string& edit, const std::string& model_file) {
  AuthorState& a = state.author;
  flow::SessionTake entry;
  entry.parent = a.session.selected_take;
  entry.edit = edit;
  entry.model = model_file;
  entry.model_hash = model_file.empty() ? "" : flow::file_fingerprint(model_file);
  entry.name = std::to_string(a.session.takes.size()) + " " + edit;
  entry.file = "take-" + std::to_string(a.session.takes.size()) + ".npz";
  if (!model_file.empty()) {
    take.provenance.model = model_file;
    take.provenance.model_hash = entry.model_hash;
  }
  if (edit != "walk") {
    take.provenance.made_by = "viewer " + edit;
    take.provenance.edits.push_back({{"edit", edit},
                                     {"input", a.session.takes[size_t(entry.parent)].name},
                                     {"span_s", {a.session.selection_begin_s, a.session.selection_end_s}},
                                     {"seed", a.edit_seed},
                                     {"temperature", state.temperature}});
  }
  a.takes.push_back(std::move(take));
  a.saved.push_back(false);
  flow::add_take(a.session, entry);
  a.session.selection_begin_s = a.session.selection_end_s = 0;
  show_take(state);
}

flow::Take edited(const flow::Take& from, flow::Clip clip) {
  flow::Take t = from;
  t.clip = std::move(clip);
  return t;
}

}  // namespace

const flow::Take* selected_take(const ViewerState& state) {
  const int i = state.author.session.selected_take;
  return i >= 0 && i < int(state.author.takes.size()) ? &state.author.takes[size_t(i)] : nullptr;
}

void author_walk_path(ViewerState& state) {
  flow::validate_path(state.author.path, "the path");
  const std::string file = model_file_for(state, nullptr);
  flow::PathWalkOptions options;
  options.temperature = state.temperature;
  options.seed = state.seed;
  options.lock_feet = lock_feet_on(state);
  const flow::PathWalk walk = flow::walk_path(model_at(file), state.author.path, options);
  if (walk.clip.frames() < 2) throw flow::Error(file + ": the model diverged at once");
  flow::Take take;
  take.clip = walk.clip;
  take.origin.model = file;
  take.origin.feet_locked = options.lock_feet;
  take.provenance.made_by = "viewer walk";
  take.provenance.seed = options.seed;
  take.provenance.temperature = options.temperature;
  take.provenance.path = nlohmann::json::parse(flow::path_to_json(state.author.path));
  state.author.session.paths.push_back(state.author.path);
  add_take(state, std::move(take), "walk", file);
  set_status(state, std::string("walked the path: ") + std::to_string(walk.clip.frames()) + " frames" +
                        (walk.arrived ? "" : " (did not reach the end)"));
}

void author_select_take(ViewerState& state, int take) {
  if (take < 0 || take >= int(state.author.takes.size()))
    throw flow::Error("take " + std::to_string(take) + " is not in the list");
  state.author.session.selected_take = take;
  show_take(state);
}

void author_regenerate(ViewerState& state) {
  const flow::Take& take = require_selected(state);
  const std::string file = model_file_for(state, &take);
  const flow::ControlEdit controls{state.author.speed_scale, state.author.turn_dps};
  const flow::Clip clip = flow::regenerate_span(model_at(file), take.clip, selected_span(state, take),
                                                fill_options(state), "the take", nullptr, controls);
  add_take(state, edited(take, clip), controls.changes() ? "regenerate (controls)" : "regenerate", file);
}

void author_trim(ViewerState& state) {
  const flow::Take& take = require_selected(state);
  add_take(state, edited(take, flow::trim_take(take.clip, selected_span(state, take))), "trim", "");
}

void author_delete(ViewerState& state) {
  const flow::Take& take = require_selected(state);
  const std::string file = model_file_for(state, &take);
  const flow::Clip clip =
      flow::delete_span(model_at(file), take.clip, selected_span(state, take), fill_options(state), "the take");
  add_take(state, edited(take, clip), "delete", file);
}

void author_splice(ViewerState& state, int second, float transition_s) {
  const flow::Take& take = require_selected(state);
  if (second < 0 || second >= int(state.author.takes.size()))
    throw flow::Error("take " + std::to_string(second) + " is not in the list");
  if (!(transition_s > 0 && transition_s <= 60)) throw flow::Error("a transition of (0, 60] seconds");
  const std::string file = model_file_for(state, &take);
  const int frames = std::max(1, int(std::lround(transition_s * take.clip.fps)));
  const flow::Clip clip = flow::splice_takes(model_at(file), take.clip, state.author.takes[size_t(second)].clip, frames,
                                             fill_options(state), "the take", "take " + std::to_string(second));
  add_take(state, edited(take, clip), "splice", file);
}

void author_undo(ViewerState& state) {
  flow::undo(state.author.session);
  show_take(state);
}

void author_redo(ViewerState& state) {
  flow::redo(state.author.session);
  show_take(state);
}

void author_save_session(ViewerState& state, const std::string& file) {
  AuthorState& a = state.author;
  if (fs::path(file).extension() != ".json") throw flow::Error(file + ": a session is saved as .json");
  const fs::path folder = flow::session_folder(file);
  if (!fs::is_directory(folder)) throw flow::Error(file + ": the folder " + folder.string() + " does not exist");
  const bool same_place = a.session_file == file;
  // Never over another session: a session file or take files this session did not write are refused
  // before anything is written.
  if (!same_place && fs::exists(file))
    throw flow::Error(file + " exists (another session): save into a new file, or load it first");
  for (size_t i = 0; i < a.takes.size(); ++i)
    if (!same_place && fs::exists(folder / a.session.takes[i].file))
      throw flow::Error((folder / a.session.takes[i].file).string() +
                        " exists (another session's take): save the session into its own folder");
  for (size_t i = 0; i < a.takes.size(); ++i)  // each take atomically, then the session that names them
    if (!same_place || !a.saved[i])
      flow::save_take((folder / a.session.takes[i].file).string(), a.takes[i]), a.saved[i] = true;
  flow::save_session(file, a.session);
  a.session_file = file;
  set_status(state, "session saved: " + file + " (" + std::to_string(a.takes.size()) + " takes)");
}

void author_load_session(ViewerState& state, const std::string& file) {
  flow::Session session = flow::load_session(file);  // everything checked before the open session is replaced
  const fs::path folder = flow::session_folder(file);
  std::vector<flow::Take> takes;
  for (const flow::SessionTake& t : session.takes) takes.push_back(flow::load_take((folder / t.file).string()));
  AuthorState& a = state.author;
  a.session = std::move(session);
  a.takes = std::move(takes);
  a.saved.assign(a.takes.size(), true);
  a.session_file = file;
  if (!a.session.paths.empty()) a.path = a.session.paths.back();
  a.notices = flow::model_changes(a.session, file);
  show_take(state);
  set_status(state, a.notices.empty() ? "session loaded: " + file : a.notices.front());
}

// ---------------------------------------------------------------- the mouse on the floor
namespace {

// Where the ray through a pixel (framebuffer pixels) of a view meets the floor, if it does.
std::optional<glm::vec3> floor_at(const ViewerState& state, const engine::Viewport& vp, glm::vec2 pixel) {
  const glm::vec2 local = pixel - glm::vec2(vp.x, vp.y);
  if (local.x < 0 || local.y < 0 || local.x >= vp.width || local.y >= vp.height) return std::nullopt;
  const engine::Ray ray =
      engine::screen_ray(engine::camera_view(state.camera), engine::camera_projection(state.camera, vp.aspect()),
                         local.x, local.y, static_cast<float>(vp.width), static_cast<float>(vp.height));
  if (!(ray.direction.y < -1e-4f)) return std::nullopt;  // towards the sky: no floor under the mouse
  return ray.origin - ray.direction * (ray.origin.y / ray.direction.y);
}

// The waypoint within 0.3 m of a floor point, the nearest; -1 for none.
int waypoint_near(const flow::Path& path, const glm::vec3& floor) {
  int near = -1;
  double best = 0.3;
  for (size_t i = 0; i < path.waypoints.size(); ++i) {
    const double d = std::hypot(path.waypoints[i].x - floor.x, path.waypoints[i].z - floor.z);
    if (d < best) {
      best = d;
      near = int(i);
    }
  }
  return near;
}

// A click on the floor away from every waypoint appends one there, at the last one's speed.
bool click_floor(AuthorState& a, const glm::vec3& floor) {
  if (waypoint_near(a.path, floor) >= 0) return false;
  flow::Waypoint w;
  w.x = floor.x;
  w.z = floor.z;
  if (!a.path.waypoints.empty()) w.speed = a.path.waypoints.back().speed;
  a.path.waypoints.push_back(w);
  return true;
}

}  // namespace

bool author_mouse(ViewerState& state, const std::vector<engine::Viewport>& views, const engine::MouseInput& mouse) {
  AuthorState& a = state.author;
  if (!views.empty()) a.view = views[0];
  if (!a.placing || views.empty() || ImGui::GetIO().WantCaptureMouse) return a.dragging >= 0;
  const std::optional<glm::vec3> floor = floor_at(state, views[0], mouse.position);
  if (!floor) return false;
  const int near = waypoint_near(a.path, *floor);
  if (ImGui::IsMouseClicked(ImGuiMouseButton_Left) && near >= 0) a.dragging = near;
  if (a.dragging >= 0 && a.dragging < int(a.path.waypoints.size())) {
    if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      a.path.waypoints[size_t(a.dragging)].x = floor->x;
      a.path.waypoints[size_t(a.dragging)].z = floor->z;
      return true;
    }
    a.dragging = -1;
    return true;
  }
  a.dragging = -1;
  if (ImGui::IsMouseClicked(ImGuiMouseButton_Right) && near >= 0) {
    a.path.waypoints.erase(a.path.waypoints.begin() + near);
    return true;
  }
  return mouse.clicked && click_floor(a, *floor);
}

// ---------------------------------------------------------------- script lines
namespace {

struct AuthorLine {
  std::string verb;
  std::vector<std::string> words;
};

AuthorLine split(const std::string& text) {
  std::istringstream in(text);
  AuthorLine line;
  in >> line.verb;
  for (std::string w; in >> w;) line.words.push_back(w);
  return line;
}

double number(const std::string& word, const std::string& where) {
  try {
    size_t used = 0;
    const double v = std::stod(word, &used);
    if (used == word.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {}
  throw flow::Error(where + ": expected a number, got " + flow::quote_input(word));
}

}  // namespace

void check_author_action(const std::string& text, const std::string& where) {
  const AuthorLine line = split(text);
  const auto arity = [&](size_t low, size_t high) {
    if (line.words.size() < low || line.words.size() > high)
      throw flow::Error(where + ": 'author " + line.verb + "' takes " + std::to_string(low) +
                        (high > low ? " to " + std::to_string(high) : "") + " arguments");
    for (size_t i = 0; i < line.words.size(); ++i)
      if (line.verb != "save" && line.verb != "load" && line.verb != "panel") number(line.words[i], where);
  };
  if (line.verb == "waypoint")
    arity(3, 4);
  else if (line.verb == "select" || line.verb == "splice" || line.verb == "click")
    arity(2, 2);
  else if (line.verb == "regenerate")
    arity(1, 3);
  else if (line.verb == "take")
    arity(1, 1);
  else if (line.verb == "save" || line.verb == "load")
    arity(1, 1);
  else if (line.verb == "panel") {
    if (line.words.size() != 1 || (line.words[0] != "open" && line.words[0] != "close"))
      throw flow::Error(where + ": 'author panel' takes open or close");
  } else if (line.verb == "clear" || line.verb == "walk" || line.verb == "trim" || line.verb == "delete" ||
             line.verb == "undo" || line.verb == "redo")
    arity(0, 0);
  else
    throw flow::Error(where + ": unknown author action " + flow::quote_input(line.verb) +
                      " (waypoint, click, clear, walk, select, regenerate, trim, delete, splice, take, undo, redo, "
                      "save, load, panel)");
}

void run_author_action(ViewerState& state, const std::string& text, const std::string& where) {
  check_author_action(text, where);
  const AuthorLine line = split(text);
  AuthorState& a = state.author;
  const auto arg = [&](size_t i) { return number(line.words[i], where); };
  if (line.verb == "waypoint") {
    flow::Waypoint w;
    w.x = arg(0);
    w.z = arg(1);
    w.speed = float(arg(2));
    if (line.words.size() > 3) w.stop_s = float(arg(3));
    a.path.waypoints.push_back(w);
  } else if (line.verb == "click") {  // as a mouse click on the first view's floor, in framebuffer pixels
    const std::optional<glm::vec3> floor = floor_at(state, a.view, {float(arg(0)), float(arg(1))});
    if (!floor) throw flow::Error(where + ": no floor under pixel (" + line.words[0] + ", " + line.words[1] + ")");
    click_floor(a, *floor);
  } else if (line.verb == "clear") {
    a.path.waypoints.clear();
  } else if (line.verb == "walk") {
    author_walk_path(state);
  } else if (line.verb == "select") {
    a.session.selection_begin_s = arg(0);
    a.session.selection_end_s = arg(1);
  } else if (line.verb == "regenerate") {
    a.edit_seed = int(arg(0));
    a.speed_scale = line.words.size() > 1 ? float(arg(1)) : 1.0f;
    a.turn_dps = line.words.size() > 2 ? float(arg(2)) : 0.0f;
    author_regenerate(state);
  } else if (line.verb == "trim") {
    author_trim(state);
  } else if (line.verb == "delete") {
    author_delete(state);
  } else if (line.verb == "splice") {
    author_splice(state, int(arg(0)), float(arg(1)));
  } else if (line.verb == "take") {
    author_select_take(state, int(arg(0)));
  } else if (line.verb == "undo") {
    author_undo(state);
  } else if (line.verb == "redo") {
    author_redo(state);
  } else if (line.verb == "save") {
    author_save_session(state, line.words[0]);
  } else if (line.verb == "load") {
    author_load_session(state, line.words[0]);
  } else if (line.verb == "panel") {
    a.panel_request = line.words[0] == "open";
  }
}

}  // namespace app
