// test_walk_check.cpp — the walk check (flow/eval/walk_check.h): the hips' ground speed, constant-command
// runs, and the pass/fail bookkeeping over an evaluation's complete-generation rows.
#include "flow/eval/report.h"
#include "flow/eval/walk_check.h"
#include "flow/model/development_model.h"
#include "flow/motion/synthetic_walk.h"

#include <catch2/catch.hpp>

#include <cmath>

namespace {

// Hips on a circle of radius r at angular rate w (rad/s), swaying sideways by 3 cm at 2 Hz.
Eigen::MatrixXf circling_hips(double radius, double rate, double seconds, float fps) {
  const int n = int(seconds * fps);
  Eigen::MatrixXf world = Eigen::MatrixXf::Zero(flow::kPoseDim, n);
  for (int t = 0; t < n; ++t) {
    const double a = rate * t / fps, sway = 0.03 * std::sin(2 * M_PI * 2.0 * t / fps);
    world(0, t) = float((radius + sway) * std::cos(a));
    world(1, t) = 0.9f;
    world(2, t) = float((radius + sway) * std::sin(a));
  }
  return world;
}

}  // namespace

TEST_CASE("walk check: the hips' ground speed ignores height and averages out sway", "[walkcheck]") {
  // 1.2 m/s at 30°/s: radius 1.2 / (π/6).
  const double rate = M_PI / 6, radius = 1.2 / rate;
  CHECK(flow::hips_ground_speed(circling_hips(radius, rate, 60, 20), 20) == Approx(1.2).epsilon(0.02));
  CHECK(flow::hips_ground_speed(circling_hips(radius, 0, 60, 20), 20) < 0.03);         // standing still
  CHECK(flow::hips_ground_speed(Eigen::MatrixXf::Zero(flow::kPoseDim, 10), 20) == 0);  // shorter than a chord
}

TEST_CASE("walk check: a constant command run measures the generated hips against the command", "[walkcheck]") {
  const flow::FlowModel model = flow::make_development_model(flow::Variant::STMG, 5, flow::small_hyperparameters());
  for (const flow::ConstantCommand& command : flow::constant_commands()) {
    INFO(command.name);
    const flow::ConstantRun run = flow::run_constant(model, command, 20, 0, 0.5f);
    CHECK(run.diverged_at < 0);
    // The root follows the controls; the hips ride on it, give or take the model's pose noise.
    CHECK(run.hips_speed_mps == Approx(command.forward_mps).epsilon(0.1));
    CHECK(run.passed());
    flow::WalkLimits strict;
    strict.speed_ratio = 1e-6;
    CHECK_FALSE(flow::run_constant(model, command, 20, 0, 0.5f, strict).passed());
  }
  // Determinism: the same seed, the same run; another seed, another.
  const auto& circle = flow::constant_commands()[1];
  CHECK(flow::run_constant(model, circle, 5, 3, 1.0f).hips_speed_mps ==
        flow::run_constant(model, circle, 5, 3, 1.0f).hips_speed_mps);
  CHECK(flow::run_constant(model, circle, 5, 3, 1.0f).hips_speed_mps !=
        flow::run_constant(model, circle, 5, 4, 1.0f).hips_speed_mps);
}

TEST_CASE("walk check: clips pass or fail on bone RMSE, footstep rate, skating and divergence", "[walkcheck]") {
  flow::Evaluation eval;
  eval.options.seeds = 1;
  eval.options.temperature = 0.5f;
  eval.models.push_back({"STMG", "stmg.safetensors",
                         flow::make_development_model(flow::Variant::STMG, 5, flow::small_hyperparameters())});
  for (const char* name : {"dataset-2_walk_normal_024", "dataset-2_run_normal_001", "dataset-2_walk_happy_010",
                           "dataset-2_walk_tired_003", "dataset-2_walk_proud_003"})
    eval.clips.push_back({name, {}, {}, {}});
  const auto score = [](double rmse, int steps, int diverged_at, float skate = 0.05f) {
    flow::ClipScore s;
    s.skate.speeds = {skate, skate, skate};  // three heel contact frames at this speed
    s.skate.contacts = 1;
    s.bones.rmse = rmse;
    s.steps.f_est = steps;
    s.steps.seconds = 10;
    s.diverged_at = diverged_at;
    return s;
  };
  flow::Row truth, generated;
  truth.spec = {flow::Task::GroundTruth, -1, 0, flow::FillMode::Reverse, false, "gt"};
  truth.seeds = {{score(0.0003, 20, -1), score(0.0003, 30, -1), score(0.0003, 20, -1), score(0.0003, 20, -1),
                  score(0.0003, 20, -1)}};
  generated.spec = {flow::Task::Generation, 0, 0, flow::FillMode::Reverse, false, "generation/STMG/complete"};
  // walk 024 passes (skating 1.4x); run 001 is no walk (ignored); happy 010 steps too often; tired 003
  // diverged; proud 003 skates at 4x the clip's own.
  generated.seeds = {{score(0.012, 25, -1, 0.07f), score(0.5, 1, 40), score(0.012, 27, -1), score(0.012, 20, 60),
                      score(0.012, 20, -1, 0.2f)}};
  eval.rows = {truth, generated};

  flow::WalkLimits limits;
  limits.constant_seconds = 5;
  const flow::WalkCheck check = flow::check_walks(eval, limits);
  CHECK(check.walk_clips == std::vector<int>{0, 2, 3, 4});
  REQUIRE(check.models.size() == 1);
  const flow::ModelWalkCheck& m = check.models[0];
  REQUIRE(m.clips.size() == 4);
  CHECK(m.clips[0].passed());
  CHECK(m.clips[0].steps_per_s == Approx(2.5));
  CHECK(m.clips[0].truth_steps_per_s == Approx(2.0));
  CHECK_FALSE(m.clips[1].steps_ok);  // 2.7 vs 2.0: +35 %
  CHECK(m.clips[1].bones_ok);
  CHECK(m.clips[2].diverged);
  CHECK(m.clips[0].skate_ok);
  CHECK(m.clips[3].bones_ok);
  CHECK(m.clips[3].steps_ok);
  CHECK_FALSE(m.clips[3].skate_ok);
  CHECK_FALSE(m.clips[3].passed());
  CHECK(m.clips[3].skate_mps == Approx(0.2));
  CHECK(m.passed_clips() == 1);
  CHECK(m.constants.size() == flow::constant_commands().size());
  CHECK_FALSE(check.all_passed());

  const std::string md = flow::walk_check_markdown(eval, check);
  CHECK(md.find("## Walk check") != std::string::npos);
  CHECK(md.find("| STMG | 1 / 4 |") != std::string::npos);
  CHECK(md.find("dataset-2_walk_happy_010") != std::string::npos);
  CHECK(md.find("dataset-2_run_normal_001") == std::string::npos);
  const nlohmann::json j = flow::walk_check_json(eval, check);
  CHECK(j["models"][0]["passed_clips"] == 1);
  CHECK(j["all_passed"] == false);

  eval.rows.pop_back();
  CHECK_THROWS_WITH(flow::check_walks(eval, limits), Catch::Contains("no complete-input generation row"));
}
