#include "engine/plot.h"

#include "engine/ui_layer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace engine {
namespace {

constexpr float kLeftMargin = 38.0f, kBottomMargin = 16.0f, kTopMargin = 18.0f, kRightMargin = 6.0f;
const ImU32 kBackground = IM_COL32(20, 22, 26, 255);
const ImU32 kGrid = IM_COL32(255, 255, 255, 18);
const ImU32 kAxisText = IM_COL32(150, 155, 165, 255);
const ImU32 kTitleText = IM_COL32(225, 228, 235, 255);

// 1, 2 or 5 times a power of ten, giving about `target` intervals over span.
float nice_step(float span, int target) {
  const float raw = span / static_cast<float>(std::max(target, 1));
  const float power = std::pow(10.0f, std::floor(std::log10(raw)));
  const float m = raw / power;
  return power * (m < 1.5f ? 1.0f : m < 3.5f ? 2.0f : m < 7.5f ? 5.0f : 10.0f);
}

void draw_ticks(const PlotFrame& f, bool vertical_axis) {
  const PlotRange r = vertical_axis ? f.y : f.x;
  const float span = r.max - r.min;
  if (!(span > 0.0f)) return;
  const float step = nice_step(span, vertical_axis ? 3 : 5);
  char text[32];
  for (float v = std::ceil(r.min / step) * step; v <= r.max + 1e-6f * span; v += step) {
    std::snprintf(text, sizeof text, "%g", std::fabs(v) < 1e-6f * span ? 0.0f : v);
    if (vertical_axis) {
      const float py = f.to_screen(0, v).y;
      f.draw->AddLine({f.inner_min.x, py}, {f.inner_max.x, py}, kGrid);
      const ImVec2 ts = ImGui::CalcTextSize(text);
      f.draw->AddText({f.inner_min.x - ts.x - 4.0f, py - ts.y * 0.5f}, kAxisText, text);
    } else {
      const float px = f.to_screen(v, 0).x;
      f.draw->AddLine({px, f.inner_min.y}, {px, f.inner_max.y}, kGrid);
      const ImVec2 ts = ImGui::CalcTextSize(text);
      f.draw->AddText({px - ts.x * 0.5f, f.inner_max.y + 1.0f}, kAxisText, text);
    }
  }
}

// Runs while ImGui's draw data is rendered: clears the command's clip rectangle to the colour packed
// into its user data.
void clear_clip_rect(const ImDrawList*, const ImDrawCmd* cmd) {
  const ImVec4 colour = ImGui::ColorConvertU32ToFloat4(ImU32(reinterpret_cast<uintptr_t>(cmd->UserCallbackData)));
  clear_ui_rect(*ImGui::GetDrawData(), cmd->ClipRect, colour);
}

}  // namespace

void fill_background(ImDrawList* draw, ImVec2 min, ImVec2 max, ImU32 color) {
  draw->PushClipRect(min, max, true);
  draw->AddCallback(clear_clip_rect, reinterpret_cast<void*>(uintptr_t(color)));
  draw->PopClipRect();
}

ImVec2 PlotFrame::to_screen(float px, float py) const {
  const float u = (px - x.min) / (x.max - x.min), v = (py - y.min) / (y.max - y.min);
  return {inner_min.x + u * (inner_max.x - inner_min.x), inner_max.y - v * (inner_max.y - inner_min.y)};
}

PlotFrame begin_plot(const char* title, ImVec2 size, PlotRange x, PlotRange y, const char* x_unit, const char* y_unit) {
  PlotFrame f;
  f.draw = ImGui::GetWindowDrawList();
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  if (size.x <= 0.0f) size.x = ImGui::GetContentRegionAvail().x;
  ImGui::Dummy(size);
  const float font = ImGui::GetFontSize();
  f.inner_min = {origin.x + kLeftMargin, origin.y + kTopMargin + font * 0.2f};
  f.inner_max = {origin.x + size.x - kRightMargin, origin.y + size.y - kBottomMargin};
  f.x = x.max > x.min ? x : PlotRange{x.min, x.min + 1.0f};
  f.y = y.max > y.min ? y : PlotRange{y.min, y.min + 1.0f};
  fill_background(f.draw, origin, {origin.x + size.x, origin.y + size.y}, kBackground);
  f.draw->AddText({origin.x + 6.0f, origin.y + 2.0f}, kTitleText, title);
  if (y_unit && *y_unit) {
    const float tw = ImGui::CalcTextSize(title).x;
    f.draw->AddText({origin.x + 12.0f + tw, origin.y + 2.0f}, kAxisText, y_unit);
  }
  draw_ticks(f, true);
  draw_ticks(f, false);
  if (x_unit && *x_unit)
    f.draw->AddText({f.inner_max.x - ImGui::CalcTextSize(x_unit).x, f.inner_min.y - font - 1.0f}, kAxisText, x_unit);
  f.draw->AddRect(f.inner_min, f.inner_max, IM_COL32(255, 255, 255, 30));
  f.draw->PushClipRect(f.inner_min, f.inner_max, true);
  f.legend_cursor = {f.inner_max.x - 6.0f, f.inner_min.y + 3.0f};
  return f;
}

void end_plot(PlotFrame& frame) {
  frame.draw->PopClipRect();
  frame.draw = nullptr;
}

