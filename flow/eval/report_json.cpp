// report_json.cpp — tables.json and curves.csv from an Evaluation (report.h): every number of the
// report, for scripts and plots.
#include "flow/eval/claims.h"
#include "flow/eval/report.h"
#include "flow/eval/report_format.h"

#include <cmath>
#include <sstream>

namespace flow {
using namespace report_format;

// ---------------------------------------------------------------- tables.json
namespace {

nlohmann::json spread_json(const Spread& s) {
  nlohmann::json per_seed = nlohmann::json::array();
  for (double v : s.per_seed) per_seed.push_back(number(v));
  return {{"mean", number(s.mean)}, {"std", number(s.std)}, {"per_seed", per_seed}};
}

nlohmann::json training_json(const std::string& text) {  // the model's JSON, or the text if it is not JSON
  nlohmann::json parsed = nlohmann::json::parse(text, nullptr, false);
  return parsed.is_discarded() ? nlohmann::json(text) : parsed;
}

nlohmann::json skate_of(const ClipScore& c) {  // the clip's heels' median contact speed, null without contacts
  const SkateStats s = finish(c.skate);
  return s.valid() ? nlohmann::json(s.median_mps) : nlohmann::json(nullptr);
}

nlohmann::json clip_json(const Evaluation& eval, const ClipScore& c) {
  return {{"clip", eval.clips[size_t(c.clip)].name},
          {"frames", c.frames},
          {"f_est", c.steps.f_est},
          {"vtol95", number(c.steps.vtol95)},
          {"mu", number(c.steps.mu)},
          {"sigma", number(c.steps.sigma)},
          {"bone_rmse", number(c.bones.rmse)},
          {"bone_sigma", number(c.bones.sigma)},
          {"log_likelihood", number(c.log_likelihood)},
          {"truth_log_likelihood", number(c.truth_log_likelihood)},
          {"diverged_at", c.diverged_at},
          {"fill_error_mm", number(c.fill_count ? 1000 * c.fill_error_sum / c.fill_count : std::nan(""))},
          {"f_est_literal", c.steps_literal.f_est},
          {"foot_skate", skate_of(c)},
          {"file", c.saved_path}};
}

}  // namespace

nlohmann::json tables_json(const Evaluation& eval, const WalkCheck* walks, const ReportExtras& extras) {
  const EvalOptions& o = eval.options;
  nlohmann::json j;
  j["format"] = "flowstep-eval";
  j["version"] = 1;
  j["units"] = "metres, seconds, m/s; fill_error_mm in millimetres; log-likelihoods in nats per frame (standardized)";
  nlohmann::json configs = nlohmann::json::array();
  for (const MissingConfig& c : eval.configs)
    configs.push_back({{"name", c.name}, {"markers", format_markers(c.mask)}});
  j["settings"] = {{"models_dir", o.models_dir},
                   {"data_dir", o.data_dir},
                   {"split_file", o.split_file},
                   {"seeds", o.seeds},
                   {"temperature", o.temperature},
                   {"fill_temperature", o.fill_temperature},
                   {"batch", o.batch},
                   {"threads", eval.threads},
                   {"history", eval.history},
                   {"fps", eval.fps},
                   {"configs", configs},
                   {"footsteps",
                    {{"vtol_min", o.footsteps.vtol_min},
                     {"vtol_max", o.footsteps.vtol_max},
                     {"vtol_step", o.footsteps.vtol_step},
                     {"median_s", o.footsteps.median_s},
                     {"min_step_s", o.footsteps.min_step_s}}},
                   {"foot_contact",
                    {{"height_m", o.contacts.height_m},
                     {"swing_mps", o.contacts.swing_mps},
                     {"ground_percentile", o.contacts.ground_percentile},
                     {"max_gap_s", o.contacts.max_gap_s},
                     {"min_contact_s", o.contacts.min_contact_s}}}};
  j["timing"] = {
      {"load_s", eval.load_seconds}, {"run_s", eval.run_seconds}, {"generated_frames", eval.generated_frames}};
  for (const EvalModel& m : eval.models)
    j["models"].push_back({{"name", m.name},
                           {"path", m.path},
                           {"variant", variant_name(m.model.variant)},
                           {"parameters", parameter_count(m.model)},
                           {"history", m.model.history()},
                           {"training", training_json(m.model.training)}});
  for (const EvalClip& c : eval.clips) j["clips"].push_back({{"name", c.name}, {"frames", c.world.frames()}});
  j["vtol"] = eval.vtol;
  for (const Row& row : eval.rows) {
    nlohmann::json r = {{"id", row.spec.id}, {"task", task_name(row.spec.task)}, {"seeds", row.seeds.size()}};
    r["model"] = row.spec.model >= 0 ? nlohmann::json(eval.models[size_t(row.spec.model)].name) : nullptr;
    r["config"] = eval.configs[size_t(row.spec.config)].name;
    r["fill"] = row.spec.task == Task::Reconstruction ? nlohmann::json(fill_mode_name(row.spec.fill)) : nullptr;
    r["anchored"] = row.spec.anchor;
    const RowSummary& s = row.summary;
    r["summary"] = {{"f_est", spread_json(s.f_est)},
                    {"vtol95", spread_json(s.vtol95)},
                    {"mu", spread_json(s.mu)},
                    {"sigma", spread_json(s.sigma)},
                    {"bone_rmse", spread_json(s.bone_rmse)},
                    {"bone_sigma", spread_json(s.bone_sigma)},
                    {"diverged", spread_json(s.diverged)},
                    {"log_likelihood", spread_json(s.log_likelihood)},
                    {"truth_log_likelihood", spread_json(s.truth_log_likelihood)},
                    {"fill_error_mm", spread_json(s.fill_error_mm)},
                    {"foot_skate", spread_json(s.foot_skate)},
                    {"foot_skate_mean", spread_json(s.foot_skate_mean)},
                    {"slide_cm", spread_json(s.slide_cm)},
                    {"skate_ratio", spread_json(s.skate_ratio)},
                    {"f_est_literal", spread_json(s.f_est_literal)},
                    {"vtol95_literal", spread_json(s.vtol95_literal)},
                    {"mu_literal", spread_json(s.mu_literal)},
                    {"sigma_literal", spread_json(s.sigma_literal)}};
    r["curve"] = s.curve;
    r["curve_literal"] = s.curve_literal;
    r["bone_rmse_over_time"] = s.bone_rmse_over_time;
    for (const std::vector<ClipScore>& seed : row.seeds) {
      nlohmann::json clips = nlohmann::json::array();
      for (const ClipScore& c : seed) clips.push_back(clip_json(eval, c));
      r["clips"].push_back(clips);
    }
    j["rows"].push_back(r);
  }
  if (walks) j["walk_check"] = walk_check_json(eval, *walks);
  if (extras.driven) j["driven"] = driven_json(eval, *extras.driven);
  if (extras.protocol) j["protocol"] = protocol_json(eval, *extras.protocol);
  if (extras.gaps) j["gaps"] = gaps_json(eval, *extras.gaps);
  const auto generation_rows = [](const Evaluation& other) {
    nlohmann::json rows = nlohmann::json::array();
    for (const Row& row : other.rows)
      rows.push_back({{"id", row.spec.id},
                      {"f_est", spread_json(row.summary.f_est)},
                      {"foot_skate", spread_json(row.summary.foot_skate)},
                      {"foot_skate_mean", spread_json(row.summary.foot_skate_mean)},
                      {"skate_ratio", spread_json(row.summary.skate_ratio)},
                      {"bone_rmse", spread_json(row.summary.bone_rmse)},
                      {"bone_sigma", spread_json(row.summary.bone_sigma)},
                      {"diverged", spread_json(row.summary.diverged)}});
    return nlohmann::json{{"temperature", other.options.temperature}, {"run_s", other.run_seconds}, {"rows", rows}};
  };
  if (extras.other_temperature) j["other_temperature"] = generation_rows(*extras.other_temperature);
  if (extras.locked) j["feet_locked"] = generation_rows(*extras.locked);
  std::vector<Claim> claims = check_claims(eval, extras.protocol);
  for (const Claim& c : claims) {
    nlohmann::json checks = nlohmann::json::array();
    for (const ClaimCheck& k : c.checks)
      checks.push_back({{"model", k.model},
                        {"measure", k.measure},
                        {"comparison", k.comparison},
                        {"values_mm", k.values},
                        {"holds", k.holds}});
    j["claims"].push_back({{"statement", c.statement},
                           {"test", c.test},
                           {"verdict", c.verdict()},
                           {"held", c.held()},
                           {"checks", checks}});
  }
  return j;
}

// ---------------------------------------------------------------- curves.csv
std::string curves_csv(const Evaluation& eval) {
  std::ostringstream csv;
  csv << "vtol";
  for (const Row& row : eval.rows) csv << ',' << row.spec.id;
  csv << '\n';
  for (size_t i = 0; i < eval.vtol.size(); ++i) {
    csv << fixed(eval.vtol[i], 4);
    for (const Row& row : eval.rows) {
      const double v = i < row.summary.curve.size() ? row.summary.curve[i] : std::nan("");
      csv << ',' << (std::abs(v - std::round(v)) < 1e-9 ? fixed(v, 0) : fixed(v, 4));
    }
    csv << '\n';
  }
  return csv.str();
}

}  // namespace flow
