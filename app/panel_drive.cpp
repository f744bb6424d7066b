// panel_drive.cpp — mode, run control (pause, step, reset), temperature and seed, camera, tuning.
#include "app/panels.h"
#include "app/viewer.h"

#include <imgui.h>

namespace app {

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

  if (ImGui::Button(state.paused ? "Resume" : "Pause", ImVec2(80, 0))) state.paused = !state.paused;
  ImGui::SameLine();
  ImGui::BeginDisabled(!state.paused);
  if (ImGui::Button("Step", ImVec2(60, 0))) state.step_once = true;
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::Button("Reset", ImVec2(-1, 0))) reset_simulation(state);

  ImGui::SliderFloat("Temperature", &state.temperature, 0.0f, 1.5f, "%.2f");
  int seed = static_cast<int>(state.seed);
  if (ImGui::InputInt("Seed", &seed)) state.seed = static_cast<std::uint64_t>(seed < 0 ? 0 : seed);
  ImGui::SliderFloat("v_tol", &state.v_tol, 0.02f, 0.6f, "%.2f m/s");

  int camera = static_cast<int>(state.camera.mode);
  const char* cameras[] = {"Follow", "Orbit", "Free"};
  if (ImGui::Combo("Camera", &camera, cameras, 3)) {
    if (state.camera.mode != engine::CameraMode::Free && camera == 2) state.camera.position = engine::camera_eye(state.camera);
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
