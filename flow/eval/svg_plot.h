// svg_plot.h — a tiny line-plot writer for the report's figures (SVG 1.1, no dependencies).
//
// One set of axes with "nice" ticks, any number of polylines (a NaN y breaks a line), optional
// point markers per series (the v_tol^95 points of Fig. 3), and a legend. Enough for Fig. 3 and the
// bone-RMSE-over-time plot; not a plotting library.
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace flow {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;                      // the same length; NaN y leaves a gap
  std::string color = "#1f77b4";                 // any SVG colour
  std::string dash;                              // SVG stroke-dasharray ("" = solid, "6,3" ...)
  double width = 1.8;                            // stroke width, px
  std::vector<std::pair<double, double>> marks;  // (x, y) points drawn as circles
};

struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
  int width = 760, height = 460;  // px, legend included
};

std::string render_svg(const LinePlot& plot);
void write_svg(const std::string& path, const LinePlot& plot);  // atomic

// A distinct colour per index (the matplotlib "tab10" cycle).
const char* plot_color(int index);

}  // namespace flow
