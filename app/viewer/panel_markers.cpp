// panel_markers.cpp — which markers are knocked out: presets and one checkbox per marker.
#include "app/viewer/panels.h"
#include "app/viewer/viewer_scene.h"

#include <imgui.h>

namespace app {

void draw_markers_panel(ViewerState& state) {
  const char* presets[] = {"none", "left_arm", "right_arm", "legs", "random30"};
  const char* labels[] = {"All", "L arm", "R arm", "Legs", "30%"};
  for (int i = 0; i < 5; ++i) {
    if (i) ImGui::SameLine();
    if (ImGui::SmallButton(labels[i])) state.missing = missing_from_text(presets[i], state.seed + state.ticks);
  }
  int count = 0;
  for (bool m : state.missing) count += m;
  ImGui::TextDisabled("%d of %d missing from the history", count, flow::kMarkers);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("A missing marker is zeroed in the history fed to the model. Click a marker to toggle it.");
  const ImVec4 red(kMissingColor.r, kMissingColor.g, kMissingColor.b, 1.0f);
  ImGui::PushStyleVar(ImGuiStyleVar_FramePadding, ImVec2(2.0f, 1.0f));
  ImGui::PushStyleVar(ImGuiStyleVar_ItemInnerSpacing, ImVec2(4.0f, 2.0f));
  if (ImGui::BeginTable("markers", 3, ImGuiTableFlags_SizingStretchSame)) {
    for (int j = 0; j < flow::kMarkers; ++j) {
      ImGui::TableNextColumn();
      const bool present = !state.missing[j];
      bool checked = present;
      if (!present) ImGui::PushStyleColor(ImGuiCol_Text, red);
      ImGui::PushID(j);
      if (ImGui::Checkbox(flow::kMarkerNames[j].data(), &checked)) state.missing[j] = !checked;
      ImGui::PopID();
      if (!present) ImGui::PopStyleColor();
    }
    ImGui::EndTable();
  }
  ImGui::PopStyleVar(2);
}

}  // namespace app
