// ui_layer.h — Dear ImGui's docked panels, drawn again only where they changed.
//
// Under a software rasterizer (llvmpipe) the UI's thousands of small triangles (text, anti-aliased
// plot lines) cost as much as a 3D view, yet from one frame to the next most of them are the same:
// panels change where the mouse is, plots where their data scrolls. A UiLayer keeps copies of the
// draw lists of the windows that lie inside its `areas` (panels docked to the window's edges: opaque,
// never under the 3D views) and compares each frame's lists with them: only the damaged rectangles
// (the bounds of the vertices that differ) are cleared and drawn again, and the window presents just
// those and the 3D views (present_regions, engine/window.h). Every other window (overlays on the 3D
// views, popups, tooltips) is drawn directly, every frame, on top; what it covered is damaged after.
//
// The damage is found without OpenGL (ui_damage.cpp, tested so); ui_layer.cpp draws it.
//
//   UiLayer layer = create_ui_layer(window.partial_present);
//   per frame: ...ImGui windows...; ImGui::Render();
//              update_ui_layer(layer, *ImGui::GetDrawData(), areas, n, panel_colour, window.needs_full_present);
//              ...draw the 3D views...;  draw_ui_layer(layer, *ImGui::GetDrawData());
//              present_regions(window, {3D area} + layer.damage + layer.live_bounds)
// Disabled (a GPU, or no partial presentation), every list is drawn directly every frame.
#pragma once
#include <imgui.h>

#include <algorithm>
#include <memory>
#include <vector>

namespace engine {

// A rectangle in ImGui's display coordinates, as ImDrawCmd::ClipRect: min x, min y, max x, max y.
using UiRect = ImVec4;

inline bool is_none(const UiRect& r) { return r.x > r.z || r.y > r.w; }     // no damage at all
inline bool is_empty(const UiRect& r) { return r.x >= r.z || r.y >= r.w; }  // no area (a point is empty, not none)
inline UiRect unite(const UiRect& a, const UiRect& b) {
  return {std::min(a.x, b.x), std::min(a.y, b.y), std::max(a.z, b.z), std::max(a.w, b.w)};
}
inline UiRect intersect(const UiRect& a, const UiRect& b) {
  return {std::max(a.x, b.x), std::max(a.y, b.y), std::min(a.z, b.z), std::min(a.w, b.w)};
}
inline bool overlaps(const UiRect& a, const UiRect& b) { return !is_empty(intersect(a, b)); }

struct UiLayer {
  bool enabled = false;
  std::vector<UiRect> areas;                       // where the cached windows are
  std::vector<std::unique_ptr<ImDrawList>> shown;  // copies of what the back buffer last got, in draw order
  std::vector<UiRect> shown_bounds;                // where each draws
  std::vector<ImDrawList*> cached, live;           // this frame's lists, by where they go
  std::vector<UiRect> cached_bounds;
  std::vector<UiRect> damage;  // drawn again this frame (whole pixels)
  std::vector<UiRect> live_bounds, previous_live_bounds;
  std::vector<ImDrawList*> drawn;                  // scratch: the shown lists a damaged rectangle touches
  std::vector<ImVec4> saved_clips;                 // scratch: their clip rects while it is drawn
  double redrawn_pixels = 0.0, area_pixels = 0.0;  // totals over all updates, for the benchmark
};

UiLayer create_ui_layer(bool enabled);

// Sorts this frame's lists into cached (inside one of `areas`) and live, and finds the damage:
// where the cached lists differ from the shown copies (which it then updates), and what the live
// lists cover of the areas now or covered a frame ago. `redraw_all` damages the whole areas (a
// first frame, a resize). Disabled, every list is live and nothing is damaged. No OpenGL.
void find_ui_damage(UiLayer& layer, const ImDrawData& data, const UiRect* areas, int area_count, bool redraw_all);
// find_ui_damage, then the damaged rectangles drawn into the bound framebuffer, each cleared to
// `clear_colour` first. Call after ImGui::Render().
void update_ui_layer(UiLayer& layer, const ImDrawData& data, const UiRect* areas, int area_count,
                     const ImVec4& clear_colour, bool redraw_all);
// Draws the lists that are not cached (all of them when the layer is disabled).
void draw_ui_layer(UiLayer& layer, const ImDrawData& data);

// Clears `rect` (display coordinates of the frame `data` describes) to `colour` with a scissored
// clear, nothing if it is empty; the clear colour and the scissor test are left as they were (it
// also runs inside ImGui's rendering, as a draw callback: engine/plot.h's fill_background).
void clear_ui_rect(const ImDrawData& data, const UiRect& rect, const ImVec4& colour);

// The part of a list that differs between two frames: the bounds of the vertices of either that are
// not in their common prefix or suffix (so text that grows damages itself, not what follows it).
// None (min > max) when the vertices are equal; a single differing vertex gives a point. Exposed for tests.
UiRect vertex_damage(const ImDrawVert* before, int before_count, const ImDrawVert* after, int after_count);

}  // namespace engine
