// panel_author.cpp — authoring: the path's waypoints, "Walk the path", the take list with undo and
// redo, the selected span and its edits (regenerate, trim, delete, splice), the session file.
// Every action is viewer_author.h's, which the script runs too.
#include "app/viewer/panels.h"
#include "app/viewer/viewer_author.h"

#include "flow/core/error.h"

#include <imgui.h>

#include <cmath>
#include <cstring>

namespace app {
namespace {

// Runs an action, its failure shown as the status line instead of ending the viewer.
template <class F>
void attempt(ViewerState& state, F&& action) {
  try {
    action();
  } catch (const flow::Error& e) {
    set_status(state, std::string("error: ") + e.what());
  }
}

void draw_waypoints(ViewerState& state) {
  flow::Path& path = state.author.path;
  int remove = -1, insert = -1;
  for (size_t i = 0; i < path.waypoints.size(); ++i) {
    flow::Waypoint& w = path.waypoints[i];
    ImGui::PushID(int(i));
    float xz[2] = {float(w.x), float(w.z)};
    ImGui::SetNextItemWidth(110);
    if (ImGui::DragFloat2("##xz", xz, 0.05f, -1000.0f, 1000.0f, "%.2f")) {
      w.x = xz[0];
      w.z = xz[1];
    }
    ImGui::SameLine();
    ImGui::SetNextItemWidth(52);
    ImGui::DragFloat("##speed", &w.speed, 0.02f, flow::kMinPathSpeed, flow::kMaxPathSpeed, "%.1fm/s");
    ImGui::SameLine();
    ImGui::SetNextItemWidth(40);
    ImGui::DragFloat("##stop", &w.stop_s, 0.05f, 0.0f, 30.0f, "%.1fs");
    ImGui::SameLine();
    if (ImGui::SmallButton("+")) insert = int(i);
    ImGui::SameLine();
    if (ImGui::SmallButton("x")) remove = int(i);
    ImGui::PopID();
  }
  if (insert >= 0) {  // halfway to the next waypoint, or 2 m on from the last
    const flow::Waypoint& a = path.waypoints[size_t(insert)];
    flow::Waypoint w = a;
    w.stop_s = 0;
    if (size_t(insert) + 1 < path.waypoints.size()) {
      const flow::Waypoint& b = path.waypoints[size_t(insert) + 1];
      w.x = (a.x + b.x) / 2;
      w.z = (a.z + b.z) / 2;
    } else {
      w.x += 2.0;
    }
    path.waypoints.insert(path.waypoints.begin() + insert + 1, w);
  }
  if (remove >= 0) path.waypoints.erase(path.waypoints.begin() + remove);
  if (path.waypoints.empty()) {
    if (ImGui::Button("Start a path at the origin")) path.waypoints.push_back({});
  } else if (ImGui::SmallButton("Clear path")) {
    path.waypoints.clear();
  }
}

void draw_takes(ViewerState& state) {
  AuthorState& a = state.author;
  ImGui::BeginDisabled(!flow::can_undo(a.session));
  if (ImGui::Button("Undo")) attempt(state, [&] { author_undo(state); });
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!flow::can_redo(a.session));
  if (ImGui::Button("Redo")) attempt(state, [&] { author_redo(state); });
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::TextDisabled("%zu takes", a.takes.size());
  // Plain selectables, not a list box: a child window would escape the UI cache's damage tracking.
  for (size_t i = 0; i < a.takes.size(); ++i) {
    char label[160];
    std::snprintf(label, sizeof label, "%s  (%.1f s)", a.session.takes[i].name.c_str(),
                  a.takes[i].clip.frames() / double(a.takes[i].clip.fps));
    if (ImGui::Selectable(label, int(i) == a.session.selected_take))
      attempt(state, [&] { author_select_take(state, int(i)); });
  }
}

void draw_edits(ViewerState& state) {
  AuthorState& a = state.author;
  const flow::Take* take = selected_take(state);
  if (!take) return;
  const float duration = float(take->clip.frames() / double(take->clip.fps));
  float span[2] = {float(a.session.selection_begin_s), float(a.session.selection_end_s)};
  ImGui::SetNextItemWidth(-60);
  if (ImGui::DragFloat2("span s", span, 0.02f, 0.0f, duration, "%.2f")) {
    a.session.selection_begin_s = std::min(span[0], span[1]);
    a.session.selection_end_s = std::max(span[0], span[1]);
  }
  const double cursor = state.playback.cursor / state.playback.clip.fps;
  if (ImGui::SmallButton("start at cursor")) a.session.selection_begin_s = cursor;
  ImGui::SameLine();
  if (ImGui::SmallButton("end at cursor")) a.session.selection_end_s = cursor;
  ImGui::SetNextItemWidth(120);
  ImGui::SliderFloat("##speed_scale", &a.speed_scale, 0.5f, 2.0f, "speed x%.2f");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(-1);
  ImGui::SliderFloat("##turn", &a.turn_dps, -90.0f, 90.0f, "turn %+.0f deg/s");
  ImGui::SetNextItemWidth(40);
  ImGui::InputInt("seed##edit", &a.edit_seed, 0);
  ImGui::SameLine();
  if (ImGui::Button("Regenerate")) attempt(state, [&] { author_regenerate(state); });
  ImGui::SameLine();
  if (ImGui::Button("Trim")) attempt(state, [&] { author_trim(state); });
  ImGui::SameLine();
  if (ImGui::Button("Delete")) attempt(state, [&] { author_delete(state); });
  ImGui::SetNextItemWidth(60);
  ImGui::InputInt("##with", &a.splice_with, 0);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(90);
  ImGui::SliderFloat("##transition", &a.transition_s, 0.25f, 3.0f, "%.2f s");
  ImGui::SameLine();
  if (ImGui::Button("Splice after")) attempt(state, [&] { author_splice(state, a.splice_with, a.transition_s); });
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("The selected take, a generated transition, then take #");
}

void draw_session(ViewerState& state) {
  AuthorState& a = state.author;
  static char file[512] = "session/session.json";
  if (!a.session_file.empty() && ImGui::IsWindowAppearing())
    std::snprintf(file, sizeof file, "%s", a.session_file.c_str());
  ImGui::SetNextItemWidth(-110);
  ImGui::InputText("##session", file, sizeof file);
  ImGui::SameLine();
  if (ImGui::Button("Save")) attempt(state, [&] { author_save_session(state, file); });
  ImGui::SameLine();
  if (ImGui::Button("Load")) attempt(state, [&] { author_load_session(state, file); });
  for (const std::string& notice : a.notices) ImGui::TextColored(ImVec4(1.0f, 0.45f, 0.3f, 1.0f), "%s", notice.c_str());
}

}  // namespace

void draw_author_panel(ViewerState& state) {
  ImGui::Checkbox("place waypoints with the mouse", &state.author.placing);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("Click the floor to add a waypoint, drag one to move it, right-click one to delete it");
  draw_waypoints(state);
  ImGui::BeginDisabled(state.author.path.waypoints.size() < 2);
  if (ImGui::Button("Walk the path", ImVec2(-1, 0))) attempt(state, [&] { author_walk_path(state); });
  ImGui::EndDisabled();
  draw_takes(state);
  draw_edits(state);
  draw_session(state);
}

}  // namespace app
