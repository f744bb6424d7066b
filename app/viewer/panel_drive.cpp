// panel_drive.cpp — mode, the models in each slot, run control (pause, step, reset), temperature
// and seed, the fill mode of reconstruction, camera, tuning.
#include "app/viewer/panels.h"
#include "app/viewer/viewer.h"

#include "flow/core/error.h"

#include <imgui.h>

namespace app {
namespace {

// "Left" / "Right": which of the available models (or playback) runs in a slot.
// `label` "##..." hides it (compare mode's two combos share one row, A left and B right).
void model_combo(ViewerState& state, int slot, const char* label_text) {
  const int current = state.slots[slot].choice;
  const char* shown = current >= 0 ? state.models[current].name.c_str() : "playback (no model)";
  const bool open = ImGui::BeginCombo(label_text, shown);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(slot ? "B: the right character's model" : "A: the left character's model");
  if (!open) return;
  for (int c = -1; c < static_cast<int>(state.models.size()); ++c) {
    const char* label = c >= 0 ? state.models[c].name.c_str() : "playback (no model)";
    if (!ImGui::Selectable(label, c == current) || c == current) continue;
    try {
      set_slot_model(state, slot, c);
    } catch (const flow::Error& e) {
      set_status(state, std::string("error: ") + e.what());
    }
  }
  ImGui::EndCombo();
}

}  // namespace

void draw_drive_panel(ViewerState& state) {
  int mode = static_cast<int>(state.mode);
  ImGui::RadioButton("Drive", &mode, 0);
  ImGui::SameLine();
  ImGui::RadioButton("Playback", &mode, 1);
  ImGui::SameLine();
  ImGui::RadioButton("Reconstruct", &mode, 2);
  if (mode != static_cast<int>(state.mode)) set_mode(state, static_cast<Mode>(mode));
  bool compare = state.compare;
  if (ImGui::Checkbox("Compare side by side", &compare)) set_compare(state, compare);
  if (state.mode == Mode::Drive) {  // on the same line: the sidebar must not overflow in compare mode
    ImGui::SameLine();
    bool lock = lock_feet_on(state);
    if (ImGui::Checkbox("lock feet", &lock)) state.lock_feet = lock;
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip(
          "Lock each planted foot in place, legs by IK, before the pose joins the model's history\n"
          "(beyond the paper; off in compare mode, where the models are compared raw)");
    bool follow = root_motion_on(state);
    if (ImGui::Checkbox("root motion", &follow)) state.root_motion = follow;
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip(
          "The character's root follows its planted feet, near where the keys drive it, and the lag is fed\n"
          "back into the model's command (beyond the paper; off in compare mode)");
  }
  if (!state.models.empty()) {
    if (state.compare) {  // one row for both, so the sidebar fits a 720-pixel window
      const float half = (ImGui::GetContentRegionAvail().x - ImGui::GetStyle().ItemSpacing.x) / 2;
      ImGui::SetNextItemWidth(half);
      model_combo(state, 0, "##left model");
      ImGui::SameLine();
      ImGui::SetNextItemWidth(half);
      model_combo(state, 1, "##right model");
    } else {
      model_combo(state, 0, "Left");
    }
  }
  if (state.mode == Mode::Reconstruct) {
    int fill = static_cast<int>(state.reconstruction.mode);
    ImGui::TextUnformatted("Fill");
    ImGui::SameLine();
    ImGui::RadioButton("reverse (paper)", &fill, 0);
    ImGui::SameLine();
    ImGui::RadioButton("forward", &fill, 1);
    state.reconstruction.mode = static_cast<flow::FillMode>(fill);
    ImGui::Checkbox("anchor holes to observed markers", &state.reconstruction.anchor);
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("Move each filled marker by the error of its nearest observed markers (beyond the paper)");
  }

  if (ImGui::Button(state.paused ? "Resume" : "Pause", ImVec2(80, 0))) state.paused = !state.paused;
  ImGui::SameLine();
  ImGui::BeginDisabled(!state.paused);
  if (ImGui::Button("Step", ImVec2(60, 0))) state.tick_once = true;
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::Button("Reset", ImVec2(-1, 0))) reset_simulation(state);

  ImGui::SliderFloat("Temperature", &state.temperature, 0.0f, 1.5f, "%.2f");
  int seed = static_cast<int>(state.seed);
  if (ImGui::InputInt("Seed", &seed)) {  // a new seed is a new take: both characters start over on it
    state.seed = static_cast<std::uint64_t>(seed < 0 ? 0 : seed);
    reset_simulation(state);
  }
  ImGui::SliderFloat("v_tol", &state.v_tol, 0.02f, 0.6f, "%.2f m/s");

  int camera = static_cast<int>(state.camera.mode);
  const char* cameras[] = {"Follow", "Orbit", "Free"};
  if (ImGui::Combo("Camera", &camera, cameras, 3)) {
    if (state.camera.mode != engine::CameraMode::Free && camera == 2)
      state.camera.position = engine::camera_eye(state.camera);
    state.camera.mode = static_cast<engine::CameraMode>(camera);
  }
  if (ImGui::TreeNode("Controls")) {
    ImGui::SliderFloat("Walk", &state.drive.walk_speed, 0.3f, 2.5f, "%.2f m/s");
    ImGui::SliderFloat("Run", &state.drive.run_speed, 1.0f, 5.0f, "%.2f m/s");
    ImGui::SliderFloat("Halflife", &state.drive.halflife, 0.05f, 1.0f, "%.2f s");
    ImGui::Checkbox("Trails", &state.show_trails);
    ImGui::SameLine();
    ImGui::Checkbox("Ghost", &state.show_ghost);
    ImGui::TextDisabled("WASD move, Q/E turn, Shift run,\nmouse drag orbit, wheel zoom, click a marker");
    ImGui::TreePop();
  }
}

}  // namespace app
