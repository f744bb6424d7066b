// svg_plot.cpp — the line-plot writer (see svg_plot.h).
#include "flow/eval/svg_plot.h"

#include "flow/io/atomic_write.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace flow {
namespace {

constexpr double kLeft = 72, kTop = 40, kBottom = 56, kLegendWidth = 210;

std::string escape_xml(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string number(double v) {  // short and locale-free
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buffer;
}

// Tick spacing 1, 2 or 5 x 10^k giving about `target` intervals over `range`.
double nice_step(double range, int target) {
  const double raw = range / target, magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double fraction = raw / magnitude;
  return (fraction < 1.5 ? 1 : fraction < 3.5 ? 2 : fraction < 7.5 ? 5 : 10) * magnitude;
}

struct Axis {
  double lo = 0, hi = 1, step = 0.2;
};

Axis make_axis(double lo, double hi) {
  if (!(lo <= hi)) lo = 0, hi = 1;  // no finite data
  if (hi - lo < 1e-12) lo -= 0.5, hi += 0.5;
  Axis axis;
  axis.step = nice_step(hi - lo, 5);
  axis.lo = std::floor(lo / axis.step + 1e-9) * axis.step;
  axis.hi = std::ceil(hi / axis.step - 1e-9) * axis.step;
  return axis;
}

}  // namespace

const char* plot_color(int index) {
  static const char* colors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                 "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return colors[((index % 10) + 10) % 10];
}

std::string render_svg(const LinePlot& plot) {
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, y_lo = x_lo, y_hi = -x_lo;
  for (const PlotSeries& s : plot.series) {
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x_lo = std::min(x_lo, s.x[i]);
      x_hi = std::max(x_hi, s.x[i]);
      y_lo = std::min(y_lo, s.y[i]);
      y_hi = std::max(y_hi, s.y[i]);
    }
  }
  if (y_lo > 0 && y_lo <= y_hi) y_lo = 0;  // counts and errors read best from zero
  const Axis ax = make_axis(x_lo, x_hi), ay = make_axis(y_lo, y_hi);
  const double right = plot.width - kLegendWidth, bottom = plot.height - kBottom;
  const auto px = [&](double x) { return kLeft + (x - ax.lo) / (ax.hi - ax.lo) * (right - kLeft); };
  const auto py = [&](double y) { return bottom - (y - ay.lo) / (ay.hi - ay.lo) * (bottom - kTop); };

  std::ostringstream svg;
  svg << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << plot.width << "\" height=\""
      << plot.height << "\" viewBox=\"0 0 " << plot.width << ' ' << plot.height
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"" << number((kLeft + right) / 2) << "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">"
      << escape_xml(plot.title) << "</text>\n";

  // Grid, ticks and labels.
  svg << "<g stroke=\"#e3e3e3\" stroke-width=\"1\">\n";
  for (double x = ax.lo; x <= ax.hi + ax.step * 1e-6; x += ax.step)
    svg << "<line x1=\"" << number(px(x)) << "\" y1=\"" << kTop << "\" x2=\"" << number(px(x)) << "\" y2=\"" << bottom
        << "\"/>\n";
  for (double y = ay.lo; y <= ay.hi + ay.step * 1e-6; y += ay.step)
    svg << "<line x1=\"" << kLeft << "\" y1=\"" << number(py(y)) << "\" x2=\"" << right << "\" y2=\"" << number(py(y))
        << "\"/>\n";
  svg << "</g>\n<g fill=\"#333\">\n";
  for (double x = ax.lo; x <= ax.hi + ax.step * 1e-6; x += ax.step)
    svg << "<text x=\"" << number(px(x)) << "\" y=\"" << bottom + 16 << "\" text-anchor=\"middle\">" << number(x)
        << "</text>\n";
  for (double y = ay.lo; y <= ay.hi + ay.step * 1e-6; y += ay.step)
    svg << "<text x=\"" << kLeft - 6 << "\" y=\"" << number(py(y) + 4) << "\" text-anchor=\"end\">" << number(y)
        << "</text>\n";
  svg << "<text x=\"" << number((kLeft + right) / 2) << "\" y=\"" << plot.height - 14 << "\" text-anchor=\"middle\">"
      << escape_xml(plot.x_label) << "</text>\n"
      << "<text transform=\"translate(18," << number((kTop + bottom) / 2) << ") rotate(-90)\" text-anchor=\"middle\">"
      << escape_xml(plot.y_label) << "</text>\n</g>\n"
      << "<rect x=\"" << kLeft << "\" y=\"" << kTop << "\" width=\"" << right - kLeft << "\" height=\"" << bottom - kTop
      << "\" fill=\"none\" stroke=\"#333\"/>\n";

  // Series: one polyline per unbroken run, then the marks.
  for (const PlotSeries& s : plot.series) {
    const std::string style = "fill=\"none\" stroke=\"" + s.color + "\" stroke-width=\"" + number(s.width) + "\"" +
                              (s.dash.empty() ? "" : " stroke-dasharray=\"" + s.dash + "\"");
    std::string points;
    const auto flush = [&] {
      if (!points.empty()) svg << "<polyline " << style << " points=\"" << points << "\"/>\n";
      points.clear();
    };
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        flush();
        continue;
      }
      points += (points.empty() ? "" : " ") + number(px(s.x[i])) + "," + number(py(s.y[i]));
    }
    flush();
    for (const auto& [x, y] : s.marks)
      if (std::isfinite(x) && std::isfinite(y))
        svg << "<circle cx=\"" << number(px(x)) << "\" cy=\"" << number(py(y)) << "\" r=\"4\" fill=\"" << s.color
            << "\" stroke=\"black\" stroke-width=\"0.8\"/>\n";
  }

  // Legend, one line per series.
  const double legend_x = right + 14;
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const PlotSeries& s = plot.series[i];
    const double y = kTop + 8 + 17.0 * double(i);
    svg << "<line x1=\"" << legend_x << "\" y1=\"" << y << "\" x2=\"" << legend_x + 26 << "\" y2=\"" << y
        << "\" stroke=\"" << s.color << "\" stroke-width=\"" << number(s.width) << "\""
        << (s.dash.empty() ? "" : " stroke-dasharray=\"" + s.dash + "\"") << "/>\n"
        << "<text x=\"" << legend_x + 32 << "\" y=\"" << y + 4 << "\">" << escape_xml(s.label) << "</text>\n";
  }
  svg << "</svg>\n";
  return svg.str();
}

void write_svg(const std::string& path, const LinePlot& plot) {
  const std::string text = render_svg(plot);
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace flow
