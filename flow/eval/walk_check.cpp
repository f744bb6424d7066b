#include "flow/eval/walk_check.h"

#include "flow/core/error.h"
#include "flow/model/generator.h"
#include "flow/motion/skeleton.h"

#include <cmath>

namespace flow {
namespace {

constexpr int kHip = 0;  // kMarkerNames[0]

const Row* complete_generation(const Evaluation& eval, int model) {
  for (const Row& row : eval.rows)
    if (row.spec.task == Task::Generation && row.spec.model == model && row.spec.config == 0) return &row;
  return nullptr;
}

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
    if (!row)
      throw Error("walk check: the evaluation has no complete-input generation row for " + eval.models[size_t(m)].name);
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
        w.steps_ok =
            w.truth_steps_per_s > 0 && std::abs(w.steps_per_s / w.truth_steps_per_s - 1.0) <= limits.footstep_ratio;
        const SkateStats skate = finish(score.skate), truth_skate = finish(truth.seeds.at(0)[size_t(c)].skate);
        w.skate_mps = skate.valid() ? skate.median_mps : NAN;
        w.truth_skate_mps = truth_skate.valid() ? truth_skate.median_mps : NAN;
        w.skate_ok = skate.valid() && truth_skate.valid() && w.skate_mps <= limits.skate_ratio * w.truth_skate_mps;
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

}  // namespace flow
