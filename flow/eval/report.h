// report.h — an Evaluation (evaluation.h) as the files of a report folder:
//   report.md                       Table I (footsteps and skating), Table II (bone lengths, generation
//                                   and reconstruction), the reconstruction-error and likelihood tables,
//                                   with the extras given: the paper's protocol (Table V), real gaps,
//                                   a temperature comparison; the walk check when given; the paper's
//                                   claims checked one by one (claims.h) and the findings
//   tables.json                     every number: models, clips, rows with their spread over seeds,
//                                   curves, and every clip's scores
//   curves.csv                      f_est against v_tol, one column per row (mean over seeds)
//   fig3a_footsteps_complete.svg    Fig. 3 (a): footstep count against v_tol, complete past
//   fig3b_footsteps_incomplete.svg  Fig. 3 (b): the same, each incomplete configuration
//   fig_bone_rmse_over_time.svg     bone-length RMSE over generated time, incomplete past
// Every file is written atomically. Best values per column (within one input block) are in bold:
// footstep columns closest to the ground truth, errors and divergences lowest, likelihoods highest.
#pragma once
#include "flow/eval/driven.h"
#include "flow/eval/evaluation.h"
#include "flow/eval/gaps.h"
#include "flow/eval/protocol.h"
#include "flow/eval/walk_check.h"

#include <nlohmann/json.hpp>

#include <string>

namespace flow {

// The studies run on top of an evaluation, each optional.
struct ReportExtras {
  const ProtocolStudy* protocol = nullptr;
  const GapStudy* gaps = nullptr;
  const Evaluation* other_temperature = nullptr;  // generation rows at another τ (EvalOptions::generation_only)
  const Evaluation* locked = nullptr;   // generation rows with feet locked live (EvalOptions::lock_feet), at `raw`'s τ
  const Evaluation* raw = nullptr;      // the run `locked` is compared with: this report's or other_temperature
  const DrivenStudy* driven = nullptr;  // held commands from the models' seeds (driven.h)
};

// With `walks`, report.md also has the walk check (walk_check.h) and tables.json its numbers.
std::string report_markdown(const Evaluation& eval, const WalkCheck* walks = nullptr, const ReportExtras& extras = {});
nlohmann::json tables_json(const Evaluation& eval, const WalkCheck* walks = nullptr, const ReportExtras& extras = {});
std::string curves_csv(const Evaluation& eval);
std::string findings(const Evaluation& eval, const ProtocolStudy* protocol = nullptr);  // report.md's "Findings"
std::string temperature_markdown(const Evaluation& eval, const Evaluation& other);      // τ side by side
std::string locked_markdown(const Evaluation& raw, const Evaluation& locked);           // raw against locked feet
std::string walk_check_markdown(const Evaluation& eval, const WalkCheck& check);        // report.md's section
nlohmann::json walk_check_json(const Evaluation& eval, const WalkCheck& check);         // tables.json's "walk_check"

void write_figures(const std::string& dir, const Evaluation& eval);  // figures.cpp: the three SVGs
void write_report(const std::string& dir, const Evaluation& eval,    // all of the above; creates dir
                  const WalkCheck* walks = nullptr, const ReportExtras& extras = {});

}  // namespace flow
