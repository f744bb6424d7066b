// walk_check_report.cpp — the walk check's section of report.md and its tables.json object (report.h).
#include "flow/eval/report.h"
#include "flow/eval/report_format.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace flow {
using namespace report_format;
namespace {

std::string yes_no(bool ok) { return ok ? "yes" : "**no**"; }

// "1.8 (0.9 – 6.2)": the median and range of ratios, "—" for none.
std::string ratio_summary(std::vector<double> v) {
  if (v.empty()) return "—";
  std::sort(v.begin(), v.end());
  const double median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  char text[96];
  std::snprintf(text, sizeof text, "%.1f (%.1f – %.1f)", median, v.front(), v.back());
  return text;
}

}  // namespace

std::string walk_check_markdown(const Evaluation& eval, const WalkCheck& check) {
  const WalkLimits& l = check.limits;
  std::string md = "## Walk check — do the models walk?\n\n";
  const std::string split = std::filesystem::path(eval.options.split_file).filename().string();
  md += "Every walk clip of the split `" + split + "` (" + std::to_string(check.walk_clips.size()) +
        " clips), generated from its own first frames with a complete past and driven by its own controls, at "
        "temperature " +
        fixed(eval.options.temperature, 2) + ", " + std::to_string(eval.options.seeds) +
        " seed(s): a clip passes with bone-length RMSE under " + fixed(l.bone_rmse_m * 100, 1) +
        " cm, footsteps per second within ±" + fixed(l.footstep_ratio * 100, 0) +
        " % of the clip's own, foot skating (the heels' median speed over their contact frames) at most " +
        fixed(l.skate_ratio, 1) +
        "× the clip's own, and no divergence. Constant commands: " + fixed(l.constant_seconds, 0) +
        " s from the model's seed; the hips' speed over the ground (1 s chords) within ±" +
        fixed(l.speed_ratio * 100, 0) + " % of the command.\n\n";
  md +=
      "| model | walk clips passed | bone RMSE < limit | footsteps within limit | skating within limit | diverged | "
      "worst bone RMSE (mm) | footstep ratio range | skating ratio, median (range) |\n"
      "|---|--:|--:|--:|--:|--:|--:|--:|--:|\n";
  for (const ModelWalkCheck& m : check.models) {
    int bones = 0, steps = 0, skates = 0, diverged = 0;
    double worst = 0, low = INFINITY, high = -INFINITY;
    std::vector<double> skate_ratios;
    for (const WalkClipCheck& c : m.clips) {
      bones += c.bones_ok;
      steps += c.steps_ok;
      skates += c.skate_ok;
      diverged += c.diverged;
      if (std::isfinite(c.skate_mps) && c.truth_skate_mps > 0) skate_ratios.push_back(c.skate_mps / c.truth_skate_mps);
      worst = std::max(worst, c.bone_rmse_m);
      if (c.truth_steps_per_s > 0) {
        low = std::min(low, c.steps_per_s / c.truth_steps_per_s);
        high = std::max(high, c.steps_per_s / c.truth_steps_per_s);
      }
    }
    const std::string n = std::to_string(m.clips.size());
    md += "| " + eval.models[size_t(m.model)].name + " | " + std::to_string(m.passed_clips()) + " / " + n + " | " +
          std::to_string(bones) + " / " + n + " | " + std::to_string(steps) + " / " + n + " | " +
          std::to_string(skates) + " / " + n + " | " + std::to_string(diverged) + " | " + fixed(worst * 1000, 1) +
          " | " + (std::isfinite(low) ? fixed(low, 2) + " – " + fixed(high, 2) : "—") + " | " +
          ratio_summary(skate_ratios) + " |\n";
  }
  md +=
      "\n| model | command | seed | hips speed (m/s) | commanded (m/s) | within limit | diverged at |\n"
      "|---|---|--:|--:|--:|--:|--:|\n";
  for (const ModelWalkCheck& m : check.models)
    for (const ConstantRun& r : m.constants)
      md += "| " + eval.models[size_t(m.model)].name + " | " + r.command.name + " (" + fixed(r.command.forward_mps, 1) +
            ", " + fixed(r.command.sideways_mps, 1) + ", " + fixed(r.command.turn_dps, 0) + "°/s) | " +
            std::to_string(r.seed) + " | " + fixed(r.hips_speed_mps, 2) + " | " +
            fixed(std::hypot(r.command.forward_mps, r.command.sideways_mps), 2) + " | " + yes_no(r.speed_ok) + " | " +
            (r.diverged_at >= 0 ? std::to_string(r.diverged_at) : "—") + " |\n";
  std::vector<std::string> failing;
  for (const ModelWalkCheck& m : check.models)
    for (const WalkClipCheck& c : m.clips)
      if (!c.passed())
        failing.push_back(eval.models[size_t(m.model)].name + " `" + eval.clips[size_t(c.clip)].name + "` seed " +
                          std::to_string(c.seed) + ": " + fixed(c.bone_rmse_m * 1000, 1) + " mm, " +
                          fixed(c.steps_per_s, 2) + " vs " + fixed(c.truth_steps_per_s, 2) + " steps/s, skate " +
                          fixed(c.skate_mps, 3) + " vs " + fixed(c.truth_skate_mps, 3) + " m/s" +
                          (c.diverged ? ", diverged" : ""));
  md += "\n" + std::string(check.all_passed() ? "Every check passed.\n" : "Failing clips:\n\n");
  for (const std::string& f : failing) md += "- " + f + "\n";
  return md + "\n";
}

nlohmann::json walk_check_json(const Evaluation& eval, const WalkCheck& check) {
  const WalkLimits& l = check.limits;
  nlohmann::json j = {{"limits",
                       {{"bone_rmse_m", l.bone_rmse_m},
                        {"footstep_ratio", l.footstep_ratio},
                        {"speed_ratio", l.speed_ratio},
                        {"skate_ratio", l.skate_ratio},
                        {"constant_seconds", l.constant_seconds}}},
                      {"all_passed", check.all_passed()},
                      {"models", nlohmann::json::array()}};
  for (const ModelWalkCheck& m : check.models) {
    nlohmann::json clips = nlohmann::json::array(), constants = nlohmann::json::array();
    for (const WalkClipCheck& c : m.clips)
      clips.push_back({{"clip", eval.clips[size_t(c.clip)].name},
                       {"seed", c.seed},
                       {"bone_rmse_m", c.bone_rmse_m},
                       {"steps_per_s", c.steps_per_s},
                       {"truth_steps_per_s", c.truth_steps_per_s},
                       {"skate_mps", number(c.skate_mps)},
                       {"truth_skate_mps", number(c.truth_skate_mps)},
                       {"skate_ok", c.skate_ok},
                       {"diverged", c.diverged},
                       {"passed", c.passed()}});
    for (const ConstantRun& r : m.constants)
      constants.push_back({{"command", r.command.name},
                           {"forward_mps", r.command.forward_mps},
                           {"sideways_mps", r.command.sideways_mps},
                           {"turn_dps", r.command.turn_dps},
                           {"seed", r.seed},
                           {"hips_speed_mps", r.hips_speed_mps},
                           {"diverged_at", r.diverged_at},
                           {"passed", r.passed()}});
    int skates = 0;
    for (const WalkClipCheck& c : m.clips) skates += c.skate_ok;
    j["models"].push_back({{"name", eval.models[size_t(m.model)].name},
                           {"passed_clips", m.passed_clips()},
                           {"skate_ok_clips", skates},
                           {"clips", clips},
                           {"passed_constants", m.passed_constants()},
                           {"constants", constants}});
  }
  return j;
}

}  // namespace flow
