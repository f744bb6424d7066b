// panel_hud.cpp — text over each 3D view: who animates the character (and whether it is a model),
// engine time, frame time, and a divergence warning with a reset button.
#include "app/viewer/panels.h"
#include "app/viewer/viewer_scene.h"
#include "flow/model/marker_set.h"

#include <imgui.h>

#include <algorithm>
#include <vector>

namespace app {
namespace {

float median_of(std::deque<float> values) {
  if (values.empty()) return 0.0f;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

const char* mode_name(Mode m) { return m == Mode::Drive ? "drive" : m == Mode::Playback ? "playback" : "reconstruct"; }

// Reconstruct mode: what fills the holes, whether it is done, and how far the fill is from the truth.
void draw_reconstruction_status(const ViewerState& state) {
  const ReconstructState& r = state.reconstruction;
  const Slot& left = state.slots[0];
  const ImVec4 green(kReconstructedColor.r, kReconstructedColor.g, kReconstructedColor.b, 1.0f);
  const ImVec4 red(1.0f, 0.45f, 0.4f, 1.0f);
  const char* hint = state.playback.clip.frames() == 0       ? "open a clip with --clip"
                     : !left.source.model                     ? "reconstruction needs a model (--model)"
                     : flow::count_missing(state.missing) == 0 && !state.playback.clip.has_gaps()
                         ? "knock out markers to reconstruct them"
                                                               : nullptr;
  if (hint) {
    ImGui::TextDisabled("%s", hint);
    return;
  }
  if (reconstruction_running(r))
    ImGui::TextDisabled("reconstructing with %s (%s)...", left.source.name.c_str(), flow::fill_mode_name(r.mode));
  if (!r.error.empty()) ImGui::TextColored(red, "%s", r.error.c_str());
  if (!showing_reconstruction(state)) return;
  const int frame = static_cast<int>(state.playback.cursor);
  ImGui::TextColored(green, "filled by %s, %s, in %.1f s", left.source.name.c_str(), flow::fill_mode_name(r.key.mode),
                     r.result.seconds);
  if (state.playback.clip.has_gaps()) ImGui::Text("and the take's gaps (red on the timeline)");
  if (flow::count_missing(r.key.missing) > 0)
    ImGui::Text("error %.0f mm now, %.0f mm mean over %d markers", r.result.error_mm[frame], r.result.mean_error_mm,
                flow::count_missing(r.key.missing));
  if (r.result.fill.diverged_at >= 0) ImGui::TextColored(red, "diverged at frame %d", r.result.fill.diverged_at);
}

}  // namespace

void draw_hud(ViewerState& state, const std::vector<engine::Viewport>& views) {
  const ImGuiWindowFlags flags = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                                 ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing |
                                 ImGuiWindowFlags_NoNav | ImGuiWindowFlags_NoMove;
  for (std::size_t v = 0; v < views.size(); ++v) {
    const Slot& slot = state.slots[v];
    ImGui::SetNextWindowPos(ImVec2(views[v].x + 12.0f, views[v].y + 12.0f));
    ImGui::SetNextWindowBgAlpha(0.55f);
    ImGui::Begin(v ? "hud_b" : "hud_a", nullptr, flags);
    const ImVec4 color(slot.color.r, slot.color.g, slot.color.b, 1.0f);
    const char* name = state.mode == Mode::Drive      ? slot.source.name.c_str()
                       : state.mode == Mode::Playback ? "dataset clip (ground truth)"
                                                      : "dataset clip; ghost: the ground truth";
    ImGui::TextColored(color, "%s %s", views.size() > 1 ? (v ? "B" : "A") : "", name);
    if (state.mode == Mode::Drive && !slot.source.is_model)
      ImGui::TextDisabled("playback along the driven root, not a model");
    if (state.mode == Mode::Drive && slot.source.is_model)
      ImGui::Text("engine %.2f ms / frame", slot.engine_ms_average);
    if (state.mode == Mode::Reconstruct) draw_reconstruction_status(state);
    ImGui::End();

    if (slot.frozen) {
      ImGui::SetNextWindowPos(ImVec2(views[v].x + views[v].width * 0.5f, views[v].y + views[v].height * 0.35f),
                              ImGuiCond_Always, ImVec2(0.5f, 0.5f));
      ImGui::PushStyleColor(ImGuiCol_WindowBg, ImVec4(0.45f, 0.08f, 0.08f, 0.9f));
      ImGui::Begin(v ? "diverged_b" : "diverged_a", nullptr, flags);
      ImGui::Text("%s diverged at t = %.1f s: the motion stopped being a pose.", slot.source.name.c_str(),
                  slot.frozen_tick * kModelStep);
      ImGui::TextDisabled("This character is frozen; the other one and the app go on.");
      if (ImGui::Button("Reset", ImVec2(-1, 0))) reset_simulation(state);
      ImGui::End();
      ImGui::PopStyleColor();
    }
  }
  if (!state.note.empty() && state.mode == Mode::Drive && !views.empty()) {
    const engine::Viewport& scene = views.front();
    ImGui::SetNextWindowPos(ImVec2(scene.x + 12.0f, scene.y + scene.height - 12.0f), ImGuiCond_Always, ImVec2(0.0f, 1.0f));
    ImGui::SetNextWindowBgAlpha(0.7f);
    ImGui::SetNextWindowSizeConstraints(ImVec2(0, 0), ImVec2(views.back().x + views.back().width - scene.x - 24.0f, 200));
    ImGui::Begin("hud_note", nullptr, flags);
    ImGui::PushTextWrapPos(views.back().x + views.back().width - scene.x - 40.0f);
    ImGui::TextColored(ImVec4(0.98f, 0.85f, 0.45f, 1.0f), "%s", state.note.c_str());
    ImGui::PopTextWrapPos();
    ImGui::End();
  }
  if (views.empty()) return;
  const engine::Viewport& last = views.back();
  ImGui::SetNextWindowPos(ImVec2(last.x + last.width - 12.0f, last.y + 12.0f), ImGuiCond_Always, ImVec2(1.0f, 0.0f));
  ImGui::SetNextWindowBgAlpha(0.55f);
  ImGui::Begin("hud_frame", nullptr, flags);
  const float ms = median_of(state.frame_ms);
  ImGui::Text("%.1f ms  (%.0f fps)", ms, ms > 0.0f ? 1000.0f / ms : 0.0f);
  ImGui::TextDisabled("%s · t = %.1f s%s", mode_name(state.mode), state.ticks * kModelStep, state.paused ? " · paused" : "");
  ImGui::End();
  if (state.clock < state.status_until && !state.status.empty()) {
    ImGui::SetNextWindowPos(ImVec2(last.x + last.width - 12.0f, last.y + 70.0f), ImGuiCond_Always, ImVec2(1.0f, 0.0f));
    ImGui::SetNextWindowBgAlpha(0.7f);
    ImGui::Begin("hud_status", nullptr, flags);
    ImGui::TextUnformatted(state.status.c_str());
    ImGui::End();
  }
}

}  // namespace app
