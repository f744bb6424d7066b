// panel_hud.cpp — text over each 3D view: who animates the character (and whether it is a model),
// engine time, frame time, and a divergence warning with a reset button.
#include "app/panels.h"
#include "app/viewer_scene.h"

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
    const char* name = state.mode == Mode::Drive ? slot.source.name.c_str() : "dataset clip (ground truth)";
    ImGui::TextColored(color, "%s %s", views.size() > 1 ? (v ? "B" : "A") : "", name);
    if (state.mode == Mode::Drive && !slot.source.is_model)
      ImGui::TextDisabled("playback along the driven root, not a model");
    if (state.mode == Mode::Reconstruct && !slot.source.is_model)
      ImGui::TextDisabled("reconstruction needs a model (--model)");
    if (state.mode == Mode::Drive) ImGui::Text("engine %.2f ms / frame", slot.engine_ms);
    ImGui::End();

    if (slot.frozen) {
      ImGui::SetNextWindowPos(ImVec2(views[v].x + views[v].width * 0.5f, views[v].y + views[v].height * 0.35f),
                              ImGuiCond_Always, ImVec2(0.5f, 0.5f));
      ImGui::PushStyleColor(ImGuiCol_WindowBg, ImVec4(0.45f, 0.08f, 0.08f, 0.9f));
      ImGui::Begin(v ? "diverged_b" : "diverged_a", nullptr, flags);
      ImGui::Text("%s diverged: the motion stopped being a pose.", slot.source.name.c_str());
      if (ImGui::Button("Reset", ImVec2(-1, 0))) reset_simulation(state);
      ImGui::End();
      ImGui::PopStyleColor();
    }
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
