// plot.h — small live plots drawn with ImGui's draw lists (ImPlot is not packaged on Debian).
//
//   PlotFrame f = begin_plot("heel speed", {w, 140}, {t0, t1}, {0, 3}, "s", "m/s");
//   plot_line(f, xs, ys, n, color);  plot_hline(f, v_tol, color, "v_tol");  plot_point(f, x, y, ...);
//   end_plot(f);
// A frame maps data to pixels, draws the background, grid, tick labels and title, and clips what
// is drawn inside it. gait_bars draws rows of intervals (foot contacts) against the same x axis.
#pragma once
#include <imgui.h>

#include <string>
#include <vector>

namespace engine {

struct PlotRange {
  float min = 0.0f, max = 1.0f;
};

struct PlotFrame {
  ImDrawList* draw = nullptr;
  ImVec2 inner_min, inner_max;  // the data area in screen pixels
  PlotRange x, y;
  ImVec2 legend_cursor;  // where the next legend entry goes
  ImVec2 to_screen(float px, float py) const;
};

PlotFrame begin_plot(const char* title, ImVec2 size, PlotRange x, PlotRange y, const char* x_unit = "",
                     const char* y_unit = "");
void end_plot(PlotFrame& frame);

void plot_line(const PlotFrame& frame, const float* xs, const float* ys, int count, ImU32 color,
               float thickness = 2.0f);  // whole pixels: ImGui's textured lines, 2 triangles a segment, not 6
void plot_hline(const PlotFrame& frame, float y, ImU32 color, const char* label = nullptr);
void plot_vline(const PlotFrame& frame, float x, ImU32 color, const char* label = nullptr);
void plot_point(const PlotFrame& frame, float x, float y, ImU32 color, const char* label = nullptr);
void plot_legend(PlotFrame& frame, const char* label, ImU32 color);  // top-right, stacked

// Rows of [begin, end) intervals on x (e.g. when each heel is in contact), one row per label.
struct GaitRow {
  std::string label;
  std::vector<PlotRange> intervals;
  ImU32 color;
};
void gait_bars(const char* title, ImVec2 size, PlotRange x, const std::vector<GaitRow>& rows);

// An opaque rectangle behind what is drawn next, as a scissored clear when the draw data is rendered
// (OpenGL 3 backend): under a software rasterizer a clear costs a fraction of a textured, blended
// ImGui rectangle, and plot backgrounds are a third of the plots' pixels.
void fill_background(ImDrawList* draw, ImVec2 min, ImVec2 max, ImU32 color);

// A range that fits the values (with a 10% margin), never narrower than min_span.
PlotRange fit_range(const float* values, int count, float min_span, bool include_zero = true);

}  // namespace engine
