// panel_timeline.cpp — the playback scrubber across the bottom of the 3D view (Playback and
// Reconstruct modes): play/pause and a slider over the clip's frames.
#include "app/panels.h"

#include <imgui.h>

namespace app {

void draw_timeline(ViewerState& state, const engine::Viewport& scene) {
  if (state.mode == Mode::Drive) return;
  Playback& pb = state.playback;
  const float width = static_cast<float>(scene.width) - 40.0f;
  ImGui::SetNextWindowPos(ImVec2(scene.x + 20.0f, scene.y + scene.height - 52.0f));
  ImGui::SetNextWindowSize(ImVec2(width, 40.0f));
  ImGui::SetNextWindowBgAlpha(0.75f);
  ImGui::Begin("timeline", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings);
  if (pb.clip.frames() == 0) {
    ImGui::TextDisabled("No clip: open one with --clip CLIP.npz (or .bvh)");
    ImGui::End();
    return;
  }
  if (ImGui::Button(pb.playing ? "||" : ">", ImVec2(32, 0))) pb.playing = !pb.playing;
  ImGui::SameLine();
  int frame = static_cast<int>(pb.cursor);
  ImGui::SetNextItemWidth(-1);
  const float seconds = frame / pb.clip.fps;
  char label[64];
  std::snprintf(label, sizeof label, "frame %d / %d   %.2f s", frame, pb.clip.frames() - 1, seconds);
  if (ImGui::SliderInt("##frame", &frame, 0, pb.clip.frames() - 1, label)) {
    pb.cursor = frame;
    pb.playing = false;
  }
  ImGui::End();
}

}  // namespace app
