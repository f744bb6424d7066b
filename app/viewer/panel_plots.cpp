// panel_plots.cpp — the live plots along the bottom: heel speed with v_tol, each character's foot
// skating (the heels' median speed over their contact frames of the last 4 s, foot_contact.h) and
// the gait diagram,
// footstep count against v_tol (Fig. 3 of the paper, over the last 10 s), bone-length RMSE with
// the per-bone deviation, and the per-frame log-likelihood. Compare mode overlays both characters.
#include "app/viewer/panels.h"
#include "app/viewer/viewer_scene.h"
#include "engine/plot.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>

namespace app {
namespace {

ImU32 to_u32(const glm::vec4& c, float alpha = 1.0f) {
  return ImGui::ColorConvertFloat4ToU32(ImVec4(c.r, c.g, c.b, alpha));
}

std::vector<float> relative_times(const PlotHistory& p) {
  std::vector<float> t(p.time.begin(), p.time.end());
  const float now = t.empty() ? 0.0f : t.back();
  for (float& v : t) v -= now;
  return t;
}

std::vector<engine::PlotRange> contact_intervals(const std::deque<float>& speed, const std::vector<float>& t,
                                                 float v_tol) {
  std::vector<engine::PlotRange> out;
  for (std::size_t i = 0; i < speed.size(); ++i) {
    if (speed[i] >= v_tol) continue;
    const float end = i + 1 < t.size() ? t[i + 1] : t[i] + static_cast<float>(kTickSeconds);
    if (!out.empty() && std::fabs(out.back().max - t[i]) < 1e-4f)
      out.back().max = end;
    else
      out.push_back({t[i], end});
  }
  return out;
}

void heel_speed_plot(ViewerState& state, ImVec2 size) {
  engine::PlotFrame f = engine::begin_plot("Heel speed", size, {-10.0f, 0.0f}, {0.0f, 3.0f}, "s", "m/s");
  for (int s = 0; s < slot_count(state); ++s) {
    const PlotHistory& p = state.slots[s].plots;
    const auto t = relative_times(p);
    const std::vector<float> left(p.left_heel_speed.begin(), p.left_heel_speed.end());
    const std::vector<float> right(p.right_heel_speed.begin(), p.right_heel_speed.end());
    plot_line(f, t.data(), left.data(), static_cast<int>(t.size()), to_u32(state.slots[s].color));
    plot_line(f, t.data(), right.data(), static_cast<int>(t.size()), to_u32(state.slots[s].color, 0.45f));
  }
  plot_hline(f, state.v_tol, to_u32(kContactColor), "v_tol");
  plot_legend(f, "left heel", IM_COL32(230, 230, 230, 255));
  plot_legend(f, "right heel", IM_COL32(230, 230, 230, 110));
  // Skating, live: a planted heel in mocap reads ~0.05 m/s; sliding shows as a line off the floor.
  for (int s = 0; s < slot_count(state); ++s) {
    const flow::SkateStats& skate = state.slots[s].plots.skate.stats;
    char label[64];
    const char* tag = slot_count(state) > 1 ? (s ? "B " : "A ") : "";
    if (skate.valid()) {
      std::snprintf(label, sizeof label, "%sskate %.2f m/s", tag, skate.median_mps);
      plot_hline(f, static_cast<float>(skate.median_mps), to_u32(state.slots[s].color, 0.8f));
    } else {
      std::snprintf(label, sizeof label, "%sskate: no contact", tag);
    }
    plot_legend(f, label, to_u32(state.slots[s].color));
  }
  end_plot(f);
  std::vector<engine::GaitRow> rows;
  for (int s = 0; s < slot_count(state); ++s) {
    const PlotHistory& p = state.slots[s].plots;
    const auto t = relative_times(p);
    const std::string tag = slot_count(state) > 1 ? (s ? " B" : " A") : "";
    rows.push_back({"L" + tag, contact_intervals(p.left_heel_speed, t, state.v_tol), to_u32(state.slots[s].color)});
    rows.push_back(
        {"R" + tag, contact_intervals(p.right_heel_speed, t, state.v_tol), to_u32(state.slots[s].color, 0.6f)});
  }
  engine::gait_bars("Contacts", ImVec2(size.x, ImGui::GetContentRegionAvail().y), {-10.0f, 0.0f}, rows);
}

void footstep_plot(ViewerState& state, ImVec2 size) {
  float top = 4.0f;
  for (int s = 0; s < slot_count(state); ++s) {
    const auto& stats = state.slots[s].plots.footsteps.stats;  // analysed per model frame (viewer_sim.cpp)
    for (const auto& point : stats.curve) top = std::max(top, static_cast<float>(point.count) * 1.15f);
  }
  engine::PlotFrame f = engine::begin_plot("Footsteps vs v_tol", size, {0.0f, 4.0f}, {0.0f, top}, "m/s", "(10 s)");
  for (int s = 0; s < slot_count(state); ++s) {
    const auto& stats = state.slots[s].plots.footsteps.stats;
    std::vector<float> x, y;
    for (const auto& point : stats.curve) x.push_back(point.vtol), y.push_back(static_cast<float>(point.count));
    plot_line(f, x.data(), y.data(), static_cast<int>(x.size()), to_u32(state.slots[s].color));
    if (stats.f_est > 0) {  // v_tol^95 marked on the curve; its value in the legend
      const auto hit = std::find_if(stats.curve.begin(), stats.curve.end(),
                                    [&](const auto& p) { return p.vtol >= stats.vtol95 - 1e-6f; });
      plot_point(f, stats.vtol95, hit != stats.curve.end() ? static_cast<float>(hit->count) : 0.0f,
                 to_u32(state.slots[s].color));
      char label[48];
      std::snprintf(label, sizeof label, "%sv_tol^95 = %.2f", slot_count(state) > 1 ? (s ? "B  " : "A  ") : "",
                    stats.vtol95);
      plot_legend(f, label, to_u32(state.slots[s].color));
    }
  }
  plot_vline(f, state.v_tol, to_u32(kContactColor, 0.7f));
  end_plot(f);
}

void bone_plot(ViewerState& state, ImVec2 size) {
  float top = 0.01f;
  for (int s = 0; s < slot_count(state); ++s)
    for (float v : state.slots[s].plots.bone_rmse) top = std::max(top, v * 100.0f * 1.2f);
  engine::PlotFrame f =
      engine::begin_plot("Bone-length RMSE", size, {-10.0f, 0.0f}, {0.0f, std::max(top, 1.0f)}, "s", "cm");
  for (int s = 0; s < slot_count(state); ++s) {
    const PlotHistory& p = state.slots[s].plots;
    const auto t = relative_times(p);
    std::vector<float> cm;
    for (float v : p.bone_rmse) cm.push_back(v * 100.0f);
    plot_line(f, t.data(), cm.data(), static_cast<int>(t.size()), to_u32(state.slots[s].color));
  }
  end_plot(f);
  // Per-bone deviation of the latest frame as small bars (cm), one column per bone.
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const float height = ImGui::GetContentRegionAvail().y;
  ImGui::Dummy(ImVec2(size.x, height));
  engine::fill_background(draw, origin, {origin.x + size.x, origin.y + height}, IM_COL32(20, 22, 26, 255));
  draw->AddText({origin.x + 6, origin.y + 2}, IM_COL32(225, 228, 235, 255), "Per bone (±5 cm)");
  const float mid = origin.y + height * 0.6f, half = height * 0.3f, left = origin.x + 38.0f;
  const float bar = (size.x - 44.0f) / (flow::kBones * slot_count(state));
  draw->AddLine({left, mid}, {origin.x + size.x - 6, mid}, IM_COL32(255, 255, 255, 40));
  for (int s = 0; s < slot_count(state); ++s)
    for (int b = 0; b < flow::kBones; ++b) {
      const float cm = std::clamp(state.slots[s].plots.bone_deviation[b] * 100.0f, -5.0f, 5.0f);
      const float x = left + (b * slot_count(state) + s) * bar;
      draw->AddRectFilled({x, std::min(mid, mid - cm / 5.0f * half)},
                          {x + bar - 1.0f, std::max(mid, mid - cm / 5.0f * half) + 1.0f},
                          to_u32(state.slots[s].color, 0.9f));
    }
}

void likelihood_plot(ViewerState& state, ImVec2 size) {
  std::vector<float> all;
  for (int s = 0; s < slot_count(state); ++s)
    all.insert(all.end(), state.slots[s].plots.log_likelihood.begin(), state.slots[s].plots.log_likelihood.end());
  const engine::PlotRange y = engine::fit_range(all.data(), static_cast<int>(all.size()), 10.0f, false);
  engine::PlotFrame f = engine::begin_plot("Log-likelihood", size, {-10.0f, 0.0f}, y, "s", "nats/frame");
  bool any = false;
  for (int s = 0; s < slot_count(state); ++s) {
    const PlotHistory& p = state.slots[s].plots;
    const auto t = relative_times(p);
    const std::vector<float> ll(p.log_likelihood.begin(), p.log_likelihood.end());
    for (float v : ll) any = any || std::isfinite(v);
    plot_line(f, t.data(), ll.data(), static_cast<int>(t.size()), to_u32(state.slots[s].color));
    if (state.slots[s].source.is_model)
      plot_legend(f, state.slots[s].source.name.c_str(), to_u32(state.slots[s].color));
  }
  end_plot(f);
  if (!any) {
    const ImVec2 mid((f.inner_min.x + f.inner_max.x) * 0.5f, (f.inner_min.y + f.inner_max.y) * 0.5f);
    const char* text = state.mode == Mode::Reconstruct ? "no likelihood at this frame" : "playback: no likelihood";
    const ImVec2 ts = ImGui::CalcTextSize(text);
    ImGui::GetWindowDrawList()->AddText({mid.x - ts.x * 0.5f, mid.y}, IM_COL32(150, 155, 165, 255), text);
  }
}

}  // namespace

void draw_plots_panel(ViewerState& state, const engine::Viewport& area) {
  ImGui::SetNextWindowPos(ImVec2(static_cast<float>(area.x), static_cast<float>(area.y)));
  ImGui::SetNextWindowSize(ImVec2(static_cast<float>(area.width), static_cast<float>(area.height)));
  ImGui::SetNextWindowBgAlpha(0.0f);  // the frame is cleared to the panel colour (engine/window.h)
  ImGui::Begin("plots", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove);
  const float gap = ImGui::GetStyle().ItemSpacing.x;
  const float width = (ImGui::GetContentRegionAvail().x - 3.0f * gap) / 4.0f;
  const float height = ImGui::GetContentRegionAvail().y;
  const float top = height * 0.66f;
  auto column = [&](const char* id, auto&& body) {
    ImGui::BeginChild(id, ImVec2(width, height), false, ImGuiWindowFlags_NoScrollbar);
    body();
    ImGui::EndChild();
    ImGui::SameLine();
  };
  column("heel", [&] { heel_speed_plot(state, ImVec2(width, top)); });
  column("steps", [&] { footstep_plot(state, ImVec2(width, height)); });
  column("bones", [&] { bone_plot(state, ImVec2(width, top)); });
  column("ll", [&] { likelihood_plot(state, ImVec2(width, height)); });
  ImGui::End();
}

}  // namespace app
