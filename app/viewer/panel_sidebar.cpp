// panel_sidebar.cpp — the layout of the window and the left column that hosts the panels.
#include "app/viewer/panels.h"

#include <imgui.h>

namespace app {

Layout compute_layout(int width, int height, bool show_ui) {
  Layout l;
  if (!show_ui) {
    l.scene = {0, 0, width, height};
    return l;
  }
  const int sidebar = width >= 1100 ? 336 : width / 4;
  const int plots = height >= 640 ? 236 : height / 3;
  l.sidebar = {0, 0, sidebar, height};
  l.plots = {sidebar, height - plots, width - sidebar, plots};
  l.scene = {sidebar, 0, width - sidebar, height - plots};
  return l;
}

void draw_sidebar(ViewerState& state, const engine::Viewport& area) {
  ImGui::SetNextWindowPos(ImVec2(static_cast<float>(area.x), static_cast<float>(area.y)));
  ImGui::SetNextWindowSize(ImVec2(static_cast<float>(area.width), static_cast<float>(area.height)));
  ImGui::SetNextWindowBgAlpha(0.0f);  // the frame is cleared to the panel colour (engine/window.h)
  const ImGuiWindowFlags flags =
      ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoTitleBar;
  ImGui::Begin("flowstep", nullptr, flags);
  ImGui::TextColored(ImVec4(0.98f, 0.60f, 0.22f, 1.0f), "flowstep");
  ImGui::SameLine();
  ImGui::TextDisabled("motion synthesis studio");
  ImGui::Separator();
  if (ImGui::CollapsingHeader("Drive", ImGuiTreeNodeFlags_DefaultOpen)) draw_drive_panel(state);
  if (ImGui::CollapsingHeader("Author", ImGuiTreeNodeFlags_DefaultOpen)) draw_author_panel(state);
  if (ImGui::CollapsingHeader("Markers", ImGuiTreeNodeFlags_DefaultOpen)) draw_markers_panel(state);
  if (ImGui::CollapsingHeader("Export", ImGuiTreeNodeFlags_DefaultOpen)) draw_export_panel(state);
  ImGui::End();
}

}  // namespace app
