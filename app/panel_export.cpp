// panel_export.cpp — the recorded take (NPZ, CSV), screenshots and video. Files are atomic.
#include "app/panels.h"
#include "app/viewer.h"

#include "flow/error.h"

#include <imgui.h>

namespace app {

void draw_export_panel(ViewerState& state) {
  static char base[256] = "/tmp/flowstep_take";
  ImGui::SetNextItemWidth(-1);
  ImGui::InputText("##base", base, sizeof base);
  const Take& take = state.slots[0].take;
  ImGui::TextDisabled("take: %d frames (%.1f s)%s", take.frames, take.frames / kModelFps,
                      slot_count(state) > 1 ? ", left character" : "");
  const std::string stem = base;
  try {
    if (ImGui::Button("NPZ", ImVec2(60, 0))) export_take_npz(take, stem + ".npz"), set_status(state, "wrote " + stem + ".npz");
    ImGui::SameLine();
    if (ImGui::Button("CSV", ImVec2(60, 0))) export_take_csv(take, stem + ".csv"), set_status(state, "wrote " + stem + ".csv");
    ImGui::SameLine();
    if (ImGui::Button("PNG", ImVec2(60, 0))) request_screenshot(state, stem + ".png");
    ImGui::SameLine();
    const bool recording = state.video.width > 0;
    if (ImGui::Button(recording ? "Stop" : "Video", ImVec2(-1, 0))) {
      if (recording) {
        const std::string written = engine::finish_video(state.video);
        set_status(state, written.empty() ? "no video written" : "wrote " + written);
      } else {
        state.video = engine::start_video(stem + ".mp4", state.options.width, state.options.height, 60);
        set_status(state, engine::have_ffmpeg() ? "recording MP4 (ffmpeg)" : "recording a PNG sequence (no ffmpeg)");
      }
    }
  } catch (const std::exception& e) {
    set_status(state, std::string("error: ") + e.what());
  }
  ImGui::TextDisabled("BVH export needs the rotation fit (not yet)");
}

}  // namespace app
