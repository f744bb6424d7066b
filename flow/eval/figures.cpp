// figures.cpp — the report's figures (report.h: write_figures): Fig. 3 (a), (b) over the whole sweep,
// and bone RMSE over time.
// Colour per model (GT black), dash per missing-marker configuration.
#include "flow/eval/report.h"
#include "flow/eval/svg_plot.h"

#include <algorithm>
#include <cmath>

namespace flow {
namespace {

const char* dash_of(int config) {  // 0 = complete: solid
  static const char* dashes[] = {"7,3", "2,2", "9,3,2,3", "1,3", "12,4", "4,4"};
  return config <= 0 ? "" : dashes[(config - 1) % 6];
}

const Row* generation_row(const Evaluation& eval, int model, int config) {
  for (const Row& row : eval.rows)
    if (row.spec.task == Task::Generation && row.spec.model == model && row.spec.config == config) return &row;
  return nullptr;
}

// A row's mean footstep curve with its v_tol^95 point (mean over seeds) marked on it.
PlotSeries footstep_series(const Evaluation& eval, const Row& row, const std::string& label, const std::string& color,
                           const std::string& dash) {
  PlotSeries s;
  s.label = label;
  s.color = color;
  s.dash = dash;
  s.x = eval.vtol;
  s.y = row.summary.curve;
  const double vtol95 = row.summary.vtol95.mean;
  if (!s.x.empty() && std::isfinite(vtol95)) {
    const auto nearest = std::min_element(
        s.x.begin(), s.x.end(), [&](double a, double b) { return std::abs(a - vtol95) < std::abs(b - vtol95); });
    s.marks.push_back({vtol95, s.y[size_t(nearest - s.x.begin())]});
  }
  return s;
}

LinePlot footstep_plot(const Evaluation& eval, bool complete) {
  LinePlot plot;
  plot.title = complete ? "Fig. 3 (a): footsteps, complete past input" : "Fig. 3 (b): footsteps, incomplete past input";
  plot.x_label = "heel speed tolerance v_tol (m/s)";
  plot.y_label = "footsteps, summed over " + std::to_string(eval.clips.size()) + " clips";
  for (const Row& row : eval.rows)
    if (row.spec.task == Task::GroundTruth) {
      plot.series.push_back(footstep_series(eval, row, "GT", "#000000", ""));
      if (complete) {  // the paper's literal count (no filter), for comparison
        PlotSeries literal;
        literal.label = "GT, literal (no filter)";
        literal.color = "#888888";
        literal.dash = "3,3";
        literal.x = eval.vtol;
        literal.y = row.summary.curve_literal;
        plot.series.push_back(std::move(literal));
      }
    }
  for (int m = 0; m < int(eval.models.size()); ++m)
    for (int c = complete ? 0 : 1; c < (complete ? 1 : int(eval.configs.size())); ++c)
      if (const Row* row = generation_row(eval, m, c))
        plot.series.push_back(footstep_series(
            eval, *row, eval.models[size_t(m)].name + (complete ? "" : ", " + eval.configs[size_t(c)].name),
            plot_color(m), complete ? "" : dash_of(c)));
  if (!complete) plot.height = std::max(plot.height, 60 + 17 * int(plot.series.size()));
  return plot;
}

LinePlot bone_time_plot(const Evaluation& eval) {
  LinePlot plot;
  plot.title = "Bone-length RMSE over generated time, incomplete past input";
  plot.x_label = "time since the seed (s)";
  plot.y_label = "bone-length RMSE (mm)";
  for (int m = 0; m < int(eval.models.size()); ++m)
    for (int c = 1; c < int(eval.configs.size()); ++c)
      if (const Row* row = generation_row(eval, m, c)) {
        PlotSeries s;
        s.label = eval.models[size_t(m)].name + ", " + eval.configs[size_t(c)].name;
        s.color = plot_color(m);
        s.dash = dash_of(c);
        for (size_t t = 0; t < row->summary.bone_rmse_over_time.size(); ++t) {
          s.x.push_back(double(t + 1) / eval.fps);
          s.y.push_back(1000 * row->summary.bone_rmse_over_time[t]);
        }
        plot.series.push_back(std::move(s));
      }
  plot.height = std::max(plot.height, 60 + 17 * int(plot.series.size()));
  return plot;
}

}  // namespace

void write_figures(const std::string& dir, const Evaluation& eval) {
  write_svg(dir + "/fig3a_footsteps_complete.svg", footstep_plot(eval, true));
  write_svg(dir + "/fig3b_footsteps_incomplete.svg", footstep_plot(eval, false));
  write_svg(dir + "/fig_bone_rmse_over_time.svg", bone_time_plot(eval));
}

}  // namespace flow
