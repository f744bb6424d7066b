// panel_timeline.cpp — the playback scrubber across the bottom of the 3D view (Playback and
// Reconstruct modes): play/pause and a slider over the clip's frames; the frames on which a take
// has gaps (markers it did not see, flow/exchange/gaps.h) are marked in red along the slider.
#include "app/viewer/panels.h"

#include <imgui.h>

namespace app {

namespace {

// One red bar along the slider's lower edge per run of frames with a gap.
void draw_gap_marks(const flow::Clip& clip, ImVec2 min, ImVec2 max) {
  const int frames = static_cast<int>(clip.unseen.size());
  if (frames < 2) return;
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const float scale = (max.x - min.x) / static_cast<float>(frames - 1);
  auto gap_at = [&](int t) {
    for (bool u : clip.unseen[size_t(t)])
      if (u) return true;
    return false;
  };
  for (int t = 0; t < frames;) {
    if (!gap_at(t)) {
      ++t;
      continue;
    }
    const int first = t;
    while (t < frames && gap_at(t)) ++t;
    const float x0 = min.x + scale * static_cast<float>(first) - 1.0f,
                x1 = min.x + scale * static_cast<float>(t - 1) + 1.0f;
    draw->AddRectFilled(ImVec2(x0, max.y - 5.0f), ImVec2(x1, max.y), IM_COL32(235, 60, 50, 255));
  }
}

}  // namespace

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
  draw_gap_marks(pb.clip, ImGui::GetItemRectMin(), ImGui::GetItemRectMax());
  ImGui::End();
}

}  // namespace app
