// report.cpp — report.md from an Evaluation, and the report folder written whole (see report.h).
//
// Contents:  number formatting · markdown tables with bold bests · the tables · findings · report.md ·
//            writing the folder (report_compare.cpp: two runs side by side; report_json.cpp: tables.json and
//            curves.csv)
#include "flow/eval/report.h"

#include "flow/eval/claims.h"
#include "flow/eval/report_format.h"

#include "flow/core/error.h"
#include "flow/io/atomic_write.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <sstream>

namespace flow {
using namespace report_format;
namespace {

// ---------------------------------------------------------------- number formatting
bool has_number(const nlohmann::json& object, const char* key) {
  return object.is_object() && object.contains(key) && object[key].is_number();
}

double rounded(double v, int decimals) { return std::round(v * std::pow(10.0, decimals)) / std::pow(10.0, decimals); }

// "12.3 ± 0.4" over several seeds, "12.3" over one, "—" when not applicable.
std::string format_spread(const Spread& s, int decimals, double scale) {
  if (!std::isfinite(s.mean)) return "—";
  std::string text = fixed(s.mean * scale, decimals);
  if (s.per_seed.size() > 1) text += " ± " + fixed(s.std * scale, decimals);
  return text;
}

// ---------------------------------------------------------------- markdown tables with bold bests
enum class Best { None, Lower, Higher, NearTruth };

struct Column {
  std::string header;
  std::function<const Spread*(const Row&)> get;  // nullptr = not applicable to that row
  int decimals = 2;
  double scale = 1;
  Best best = Best::Lower;
  std::string not_applicable = "—";  // shown where the value is not a number
};

struct Line {
  std::vector<std::string> labels;
  const Row* row = nullptr;  // null: every number cell is "—"
  int block = 0;             // bests are picked within a block
};

double shown_value(const Column& c, const Row* row) {
  const Spread* s = row ? c.get(*row) : nullptr;
  return s && std::isfinite(s->mean) ? rounded(s->mean * c.scale, c.decimals) : std::nan("");
}

std::string markdown_table(const std::vector<std::string>& label_headers, const std::vector<Column>& columns,
                           const std::vector<Line>& lines, const Row* truth) {
  std::ostringstream out;
  out << '|';
  for (const std::string& h : label_headers) out << ' ' << h << " |";
  for (const Column& c : columns) out << ' ' << c.header << " |";
  out << "\n|";
  for (size_t i = 0; i < label_headers.size(); ++i) out << "---|";
  for (size_t i = 0; i < columns.size(); ++i) out << "--:|";
  out << '\n';
  for (const Line& line : lines) {
    out << '|';
    for (const std::string& label : line.labels) out << ' ' << label << " |";
    for (const Column& c : columns) {
      const Spread* s = line.row ? c.get(*line.row) : nullptr;
      const bool has_value = s && std::isfinite(s->mean);
      const std::string text = has_value ? format_spread(*s, c.decimals, c.scale) : line.row ? c.not_applicable : "—";
      // Best of its block: compare the values as shown, so equal-looking values are bold together.
      bool best = false;
      const double value = shown_value(c, line.row);
      const double target = shown_value(c, truth);
      const auto badness = [&](double v) {
        return c.best == Best::Lower ? v : c.best == Best::Higher ? -v : std::abs(v - target);
      };
      // A block where every value is the same has no best.
      int contenders = 0, winners = 0;
      double best_badness = INFINITY;
      for (const Line& other : lines) {
        const double v = shown_value(c, other.row);
        if (other.block != line.block || !std::isfinite(v)) continue;
        ++contenders;
        best_badness = std::min(best_badness, badness(v));
      }
      for (const Line& other : lines) {
        const double v = shown_value(c, other.row);
        winners += other.block == line.block && std::isfinite(v) && badness(v) <= best_badness + 1e-12;
      }
      if (c.best != Best::None && winners < contenders && std::isfinite(value) &&
          (c.best != Best::NearTruth || std::isfinite(target)))
        best = badness(value) <= best_badness + 1e-12;
      out << ' ' << (best ? "**" + text + "**" : text) << " |";
    }
    out << '\n';
  }
  return out.str();
}

// The lines of a table over generation (or reconstruction) rows: one block per configuration.
std::vector<Line> model_lines(const Evaluation& eval, Task task, bool with_complete, FillMode fill, bool with_truth) {
  std::vector<Line> lines;
  if (with_truth) lines.push_back({{"—", "GT"}, find_row(eval, Task::GroundTruth, -1, 0), 0});
  for (int c = with_complete ? 0 : 1; c < int(eval.configs.size()); ++c)
    for (int m = 0; m < int(eval.models.size()); ++m)
      lines.push_back({{m == 0 ? eval.configs[size_t(c)].name : "", eval.models[size_t(m)].name},
                       find_row(eval, task, m, c, fill),
                       1 + c});
  return lines;
}

// ---------------------------------------------------------------- the tables
Column footstep_column(const std::string& header, Spread RowSummary::*field, int decimals) {
  return {header, [field](const Row& r) { return &(r.summary.*field); }, decimals, 1, Best::NearTruth};
}

Column skate_column(const std::string& header, Spread RowSummary::*field, int decimals, double scale = 1) {
  return {header, [field](const Row& r) { return &(r.summary.*field); }, decimals, scale, Best::Lower, "no contacts"};
}

std::vector<Column> footstep_columns() {
  return {footstep_column("f_est", &RowSummary::f_est, 1),
          footstep_column("v_tol^95 (m/s)", &RowSummary::vtol95, 3),
          footstep_column("μ (s)", &RowSummary::mu, 3),
          footstep_column("σ (s)", &RowSummary::sigma, 3),
          footstep_column("literal f_est", &RowSummary::f_est_literal, 1),
          footstep_column("literal v_tol^95", &RowSummary::vtol95_literal, 3),
          skate_column("skate (m/s)", &RowSummary::foot_skate, 3),
          skate_column("slide (cm/step)", &RowSummary::slide_cm, 1),
          skate_column("skate × GT", &RowSummary::skate_ratio, 1),
          {"diverged", [](const Row& r) { return &r.summary.diverged; }, 1, 1, Best::Lower}};
}

// Bone RMSE / sigma of the row that `pick` finds for a line's (model, config).
Column bone_column(const std::string& header, bool rmse, std::function<const Row*(const Row&)> pick) {
  return {header,
          [rmse, pick](const Row& r) -> const Spread* {
            const Row* row = pick(r);
            return row ? rmse ? &row->summary.bone_rmse : &row->summary.bone_sigma : nullptr;
          },
          2, 1000, Best::Lower};
}

std::string table_bones(const Evaluation& eval) {
  const auto same = [](const Row& r) { return &r; };
  const auto reconstruction = [&eval](FillMode fill) {
    return [&eval, fill](const Row& r) -> const Row* {
      if (r.spec.task == Task::GroundTruth) return &r;
      return r.spec.config == 0 ? nullptr : find_row(eval, Task::Reconstruction, r.spec.model, r.spec.config, fill);
    };
  };
  const std::vector<Column> columns = {bone_column("generation RMSE (mm)", true, same),
                                       bone_column("generation σ (mm)", false, same),
                                       bone_column("reconstruction RMSE (mm)", true, reconstruction(FillMode::Reverse)),
                                       bone_column("reconstruction σ (mm)", false, reconstruction(FillMode::Reverse)),
                                       bone_column("forward-fill RMSE (mm)", true, reconstruction(FillMode::Forward)),
                                       bone_column("forward-fill σ (mm)", false, reconstruction(FillMode::Forward))};
  return markdown_table({"input", "model"}, columns, model_lines(eval, Task::Generation, true, FillMode::Reverse, true),
                        nullptr);
}

std::string table_fill_error(const Evaluation& eval) {
  const auto of = [&eval](FillMode fill, Spread RowSummary::*field, bool anchor = false) {
    return [&eval, fill, field, anchor](const Row& r) -> const Spread* {
      const Row* row = find_row(eval, Task::Reconstruction, r.spec.model, r.spec.config, fill, anchor);
      return row ? &(row->summary.*field) : nullptr;
    };
  };
  const std::vector<Column> columns = {
      {"reverse: filled-marker error (mm)", of(FillMode::Reverse, &RowSummary::fill_error_mm), 1, 1, Best::Lower},
      {"forward: filled-marker error (mm)", of(FillMode::Forward, &RowSummary::fill_error_mm), 1, 1, Best::Lower},
      {"reverse: diverged", of(FillMode::Reverse, &RowSummary::diverged), 1, 1, Best::Lower},
      {"forward: diverged", of(FillMode::Forward, &RowSummary::diverged), 1, 1, Best::Lower},
      {"reverse: log-lik.", of(FillMode::Reverse, &RowSummary::log_likelihood), 1, 1, Best::Higher},
      {"forward: log-lik.", of(FillMode::Forward, &RowSummary::log_likelihood), 1, 1, Best::Higher},
      {"anchored: filled-marker error (mm)", of(FillMode::Reverse, &RowSummary::fill_error_mm, true), 1, 1,
       Best::Lower},
      {"anchored: bone RMSE (mm)", of(FillMode::Reverse, &RowSummary::bone_rmse, true), 2, 1000, Best::Lower},
      {"anchored: diverged", of(FillMode::Reverse, &RowSummary::diverged, true), 1, 1, Best::Lower}};
  return markdown_table({"missing", "model"}, columns,
                        model_lines(eval, Task::Reconstruction, false, FillMode::Reverse, false), nullptr);
}

std::string table_likelihood(const Evaluation& eval) {
  const std::vector<Column> columns = {
      {"log-lik. of the test clips (nats/frame)", [](const Row& r) { return &r.summary.truth_log_likelihood; }, 1, 1,
       Best::Higher},
      {"log-lik. of its samples (nats/frame)", [](const Row& r) { return &r.summary.log_likelihood; }, 1, 1,
       Best::None}};
  return markdown_table({"input", "model"}, columns,
                        model_lines(eval, Task::Generation, true, FillMode::Reverse, false), nullptr);
}

// ---------------------------------------------------------------- findings
// "STMG (4.12; MG 9.80, SMG 5.01)", or "a tie of MG, SMG (4.12; STMG 5.01)": the winner of one
// comparison over the models of one configuration, judged on the values as shown.
struct Verdict {
  std::string text;
  int winner = -1;  // -1 on a tie or when nothing was measured
};

Verdict compare_models(const Evaluation& eval, Task task, int config, FillMode fill, Spread RowSummary::*field,
                       Best best, double scale, int decimals, double target = 0) {
  std::vector<std::pair<int, double>> values;
  for (int m = 0; m < int(eval.models.size()); ++m) {
    const Row* row = find_row(eval, task, m, config, fill);
    if (row && std::isfinite((row->summary.*field).mean))
      values.push_back({m, rounded((row->summary.*field).mean * scale, decimals)});
  }
  Verdict v;
  if (values.empty()) {
    v.text = "not measured";
    return v;
  }
  const auto badness = [&](double value) {
    return best == Best::Lower ? value : best == Best::Higher ? -value : std::abs(value - target);
  };
  double least = INFINITY, best_value = 0;
  for (const auto& [m, value] : values)
    if (badness(value) < least) least = badness(value), best_value = value, v.winner = m;
  std::vector<std::string> winners, others;
  for (const auto& [m, value] : values) {
    const std::string& name = eval.models[size_t(m)].name;
    if (badness(value) <= least + 1e-12)
      winners.push_back(name);
    else
      others.push_back(name + " " + fixed(value, decimals));
  }
  const auto join = [](const std::vector<std::string>& items) {
    std::string out;
    for (const std::string& item : items) out += (out.empty() ? "" : ", ") + item;
    return out;
  };
  if (winners.size() > 1) v.winner = -1;
  v.text = (winners.size() > 1 ? "a tie of " : "") + join(winners) + " (" + fixed(best_value, decimals) +
           (others.empty() ? "" : "; " + join(others)) + ")";
  return v;
}

}  // namespace

std::string findings(const Evaluation& eval, const ProtocolStudy* protocol) {
  std::ostringstream out;
  const Row* truth = find_row(eval, Task::GroundTruth, -1, 0);
  for (int c = 0; c < int(eval.configs.size()); ++c) {
    const std::string& name = eval.configs[size_t(c)].name;
    const Verdict steps = compare_models(eval, Task::Generation, c, FillMode::Reverse, &RowSummary::f_est,
                                         Best::NearTruth, 1, 1, rounded(truth->summary.f_est.mean, 1));
    const Verdict bones =
        compare_models(eval, Task::Generation, c, FillMode::Reverse, &RowSummary::bone_rmse, Best::Lower, 1000, 2);
    const Verdict diverged =
        compare_models(eval, Task::Generation, c, FillMode::Reverse, &RowSummary::diverged, Best::Lower, 1, 1);
    out << "- Generation, " << (c == 0 ? "complete past" : name + " missing from the past") << ": footstep count "
        << "closest to GT (" << fixed(truth->summary.f_est.mean, 1) << ") — " << steps.text
        << "; lowest bone RMSE (mm) — " << bones.text << "; fewest diverged clips — " << diverged.text << ".\n";
    if (c == 0) continue;
    for (FillMode fill : {FillMode::Reverse, FillMode::Forward}) {
      const Verdict error =
          compare_models(eval, Task::Reconstruction, c, fill, &RowSummary::fill_error_mm, Best::Lower, 1, 1);
      const Verdict rmse =
          compare_models(eval, Task::Reconstruction, c, fill, &RowSummary::bone_rmse, Best::Lower, 1000, 2);
      out << "- Reconstruction of " << name << " (" << fill_mode_name(fill) << "): lowest filled-marker error (mm) — "
          << error.text << "; lowest bone RMSE (mm) — " << rmse.text << ".\n";
    }
    if (protocol) {  // the paper's protocol: lowest filled-past error and bone RMSE
      std::string error_text, bone_text;
      double best_error = INFINITY, best_bones = INFINITY;
      for (const ProtocolResult& r : protocol->results)
        if (r.config == c) {
          const std::string& model = eval.models[size_t(r.model)].name;
          if (r.fill_error_mm < best_error) best_error = r.fill_error_mm, error_text = model;
          if (r.bone_rmse < best_bones) best_bones = r.bone_rmse, bone_text = model;
        }
      if (std::isfinite(best_error))
        out << "- The paper's protocol, " << name << ": lowest filled-past error — " << error_text << " ("
            << fixed(best_error, 1) << " mm); lowest bone RMSE — " << bone_text << " (" << fixed(best_bones * 1000, 2)
            << " mm).\n";
    }
  }
  return out.str();
}

std::string report_markdown(const Evaluation& eval, const WalkCheck* walks, const ReportExtras& extras) {
  std::ostringstream md;
  const EvalOptions& o = eval.options;
  md << "# flowstep evaluation\n\n"
     << "Generated by `flowstep eval`. " << eval.clips.size() << " clips (`" << o.split_file << "`), " << o.seeds
     << " seed(s) per generation row, temperature " << fixed(o.temperature, 2) << ", reconstruction temperature "
     << fixed(o.fill_temperature, 2) << (o.fill_temperature > 0 ? "" : " (z = 0: deterministic, one run)")
     << ". Every row is measured over frames " << eval.history << " … T−1 of each clip at " << fixed(eval.fps, 0)
     << " fps (the span generation produces); "
     << "bone lengths against each clip's own mean lengths over that span. Values are mean ± sample std over "
     << "seeds. Best per column and input block in **bold** (footsteps: closest to GT).\n\n"
     << "Run: " << eval.threads << " thread(s), " << fixed(eval.run_seconds, 1) << " s (loading "
     << fixed(eval.load_seconds, 1) << " s), " << eval.generated_frames << " frames generated or reconstructed.\n\n"
     << "| model | file | parameters | T_h | training steps | validation NLL | training time |\n"
     << "|---|---|--:|--:|--:|--:|--:|\n";
  for (const EvalModel& m : eval.models) {
    const nlohmann::json t = nlohmann::json::parse(m.model.training, nullptr, false);
    const auto field = [&](const char* key, int digits) {
      return has_number(t, key) ? fixed(t[key].get<double>(), digits) : std::string("—");
    };
    // A model trained further from another (flowstep-train --init) shows both runs: "1200 + 7000".
    const nlohmann::json init = t.is_object() ? t.value("init", nlohmann::json()) : nlohmann::json();
    const auto earlier = [&](const char* key, const char* unit) {
      return has_number(init, key) ? fixed(init[key].get<double>(), 0) + unit + " + " : std::string();
    };
    md << "| " << m.name << " | `" << std::filesystem::path(m.path).filename().string() << "` | "
       << parameter_count(m.model) << " | " << m.model.history() << " | " << earlier("step", "")
       << field(has_number(t, "train_steps") ? "train_steps" : "steps", 0) << " | " << field("validation_nll", 2)
       << " | " << earlier("elapsed_s", " s") << field("wall_time_s", 0) << " s |\n";
  }
  md << "\n| input | missing markers |\n|---|---|\n";
  for (const MissingConfig& c : eval.configs)
    md << "| " << c.name << " | " << (count_missing(c.mask) ? format_markers(c.mask) : "none") << " |\n";

  const Row* truth = find_row(eval, Task::GroundTruth, -1, 0);
  md << "\n## Table I — footstep analysis, generation\n\n"
     << markdown_table({"input", "model"}, footstep_columns(),
                       model_lines(eval, Task::Generation, true, FillMode::Reverse, true), truth)
     << "\nf_est: footsteps summed over clips, the largest count of the sweep (v_tol " << fixed(o.footsteps.vtol_min, 3)
     << " … " << fixed(o.footsteps.vtol_max, 2) << " m/s in steps of " << fixed(o.footsteps.vtol_step, 3)
     << "); v_tol^95: the first tolerance where the summed count reaches 95 % of it; μ, σ: footstep duration at "
        "that tolerance, pooled over clips. These four count contact runs through the robust filter: a "
     << fixed(o.footsteps.median_s, 2) << " s median on the contact signal and runs of at least "
     << fixed(o.footsteps.min_step_s, 2)
     << " s (metrics.h); *literal*: the paper's definition, every maximal run "
        "of heel speed under v_tol, no filter. Skate: the heels' horizontal speed over their contact frames "
        "(height within "
     << fixed(o.contacts.height_m * 100, 0) << " cm of the clip's own ground and speed under "
     << fixed(o.contacts.swing_mps, 1)
     << " m/s; foot_contact.h), median pooled over clips; slide: distance slid per "
        "contact; × GT: the skate against the ground truth's.\n"
     << "\n### Table I (b) — footstep analysis, reconstruction (time reversal)\n\n"
     << markdown_table({"missing", "model"}, footstep_columns(),
                       model_lines(eval, Task::Reconstruction, false, FillMode::Reverse, true), truth)
     << "\n## Table II — bone lengths, generation and reconstruction\n\n"
     << table_bones(eval)
     << "\nRMSE over all frames and bones against each clip's own lengths; σ: the per-bone standard deviation "
        "over time, averaged over bones and clips. Reconstruction: the markers missing on every frame, filled.\n"
     << "\n## Table III — reconstruction error\n\n"
     << table_fill_error(eval)
     << "\nMean distance of the filled markers to the truth over every frame (the paper has no such column). "
        "Anchored: the reverse fill with each hole moved by the error of its nearest observed markers along the "
        "skeleton (reconstruct.h; beyond the paper, the product's default); the other columns are the paper's "
        "procedure.\n"
     << "\n## Table IV — likelihood, generation\n\n"
     << table_likelihood(eval)
     << "\nNats per frame in standardized units; the test clips' likelihood is teacher-forced under the same "
        "(complete or masked) history.\n"
     << (extras.protocol ? "\n" + protocol_markdown(eval, *extras.protocol) : std::string())
     << (extras.gaps ? "\n" + gaps_markdown(eval, *extras.gaps) : std::string())
     << (extras.other_temperature ? "\n" + temperature_markdown(eval, *extras.other_temperature) : std::string())
     << (extras.locked ? "\n" + locked_markdown(extras.raw ? *extras.raw : eval, *extras.locked) : std::string())
     << (walks ? "\n" + walk_check_markdown(eval, *walks) : std::string())
     << (extras.driven ? "\n" + driven_markdown(eval, *extras.driven) : std::string()) << "\n## Figures\n\n"
     << "- ![Fig. 3 (a)](fig3a_footsteps_complete.svg) footstep count against v_tol, complete past\n"
     << "- ![Fig. 3 (b)](fig3b_footsteps_incomplete.svg) the same, incomplete past\n"
     << "- ![bone RMSE over time](fig_bone_rmse_over_time.svg) bone-length RMSE over generated time, incomplete past\n"
     << "\n## The paper's claims, one by one\n\n"
     << claims_markdown(check_claims(eval, extras.protocol)) << "\n## Findings\n\n"
     << findings(eval, extras.protocol);
  return md.str();
}

// ---------------------------------------------------------------- writing the folder
void write_report(const std::string& dir, const Evaluation& eval, const WalkCheck* walks, const ReportExtras& extras) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (!std::filesystem::is_directory(dir)) throw file_error(dir, 0, "cannot create the report folder");
  const auto write_text = [&](const std::string& name, const std::string& text) {
    write_file_atomically(dir + "/" + name, [&](std::ostream& out) { out << text; });
  };
  write_text("tables.json", tables_json(eval, walks, extras).dump(1) + "\n");
  write_text("curves.csv", curves_csv(eval));
  write_figures(dir, eval);
  write_text("report.md", report_markdown(eval, walks, extras));
}

}  // namespace flow
