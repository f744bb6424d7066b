// ui_damage.cpp — where a frame's ImGui draw lists differ from the last ones drawn (engine/ui_layer.h).
//
// Contents: rectangles · damage between two frames of a list · a frame's damage
#include "engine/ui_layer.h"

#include <cmath>
#include <cstring>

namespace engine {
namespace {

// ---------------------------------------------------------------- rectangles
const UiRect kEmpty{1e30f, 1e30f, -1e30f, -1e30f};  // nothing: min > max

bool contains(const UiRect& outer, const UiRect& inner) {
  return inner.x >= outer.x && inner.y >= outer.y && inner.z <= outer.z && inner.w <= outer.w;
}
double area(const UiRect& r) { return is_empty(r) ? 0.0 : double(r.z - r.x) * double(r.w - r.y); }

// Whole pixels covering r (a triangle touches only pixels inside its vertices' bounds), within `clip`.
UiRect snap(const UiRect& r, const UiRect& clip) {
  const UiRect pixels{std::floor(r.x) - 1.0f, std::floor(r.y) - 1.0f, std::ceil(r.z) + 1.0f, std::ceil(r.w) + 1.0f};
  return intersect(pixels, clip);
}

// Where a list draws: for each command, the bounds of the vertices it uses within its clip rect (a
// window's first command often clips to the whole display), or the clip rect of a callback (a
// scissored clear, engine/plot.h). Empty if it draws nothing.
UiRect list_bounds(const ImDrawList& list) {
  UiRect bounds = kEmpty;
  for (const ImDrawCmd& cmd : list.CmdBuffer) {
    if (cmd.UserCallback) {
      bounds = unite(bounds, cmd.ClipRect);
      continue;
    }
    UiRect used = kEmpty;
    const ImDrawIdx* index = list.IdxBuffer.Data + cmd.IdxOffset;
    const ImDrawVert* vertices = list.VtxBuffer.Data + cmd.VtxOffset;
    for (unsigned i = 0; i < cmd.ElemCount; ++i) {
      const ImVec2 p = vertices[index[i]].pos;
      used = unite(used, {p.x, p.y, p.x, p.y});
    }
    if (cmd.ElemCount > 0) bounds = unite(bounds, intersect(used, cmd.ClipRect));
  }
  return bounds;
}

// ---------------------------------------------------------------- damage between two frames of a list
bool same_vertex(const ImDrawVert& a, const ImDrawVert& b) { return std::memcmp(&a, &b, sizeof(ImDrawVert)) == 0; }

UiRect vertex_bounds(const ImDrawVert* v, int begin, int end) {
  UiRect r = kEmpty;
  for (int i = begin; i < end; ++i) r = unite(r, {v[i].pos.x, v[i].pos.y, v[i].pos.x, v[i].pos.y});
  return r;
}

// The commands draw the same way if their textures, clips and callbacks match one for one; how
// many indices each takes may differ (that is what the vertices show).
bool same_commands(const ImDrawList& a, const ImDrawList& b) {
  if (a.CmdBuffer.Size != b.CmdBuffer.Size) return false;
  for (int i = 0; i < a.CmdBuffer.Size; ++i) {
    const ImDrawCmd &x = a.CmdBuffer[i], &y = b.CmdBuffer[i];
    if (std::memcmp(&x.ClipRect, &y.ClipRect, sizeof(ImVec4)) != 0 || x.TextureId != y.TextureId ||
        x.UserCallback != y.UserCallback || x.UserCallbackData != y.UserCallbackData)
      return false;
  }
  return true;
}

template <class T>
bool same_buffer(const ImVector<T>& a, const ImVector<T>& b) {
  return a.Size == b.Size && (a.Size == 0 || std::memcmp(a.Data, b.Data, sizeof(T) * size_t(a.Size)) == 0);
}

// `bounds`: where either draws (list_bounds of both).
UiRect list_damage(const ImDrawList& before, const ImDrawList& after, const UiRect& bounds) {
  if (same_buffer(before.VtxBuffer, after.VtxBuffer)) {
    if (same_buffer(before.IdxBuffer, after.IdxBuffer) && same_buffer(before.CmdBuffer, after.CmdBuffer)) return kEmpty;
    return bounds;  // the same vertices drawn otherwise: rare, take it all
  }
  if (!same_commands(before, after)) return bounds;
  return vertex_damage(before.VtxBuffer.Data, before.VtxBuffer.Size, after.VtxBuffer.Data, after.VtxBuffer.Size);
}

void copy_list(ImDrawList& to, const ImDrawList& from) {
  to.CmdBuffer = from.CmdBuffer;
  to.IdxBuffer = from.IdxBuffer;
  to.VtxBuffer = from.VtxBuffer;
  to._OwnerName = from._OwnerName;
}

// Joins overlapping rectangles until none overlap (a frame has a handful).
void merge(std::vector<UiRect>& rects) {
  for (bool merged = true; merged;) {
    merged = false;
    for (std::size_t i = 0; i < rects.size() && !merged; ++i)
      for (std::size_t j = i + 1; j < rects.size() && !merged; ++j)
        if (overlaps(rects[i], rects[j])) {
          rects[i] = unite(rects[i], rects[j]);
          rects.erase(rects.begin() + std::ptrdiff_t(j));
          merged = true;
        }
  }
}

}  // namespace

UiRect vertex_damage(const ImDrawVert* before, int before_count, const ImDrawVert* after, int after_count) {
  int prefix = 0;
  while (prefix < before_count && prefix < after_count && same_vertex(before[prefix], after[prefix])) ++prefix;
  int suffix = 0;
  while (suffix < before_count - prefix && suffix < after_count - prefix &&
         same_vertex(before[before_count - 1 - suffix], after[after_count - 1 - suffix]))
    ++suffix;
  return unite(vertex_bounds(before, prefix, before_count - suffix),
               vertex_bounds(after, prefix, after_count - suffix));
}

UiLayer create_ui_layer(bool enabled) {
  UiLayer layer;
  layer.enabled = enabled;
  return layer;
}

// ---------------------------------------------------------------- a frame's damage
void find_ui_damage(UiLayer& layer, const ImDrawData& data, const UiRect* areas, int area_count, bool redraw_all) {
  layer.cached.clear(), layer.cached_bounds.clear(), layer.live.clear(), layer.damage.clear();
  std::swap(layer.live_bounds, layer.previous_live_bounds);
  layer.live_bounds.clear();
  const std::vector<UiRect> new_areas(areas, areas + area_count);
  const UiRect screen{data.DisplayPos.x, data.DisplayPos.y, data.DisplayPos.x + data.DisplaySize.x,
                      data.DisplayPos.y + data.DisplaySize.y};
  for (int i = 0; i < data.CmdListsCount; ++i) {
    ImDrawList* list = data.CmdLists[i];
    const UiRect bounds = list_bounds(*list);
    if (is_empty(bounds)) continue;
    const bool inside = layer.enabled && std::any_of(new_areas.begin(), new_areas.end(),
                                                     [&](const UiRect& a) { return contains(a, bounds); });
    if (inside)
      layer.cached.push_back(list), layer.cached_bounds.push_back(bounds);
    else
      layer.live.push_back(list), layer.live_bounds.push_back(snap(bounds, screen));
  }
  if (!layer.enabled) return;

  // The same windows in the same order: damage where each changed. Anything else: everything.
  bool same_windows =
      !redraw_all && layer.areas.size() == new_areas.size() && layer.shown.size() == layer.cached.size();
  for (std::size_t i = 0; same_windows && i < new_areas.size(); ++i)
    same_windows = std::memcmp(&layer.areas[i], &new_areas[i], sizeof(UiRect)) == 0;
  for (std::size_t i = 0; same_windows && i < layer.cached.size(); ++i)
    same_windows = layer.shown[i]->_OwnerName == layer.cached[i]->_OwnerName;
  if (same_windows) {
    for (std::size_t i = 0; i < layer.cached.size(); ++i) {
      const UiRect either = unite(layer.shown_bounds[i], layer.cached_bounds[i]);
      const UiRect d = list_damage(*layer.shown[i], *layer.cached[i], either);
      if (is_none(d)) continue;
      layer.damage.push_back(snap(d, screen));
      copy_list(*layer.shown[i], *layer.cached[i]);
      layer.shown_bounds[i] = layer.cached_bounds[i];
    }
    // What a popup or tooltip covers now, or covered in the last frame, is drawn again under it.
    for (const auto* bounds : {&layer.live_bounds, &layer.previous_live_bounds})
      for (const UiRect& b : *bounds)
        for (const UiRect& a : layer.areas)
          if (overlaps(a, b)) layer.damage.push_back(intersect(a, b));
  } else {
    layer.areas = new_areas;
    layer.damage = new_areas;
    layer.shown.clear();
    layer.shown_bounds = layer.cached_bounds;
    for (ImDrawList* list : layer.cached) {
      layer.shown.push_back(std::make_unique<ImDrawList>(ImGui::GetDrawListSharedData()));
      copy_list(*layer.shown.back(), *list);
    }
  }
  for (const UiRect& a : layer.areas) layer.area_pixels += area(a);
  layer.damage.erase(std::remove_if(layer.damage.begin(), layer.damage.end(), is_empty), layer.damage.end());
  merge(layer.damage);

  for (const UiRect& d : layer.damage) layer.redrawn_pixels += area(d);
}

}  // namespace engine
