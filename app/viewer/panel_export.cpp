// panel_export.cpp — what the viewer can write: the recorded take (or, in Reconstruct mode, the
// filled clip) as NPZ, CSV and BVH; screenshots and video. Every file is written atomically.
#include "app/viewer/panels.h"
#include "app/viewer/viewer.h"

#include "flow/core/error.h"
#include "flow/exchange/clip_export.h"
#include "flow/exchange/clip_io.h"
#include "flow/motion/foot_cleanup.h"

#include <imgui.h>

namespace app {
namespace {

// One export button: runs `write(path)` and reports the outcome in the status line.
template <class Write>
void export_button(ViewerState& state, const char* label, const std::string& path, Write&& write) {
  if (!ImGui::Button(label, ImVec2(52, 0))) return;
  try {
    check_take_path(path, state.options);
    write(path);
    set_status(state, "wrote " + path);
  } catch (const std::exception& e) {
    set_status(state, std::string("error: ") + e.what());
  }
}

}  // namespace

void draw_export_panel(ViewerState& state) {
  static char base[256] = "/tmp/flowstep_take";
  ImGui::SetNextItemWidth(-1);
  ImGui::InputText("##base", base, sizeof base);
  const std::string stem = base;
  // One line: the foot-cleanup toggle (off in compare mode until chosen) and what will be written.
  bool clean = clean_feet_on(state);
  if (ImGui::Checkbox("clean feet", &clean)) state.clean_feet = clean;
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("clean planted feet in what is exported (flow/motion/foot_cleanup.h)");
  ImGui::SameLine();
  if (showing_reconstruction(state)) {
    const flow::Clip& raw = state.reconstruction.result.fill.clip;
    ImGui::TextDisabled("filled: %d frames (%.1f s)", raw.frames(), raw.frames() / raw.fps);
    auto filled = [&] { return clean ? flow::clean_feet(raw) : raw; };  // cleaned only when a button is pressed
    const flow::ClipOrigin origin{"", clean};
    export_button(state, "NPZ", stem + ".npz", [&](const std::string& p) { flow::save_clip_npz(p, filled(), origin); });
    ImGui::SameLine();
    export_button(state, "CSV", stem + ".csv", [&](const std::string& p) { flow::write_clip_csv(p, filled()); });
    ImGui::SameLine();
    export_button(state, "BVH", stem + ".bvh", [&](const std::string& p) { flow::write_clip_bvh(p, filled()); });
  } else {
    const Take& raw = state.slots[0].take;
    ImGui::TextDisabled("take: %d frames (%.1f s)%s", raw.frames, raw.frames / kModelFps,
                        slot_count(state) > 1 ? ", left" : "");
    auto take = [&] { return clean ? clean_feet_take(raw) : raw; };
    export_button(state, "NPZ", stem + ".npz", [&](const std::string& p) { export_take_npz(take(), p); });
    ImGui::SameLine();
    export_button(state, "CSV", stem + ".csv", [&](const std::string& p) { export_take_csv(take(), p); });
    ImGui::SameLine();
    export_button(state, "BVH", stem + ".bvh", [&](const std::string& p) { export_take_bvh(take(), p); });
  }
  ImGui::SameLine();
  if (ImGui::Button("PNG", ImVec2(52, 0))) {
    try {
      request_screenshot(state, stem + ".png");
    } catch (const std::exception& e) {
      set_status(state, std::string("error: ") + e.what());
    }
  }
  ImGui::SameLine();
  const bool recording = state.video.width > 0;
  if (ImGui::Button(recording ? "Stop" : "Video", ImVec2(-1, 0))) {
    try {
      if (recording) {
        const std::string written = engine::finish_video(state.video);
        set_status(state, written.empty() ? "no video written" : "wrote " + written);
      } else {
        check_video_path(stem + ".mp4", state.options);
        state.video = engine::start_video(stem + ".mp4", state.options.width, state.options.height, 60);
        set_status(state, "recording " + stem + ".mp4 (ffmpeg)");
      }
    } catch (const std::exception& e) {
      set_status(state, std::string("error: ") + e.what());
    }
  }
}

}  // namespace app
