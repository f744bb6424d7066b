// ui_layer.cpp — drawing the damaged rectangles that ui_damage.cpp finds, and the live lists.
#include "engine/ui_layer.h"

#include <backends/imgui_impl_opengl3.h>
#include <glad/gl.h>

namespace engine {
namespace {

ImDrawData draw_data_of(const ImDrawData& frame, ImDrawList** lists, int count) {
  ImDrawData d = frame;  // same display position, size and scale
  d.CmdLists = lists;
  d.CmdListsCount = count;
  d.TotalVtxCount = d.TotalIdxCount = 0;
  for (int i = 0; i < count; ++i) {
    d.TotalVtxCount += lists[i]->VtxBuffer.Size;
    d.TotalIdxCount += lists[i]->IdxBuffer.Size;
  }
  return d;
}

// Draws what the shown lists have inside `rect`, each command clipped to it, over a cleared rect.
void redraw(UiLayer& layer, const ImDrawData& frame, const UiRect& rect, const ImVec4& clear_colour) {
  clear_ui_rect(frame, rect, clear_colour);

  std::vector<ImDrawList*>& lists = layer.drawn;
  lists.clear();
  layer.saved_clips.clear();
  for (std::size_t i = 0; i < layer.shown.size(); ++i) {
    if (!overlaps(layer.shown_bounds[i], rect)) continue;
    lists.push_back(layer.shown[i].get());
    for (ImDrawCmd& cmd : lists.back()->CmdBuffer)
      layer.saved_clips.push_back(cmd.ClipRect), cmd.ClipRect = intersect(cmd.ClipRect, rect);
  }
  ImDrawData data = draw_data_of(frame, lists.data(), int(lists.size()));
  ImGui_ImplOpenGL3_RenderDrawData(&data);
  std::size_t k = 0;
  for (ImDrawList* list : lists)
    for (ImDrawCmd& cmd : list->CmdBuffer) cmd.ClipRect = layer.saved_clips[k++];
}

}  // namespace

void update_ui_layer(UiLayer& layer, const ImDrawData& data, const UiRect* areas, int area_count,
                     const ImVec4& clear_colour, bool redraw_all) {
  find_ui_damage(layer, data, areas, area_count, redraw_all);
  for (const UiRect& rect : layer.damage) redraw(layer, data, rect, clear_colour);
}

void clear_ui_rect(const ImDrawData& data, const UiRect& rect, const ImVec4& colour) {
  // A plot's clearing callback redrawn inside a damaged rectangle it does not meet gets an empty clip;
  // glScissor would refuse its negative size and the clear would then wipe the last scissor's pixels.
  if (is_empty(rect)) return;
  const ImVec2 scale = data.FramebufferScale;
  const int framebuffer_height = int(data.DisplaySize.y * scale.y);
  const int x0 = int((rect.x - data.DisplayPos.x) * scale.x), x1 = int((rect.z - data.DisplayPos.x) * scale.x);
  const int y0 = int((rect.y - data.DisplayPos.y) * scale.y), y1 = int((rect.w - data.DisplayPos.y) * scale.y);
  GLfloat previous[4];
  glGetFloatv(GL_COLOR_CLEAR_VALUE, previous);
  const GLboolean scissored = glIsEnabled(GL_SCISSOR_TEST);
  glEnable(GL_SCISSOR_TEST);
  glScissor(x0, framebuffer_height - y1, x1 - x0, y1 - y0);  // OpenGL's origin is bottom-left
  glClearColor(colour.x, colour.y, colour.z, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  glClearColor(previous[0], previous[1], previous[2], previous[3]);
  if (!scissored) glDisable(GL_SCISSOR_TEST);
}

void draw_ui_layer(UiLayer& layer, const ImDrawData& data) {
  ImDrawData live = draw_data_of(data, layer.live.data(), int(layer.live.size()));
  ImGui_ImplOpenGL3_RenderDrawData(&live);
}

}  // namespace engine
