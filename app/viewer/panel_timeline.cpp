// panel_timeline.cpp — the playback scrubber across the bottom of the 3D view (Playback and
// Reconstruct modes): play/pause and a slider over the clip's frames; the frames on which a take
// has gaps (markers it did not see, flow/exchange/gaps.h) are marked in red along the slider.
// An authored take (viewer_author.h) shows above the slider its heel contacts (left above right), its
// commanded speed as a line, and the selected span as a band; dragging across the strip selects a span.
#include "app/viewer/panels.h"

#include "flow/motion/foot_contact.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>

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

// The heel contacts of a clip, computed once per clip shown.
const std::array<std::vector<uint8_t>, 2>& heel_contacts(const flow::Clip& clip) {
  // Keyed by the buffer, its length and two of its values: a new take may reuse a freed buffer.
  static const float* key = nullptr;
  static int key_frames = -1;
  static float key_values[2] = {0, 0};
  static std::array<std::vector<uint8_t>, 2> contacts;
  const float values[2] = {clip.frames() ? clip.markers(0, 0) : 0.0f,
                           clip.frames() ? clip.markers(2, clip.frames() - 1) : 0.0f};
  if (key != clip.markers.data() || key_frames != clip.frames() || key_values[0] != values[0] ||
      key_values[1] != values[1]) {
    key = clip.markers.data();
    key_frames = clip.frames();
    key_values[0] = values[0];
    key_values[1] = values[1];
    for (int side = 0; side < 2; ++side)
      contacts[size_t(side)] = clip.frames() >= 2
                                   ? flow::foot_contacts(clip, side ? flow::RHeel : flow::LHeel).in_contact
                                   : std::vector<uint8_t>{};
  }
  return contacts;
}

// Contacts, the commanded speed and the selection of an authored take, in the strip [min, max].
void draw_take_strip(const ViewerState& state, const flow::Clip& clip, ImVec2 min, ImVec2 max) {
  const int frames = clip.frames();
  if (frames < 2) return;
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const float scale = (max.x - min.x) / static_cast<float>(frames - 1);
  const float height = max.y - min.y;
  const auto& contacts = heel_contacts(clip);
  for (int side = 0; side < 2; ++side) {
    const auto& c = contacts[size_t(side)];
    const float y0 = min.y + (side ? 0.5f : 0.0f) * height, y1 = y0 + 0.4f * height;
    for (int t = 0; t < int(c.size()); ++t)
      if (c[size_t(t)])
        draw->AddRectFilled(ImVec2(min.x + scale * float(t), y0), ImVec2(min.x + scale * float(t + 1), y1),
                            side ? IM_COL32(90, 150, 235, 200) : IM_COL32(235, 150, 90, 200));
  }
  if (clip.controls.cols() == frames) {
    float top = 0.1f;
    for (int t = 0; t < frames; ++t) top = std::max(top, clip.controls.col(t).head<2>().norm());
    for (int t = 1; t < frames; ++t) {
      const float a = clip.controls.col(t - 1).head<2>().norm() / top, b = clip.controls.col(t).head<2>().norm() / top;
      draw->AddLine(ImVec2(min.x + scale * float(t - 1), max.y - a * height),
                    ImVec2(min.x + scale * float(t), max.y - b * height), IM_COL32(240, 240, 240, 220), 1.5f);
    }
  }
  const flow::Session& s = state.author.session;
  if (s.selection_end_s > s.selection_begin_s) {
    const float x0 = min.x + scale * float(s.selection_begin_s * clip.fps),
                x1 = min.x + scale * float(s.selection_end_s * clip.fps);
    draw->AddRectFilled(ImVec2(x0, min.y), ImVec2(x1, max.y), IM_COL32(255, 215, 80, 70));
    draw->AddRect(ImVec2(x0, min.y), ImVec2(x1, max.y), IM_COL32(255, 215, 80, 220));
  }
}

}  // namespace

void draw_timeline(ViewerState& state, const engine::Viewport& scene) {
  if (state.mode == Mode::Drive) return;
  Playback& pb = state.playback;
  const float width = static_cast<float>(scene.width) - 40.0f;
  // An authored take gets a strip above the slider (contacts, speed, selection).
  const bool authored = selected_take(state) && selected_take(state)->clip.frames() == pb.clip.frames();
  const float strip = authored ? 34.0f : 0.0f;
  ImGui::SetNextWindowPos(ImVec2(scene.x + 20.0f, scene.y + scene.height - 52.0f - strip));
  ImGui::SetNextWindowSize(ImVec2(width, 40.0f + strip));
  ImGui::SetNextWindowBgAlpha(0.75f);
  ImGui::Begin("timeline", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings);
  if (pb.clip.frames() == 0) {
    ImGui::TextDisabled("No clip: open one with --clip CLIP.npz (or .bvh)");
    ImGui::End();
    return;
  }
  if (authored) {
    const ImVec2 at = ImGui::GetCursorScreenPos();
    const float left = 32.0f + ImGui::GetStyle().ItemSpacing.x;
    const ImVec2 min(at.x + left, at.y), max(at.x + ImGui::GetContentRegionAvail().x, at.y + strip - 6.0f);
    draw_take_strip(state, pb.clip, min, max);
    // Dragging across the strip selects that span (seconds, whole frames).
    ImGui::SetCursorScreenPos(min);
    ImGui::InvisibleButton("##span", ImVec2(std::max(1.0f, max.x - min.x), strip - 4.0f));
    const auto seconds_at = [&](float x) {
      const float u = std::clamp((x - min.x) / std::max(1.0f, max.x - min.x), 0.0f, 1.0f);
      return std::round(u * float(pb.clip.frames() - 1)) / pb.clip.fps;
    };
    flow::Session& session = state.author.session;
    if (ImGui::IsItemActivated())
      session.selection_begin_s = session.selection_end_s = seconds_at(ImGui::GetMousePos().x);
    if (ImGui::IsItemActive()) {
      const float from = seconds_at(ImGui::GetIO().MouseClickedPos[0].x), to = seconds_at(ImGui::GetMousePos().x);
      session.selection_begin_s = std::min(from, to);
      session.selection_end_s = std::max(from, to);
    }
    ImGui::SetCursorScreenPos(ImVec2(at.x, at.y + strip - 4.0f + ImGui::GetStyle().ItemSpacing.y));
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
