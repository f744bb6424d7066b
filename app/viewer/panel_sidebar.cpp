// panel_sidebar.cpp — the layout of the window and the left column that hosts the panels (and the
// Author window that floats beside it).
#include "app/viewer/panels.h"

#include <imgui.h>

#include <algorithm>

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
  if (ImGui::CollapsingHeader("Markers", ImGuiTreeNodeFlags_DefaultOpen)) draw_markers_panel(state);
  if (ImGui::CollapsingHeader("Export", ImGuiTreeNodeFlags_DefaultOpen)) draw_export_panel(state);
  ImGui::End();

  // Authoring floats over the 3D view's top-left, collapsed until opened: in this column it would
  // overflow at 720 px, and a column that scrolls is drawn again in full every frame (engine/ui_layer.h).
  AuthorState& author = state.author;
  if (author.panel_request)
    ImGui::SetNextWindowCollapsed(!*author.panel_request, ImGuiCond_Always), author.panel_request.reset();
  else
    ImGui::SetNextWindowCollapsed(true, ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowPos(ImVec2(static_cast<float>(area.x + area.width) + 12.0f, 84.0f), ImGuiCond_FirstUseEver);
  // At most the 3D view's upper part, so it ends above the timeline; longer, it scrolls.
  ImGui::SetNextWindowSize(ImVec2(330.0f, std::max(160.0f, 0.42f * static_cast<float>(area.height))),
                           ImGuiCond_FirstUseEver);
  if (ImGui::Begin("Author", nullptr, ImGuiWindowFlags_NoSavedSettings)) draw_author_panel(state);
  ImGui::End();
}

}  // namespace app