void plot_line(const PlotFrame& f, const float* xs, const float* ys, int count, ImU32 color, float thickness) {
  constexpr int kBatch = 256;  // AddPolyline takes a contiguous array; NaNs split the line
  ImVec2 points[kBatch];
  int n = 0;
  auto flush = [&] {
    if (n > 1) f.draw->AddPolyline(points, n, color, 0, thickness);
    n = 0;
  };
  for (int i = 0; i < count; ++i) {
    if (!std::isfinite(ys[i]) || !std::isfinite(xs[i])) {
      flush();
      continue;
    }
    const float span = f.y.max - f.y.min;  // far outside the frame is clipped; clamping keeps it finite
    points[n++] = f.to_screen(xs[i], std::clamp(ys[i], f.y.min - span, f.y.max + span));
    if (n == kBatch) {
      const ImVec2 last = points[n - 1];
      flush();
      points[n++] = last;
    }
  }
  flush();
}

void plot_hline(const PlotFrame& f, float y, ImU32 color, const char* label) {
  const float py = f.to_screen(0, y).y;
  for (float px = f.inner_min.x; px < f.inner_max.x; px += 8.0f)  // dashed
    f.draw->AddLine({px, py}, {std::min(px + 4.0f, f.inner_max.x), py}, color, 1.2f);
  if (label) f.draw->AddText({f.inner_min.x + 4.0f, py - ImGui::GetFontSize() - 1.0f}, color, label);
}

void plot_vline(const PlotFrame& f, float x, ImU32 color, const char* label) {
  const float px = f.to_screen(x, 0).x;
  f.draw->AddLine({px, f.inner_min.y}, {px, f.inner_max.y}, color, 1.2f);
  if (label) f.draw->AddText({px + 3.0f, f.inner_min.y + 2.0f}, color, label);
}

void plot_point(const PlotFrame& f, float x, float y, ImU32 color, const char* label) {
  const ImVec2 p = f.to_screen(x, y);
  f.draw->AddCircleFilled(p, 4.0f, color);
  f.draw->AddCircle(p, 6.0f, IM_COL32(255, 255, 255, 160), 0, 1.2f);
  if (label) f.draw->AddText({p.x + 8.0f, p.y - ImGui::GetFontSize()}, color, label);
}

void plot_legend(PlotFrame& f, const char* label, ImU32 color) {
  const ImVec2 ts = ImGui::CalcTextSize(label);
  const ImVec2 at{f.legend_cursor.x - ts.x, f.legend_cursor.y};
  f.draw->AddRectFilled({at.x - 14.0f, at.y + ts.y * 0.5f - 1.5f}, {at.x - 4.0f, at.y + ts.y * 0.5f + 1.5f}, color);
  f.draw->AddText(at, kTitleText, label);
  f.legend_cursor.y += ts.y + 1.0f;
}

void gait_bars(const char* title, ImVec2 size, PlotRange x, const std::vector<GaitRow>& rows) {
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  if (size.x <= 0.0f) size.x = ImGui::GetContentRegionAvail().x;
  ImGui::Dummy(size);
  fill_background(draw, origin, {origin.x + size.x, origin.y + size.y}, kBackground);
  draw->AddText({origin.x + 6.0f, origin.y + 2.0f}, kTitleText, title);
  const float top = origin.y + kTopMargin + 2.0f, left = origin.x + kLeftMargin;
  const float right = origin.x + size.x - kRightMargin;
  const float row_height = rows.empty() ? 0.0f : (origin.y + size.y - 4.0f - top) / static_cast<float>(rows.size());
  const float span = x.max - x.min > 0.0f ? x.max - x.min : 1.0f;
  draw->PushClipRect({left, top}, {right, origin.y + size.y}, true);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const float y0 = top + row_height * static_cast<float>(r) + 2.0f, y1 = y0 + row_height - 4.0f;
    draw->AddRectFilled({left, y0}, {right, y1}, IM_COL32(255, 255, 255, 10), 2.0f);
    for (const PlotRange& i : rows[r].intervals) {
      const float a = left + (i.min - x.min) / span * (right - left);
      const float b = left + (i.max - x.min) / span * (right - left);
      draw->AddRectFilled({a, y0}, {std::max(b, a + 1.0f), y1}, rows[r].color, 2.0f);
    }
  }
  draw->PopClipRect();
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const float y0 = top + row_height * static_cast<float>(r) + row_height * 0.5f - ImGui::GetFontSize() * 0.5f;
    draw->AddText({origin.x + 6.0f, y0}, kAxisText, rows[r].label.c_str());
  }
}

PlotRange fit_range(const float* values, int count, float min_span, bool include_zero) {
  float lo = include_zero ? 0.0f : 1e30f, hi = include_zero ? 0.0f : -1e30f;
  for (int i = 0; i < count; ++i)
    if (std::isfinite(values[i])) lo = std::min(lo, values[i]), hi = std::max(hi, values[i]);
  if (lo > hi) return {0.0f, min_span};
  const float margin = 0.1f * (hi - lo);
  lo -= include_zero && lo == 0.0f ? 0.0f : margin;
  hi += margin;
  if (hi - lo < min_span) hi = lo + min_span;
  return {lo, hi};
}

}  // namespace engine
