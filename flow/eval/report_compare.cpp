// report_compare.cpp — report.md's sections that set two runs side by side (report.h): generation at
// another temperature, and with the feet locked live.
#include "flow/eval/report.h"
#include "flow/eval/report_format.h"

#include <cmath>
#include <initializer_list>
#include <sstream>

namespace flow {
using namespace report_format;
namespace {

// The generation rows of two runs of the same models, clips and seeds, a column pair per measure.
struct PairedColumn {
  const char* title;
  Spread RowSummary::*field;
  int decimals;
  double scale;
};

std::string paired_table(const Evaluation& x, const Evaluation& y, const std::string& a, const std::string& b,
                         std::initializer_list<PairedColumn> columns) {
  std::ostringstream md;
  md << "| input | model |";
  for (const PairedColumn& c : columns) md << " " << c.title << " " << a << " | " << c.title << " " << b << " |";
  md << "\n|---|---|";
  for (size_t i = 0; i < columns.size(); ++i) md << "--:|--:|";
  md << "\n";
  const auto cell = [](const Row* r, const PairedColumn& c) {
    return r && std::isfinite((r->summary.*c.field).mean) ? fixed((r->summary.*c.field).mean * c.scale, c.decimals)
                                                          : std::string("—");
  };
  for (int c = 0; c < int(x.configs.size()); ++c)
    for (int m = 0; m < int(x.models.size()); ++m) {
      const Row* rx = find_row(x, Task::Generation, m, c);
      const Row* ry = find_row(y, Task::Generation, m, c);
      md << "| " << (m == 0 ? x.configs[size_t(c)].name : "") << " | " << x.models[size_t(m)].name << " |";
      for (const PairedColumn& col : columns) md << " " << cell(rx, col) << " | " << cell(ry, col) << " |";
      md << "\n";
    }
  return md.str() + "\n";
}

}  // namespace

std::string temperature_markdown(const Evaluation& eval, const Evaluation& other) {
  const std::string a = "τ " + fixed(eval.options.temperature, 1), b = "τ " + fixed(other.options.temperature, 1);
  return "## Temperature — generation at " + a + " (this report) and " + b + "\n\n" +
         "The same clips, seeds and rows, generation only (" + fixed(other.run_seconds, 1) +
         " s). Mean over seeds.\n\n" +
         paired_table(eval, other, a, b,
                      {{"f_est", &RowSummary::f_est, 1, 1},
                       {"skate × GT", &RowSummary::skate_ratio, 1, 1},
                       {"bone RMSE (mm)", &RowSummary::bone_rmse, 2, 1000},
                       {"diverged", &RowSummary::diverged, 1, 1}});
}

std::string locked_markdown(const Evaluation& raw, const Evaluation& locked) {
  const Row* truth = find_row(raw, Task::GroundTruth, -1, 0);
  const std::string truth_skate = truth ? " (the ground truth's: " + fixed(truth->summary.foot_skate.mean, 3) +
                                              " and " + fixed(truth->summary.foot_skate_mean.mean, 3) + " m/s)"
                                        : std::string();
  return "## Live foot locking — what the viewer shows (beyond the paper)\n\n"
         "The generation rows at τ " +
         fixed(raw.options.temperature, 1) +
         " again, each frame's planted feet locked "
         "before it joins the history, as the viewer does for one driven character (foot_lock.h; " +
         fixed(locked.run_seconds, 1) +
         " s). Every other table judges raw output. Skating is the heels' median "
         "(× the ground truth's) and mean speed over contact frames" +
         truth_skate +
         "; the median of locked feet is ~0 by construction, the mean and the footsteps are the test. Mean over "
         "seeds.\n\n" +
         paired_table(raw, locked, "raw", "locked",
                      {{"f_est", &RowSummary::f_est, 1, 1},
                       {"skate × GT", &RowSummary::skate_ratio, 1, 1},
                       {"mean skate (m/s)", &RowSummary::foot_skate_mean, 3, 1},
                       {"bone RMSE (mm)", &RowSummary::bone_rmse, 2, 1000},
                       {"diverged", &RowSummary::diverged, 1, 1}});
}

}  // namespace flow
