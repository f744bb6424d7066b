#include "flow/walk_check.h"

#include "flow/error.h"
#include "flow/generator.h"
#include "flow/skeleton.h"

#include <cmath>
#include <cstdio>

namespace flow {
namespace {

constexpr int kHip = 0;  // kMarkerNames[0]

const Row* complete_generation(const Evaluation& eval, int model) {
  for (const Row& row : eval.rows)
    if (row.spec.task == Task::Generation && row.spec.model == model && row.spec.config == 0) return &row;
  return nullptr;
}

std::string fixed(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string mark(bool ok) { return ok ? "yes" : "**no**"; }

}  // namespace

const std::vector<ConstantCommand>& constant_commands() {
  static const std::vector<ConstantCommand> commands = {{"straight", 1.3f, 0.0f, 0.0f}, {"circle", 1.2f, 0.0f, 30.0f}};
  return commands;
}

int ModelWalkCheck::passed_clips() const {
  int n = 0;
  for (const auto& c : clips) n += c.passed();
  return n;
}

int ModelWalkCheck::passed_constants() const {
  int n = 0;
  for (const auto& c : constants) n += c.passed();
  return n;
}

bool WalkCheck::all_passed() const {
  for (const auto& m : models)
    if (m.passed_clips() != int(m.clips.size()) || m.passed_constants() != int(m.constants.size())) return false;
  return !models.empty();
}

double hips_ground_speed(const Eigen::MatrixXf& world, float fps) {
  const int chord = std::max(1, int(std::lround(fps))), n = int(world.cols());
  if (n <= chord) return 0;
  double sum = 0;
  for (int t = 0; t + chord < n; ++t) {
    const Eigen::Vector3f d = marker_at(world, t + chord, kHip) - marker_at(world, t, kHip);
    sum += std::hypot(d.x(), d.z());
  }
  return sum / (n - chord) * fps / chord;
}

ConstantRun run_constant(const FlowModel& model, const ConstantCommand& command, double seconds, int seed,
                         float temperature, const WalkLimits& limits) {
  GeneratorOptions options;
  options.temperature = temperature;
  Generator gen = make_generator(model, 1, options);
  start_from_model_seed(gen, 0, uint64_t(seed) * 7919 + 17);
  const Eigen::Vector3f control =
      controls_from_rates(command.forward_mps, command.sideways_mps, command.turn_dps, model.fps);
  const int frames = int(std::lround(seconds * model.fps));
  Eigen::MatrixXf world(kPoseDim, frames);
  int produced = 0;
  for (; produced < frames && !gen.diverged(0); ++produced) {
    step(gen, control);
    world.col(produced) = gen.world.col(0);
  }
  ConstantRun run;
  run.command = command;
  run.seed = seed;
  run.diverged_at = gen.diverged_at[0];
  run.hips_speed_mps = hips_ground_speed(world.leftCols(produced), model.fps);
  const double commanded = std::hypot(command.forward_mps, command.sideways_mps);
  run.speed_ok = commanded > 0 && std::abs(run.hips_speed_mps / commanded - 1.0) <= limits.speed_ratio;
  return run;
}

WalkCheck check_walks(const Evaluation& eval, const WalkLimits& limits) {
  WalkCheck check;
  check.limits = limits;
  for (int c = 0; c < int(eval.clips.size()); ++c)
    if (eval.clips[size_t(c)].name.find("walk") != std::string::npos) check.walk_clips.push_back(c);
  const Row& truth = eval.rows.at(0);
  for (int m = 0; m < int(eval.models.size()); ++m) {
    const Row* row = complete_generation(eval, m);
    if (!row) throw Error("walk check: the evaluation has no complete-input generation row for " + eval.models[size_t(m)].name);
    ModelWalkCheck result;
    result.model = m;
    for (int s = 0; s < int(row->seeds.size()); ++s)
      for (int c : check.walk_clips) {
        const ClipScore& score = row->seeds[size_t(s)][size_t(c)];
        WalkClipCheck w;
        w.clip = c;
        w.seed = s;
        w.bone_rmse_m = score.bones.rmse;
        w.steps_per_s = score.steps.steps_per_second();
        w.truth_steps_per_s = truth.seeds.at(0)[size_t(c)].steps.steps_per_second();
        w.diverged = score.diverged_at >= 0;
        w.bones_ok = std::isfinite(w.bone_rmse_m) && w.bone_rmse_m < limits.bone_rmse_m;
        w.steps_ok = w.truth_steps_per_s > 0 && std::abs(w.steps_per_s / w.truth_steps_per_s - 1.0) <= limits.footstep_ratio;
        result.clips.push_back(w);
      }
    for (int s = 0; s < eval.options.seeds; ++s)
      for (const ConstantCommand& command : constant_commands())
        result.constants.push_back(run_constant(eval.models[size_t(m)].model, command, limits.constant_seconds, s,
                                                eval.options.temperature, limits));
    check.models.push_back(std::move(result));
  }
  return check;
}

std::string walk_check_markdown(const Evaluation& eval, const WalkCheck& check) {
  const WalkLimits& l = check.limits;
  std::string md = "## Walk check — do the models walk?\n\n";
  md += "Every test-split walk clip (" + std::to_string(check.walk_clips.size()) +
        " clips), generated from its own first frames with a complete past and driven by its own controls, at "
        "temperature " + fixed(eval.options.temperature, 2) + ", " + std::to_string(eval.options.seeds) +
        " seed(s): a clip passes with bone-length RMSE under " + fixed(l.bone_rmse_m * 100, 1) +
        " cm, footsteps per second within ±" + fixed(l.footstep_ratio * 100, 0) +
        " % of the clip's own, and no divergence. Constant commands: " + fixed(l.constant_seconds, 0) +
        " s from the model's seed; the hips' speed over the ground (1 s chords) within ±" +
        fixed(l.speed_ratio * 100, 0) + " % of the command.\n\n";
  md += "| model | walk clips passed | bone RMSE < limit | footsteps within limit | diverged | worst bone RMSE (mm) | "
        "footstep ratio range |\n|---|--:|--:|--:|--:|--:|--:|\n";
  for (const ModelWalkCheck& m : check.models) {
    int bones = 0, steps = 0, diverged = 0;
    double worst = 0, low = INFINITY, high = -INFINITY;
    for (const WalkClipCheck& c : m.clips) {
      bones += c.bones_ok, steps += c.steps_ok, diverged += c.diverged;
      worst = std::max(worst, c.bone_rmse_m);
      if (c.truth_steps_per_s > 0) {
        low = std::min(low, c.steps_per_s / c.truth_steps_per_s);
        high = std::max(high, c.steps_per_s / c.truth_steps_per_s);
      }
    }
    const std::string n = std::to_string(m.clips.size());
    md += "| " + eval.models[size_t(m.model)].name + " | " + std::to_string(m.passed_clips()) + " / " + n + " | " +
          std::to_string(bones) + " / " + n + " | " + std::to_string(steps) + " / " + n + " | " +
          std::to_string(diverged) + " | " + fixed(worst * 1000, 1) + " | " +
          (std::isfinite(low) ? fixed(low, 2) + " – " + fixed(high, 2) : "—") + " |\n";
  }
  md += "\n| model | command | seed | hips speed (m/s) | commanded (m/s) | within limit | diverged at |\n"
        "|---|---|--:|--:|--:|--:|--:|\n";
  for (const ModelWalkCheck& m : check.models)
    for (const ConstantRun& r : m.constants)
      md += "| " + eval.models[size_t(m.model)].name + " | " + r.command.name + " (" + fixed(r.command.forward_mps, 1) +
            ", " + fixed(r.command.sideways_mps, 1) + ", " + fixed(r.command.turn_dps, 0) + "°/s) | " +
            std::to_string(r.seed) + " | " + fixed(r.hips_speed_mps, 2) + " | " +
            fixed(std::hypot(r.command.forward_mps, r.command.sideways_mps), 2) + " | " + mark(r.speed_ok) + " | " +
            (r.diverged_at >= 0 ? std::to_string(r.diverged_at) : "—") + " |\n";
  std::vector<std::string> failing;
  for (const ModelWalkCheck& m : check.models)
    for (const WalkClipCheck& c : m.clips)
      if (!c.passed())
        failing.push_back(eval.models[size_t(m.model)].name + " `" + eval.clips[size_t(c.clip)].name + "` seed " +
                          std::to_string(c.seed) + ": " + fixed(c.bone_rmse_m * 1000, 1) + " mm, " +
                          fixed(c.steps_per_s, 2) + " vs " + fixed(c.truth_steps_per_s, 2) + " steps/s" +
                          (c.diverged ? ", diverged" : ""));
  md += "\n" + std::string(check.all_passed() ? "Every check passed.\n" : "Failing clips:\n\n");
  for (const std::string& f : failing) md += "- " + f + "\n";
  return md + "\n";
}

nlohmann::json walk_check_json(const Evaluation& eval, const WalkCheck& check) {
  const WalkLimits& l = check.limits;
  nlohmann::json j = {{"limits",
                       {{"bone_rmse_m", l.bone_rmse_m}, {"footstep_ratio", l.footstep_ratio},
                        {"speed_ratio", l.speed_ratio}, {"constant_seconds", l.constant_seconds}}},
                      {"all_passed", check.all_passed()},
                      {"models", nlohmann::json::array()}};
  for (const ModelWalkCheck& m : check.models) {
    nlohmann::json clips = nlohmann::json::array(), constants = nlohmann::json::array();
    for (const WalkClipCheck& c : m.clips)
      clips.push_back({{"clip", eval.clips[size_t(c.clip)].name}, {"seed", c.seed}, {"bone_rmse_m", c.bone_rmse_m},
                       {"steps_per_s", c.steps_per_s}, {"truth_steps_per_s", c.truth_steps_per_s},
                       {"diverged", c.diverged}, {"passed", c.passed()}});
    for (const ConstantRun& r : m.constants)
      constants.push_back({{"command", r.command.name}, {"forward_mps", r.command.forward_mps},
                           {"sideways_mps", r.command.sideways_mps}, {"turn_dps", r.command.turn_dps},
                           {"seed", r.seed}, {"hips_speed_mps", r.hips_speed_mps}, {"diverged_at", r.diverged_at},
                           {"passed", r.passed()}});
    j["models"].push_back({{"name", eval.models[size_t(m.model)].name}, {"passed_clips", m.passed_clips()},
                           {"clips", clips}, {"passed_constants", m.passed_constants()}, {"constants", constants}});
  }
  return j;
}

}  // namespace flow
