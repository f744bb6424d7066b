// test_driven.cpp — the driven block: gait measures on a procedural walk, and the study on a
// shipped model over a short course, per seed and mode.
#include "flow/eval/driven.h"
#include "flow/model/model_file.h"
#include "tests/generated_walk.h"

#include <catch2/catch.hpp>

#include <cmath>

namespace {

// A walk on a straight line at `speed`: the hips glide, each heel alternates a stance that slides
// at `slide_mps` on the floor and a swing lifted 10 cm; `cadence` heel contacts a second, both heels.
flow::Clip procedural_walk(float speed, float cadence, float slide_mps, float seconds = 8, float fps = 20) {
  flow::Clip clip;
  clip.fps = fps;
  const int frames = int(seconds * fps);
  clip.markers = Eigen::MatrixXf::Zero(flow::kPoseDim, frames);
  const float stride_s = 2 / cadence;  // one heel's cycle: a stance and a swing of equal length
  for (int t = 0; t < frames; ++t) {
    const float time = t / fps;
    const float hips = speed * time;
    clip.markers(3 * flow::Hip + 1, t) = 0.95f;
    clip.markers(3 * flow::Hip + 2, t) = hips;
    for (int side = 0; side < 2; ++side) {
      const int heel = side == 0 ? flow::LHeel : flow::RHeel;
      const float phase = std::fmod(time / stride_s + 0.5f * side, 1.0f);
      const float cycle_start = (std::floor(time / stride_s + 0.5f * side) - 0.5f * side) * stride_s;
      // Stance for the first half: planted where the hips were at the cycle's start (plus the slide).
      const float planted = speed * cycle_start + slide_mps * (time - cycle_start);
      float z, y;
      if (phase < 0.5f) {
        z = planted;
        y = 0.08f;
      } else {  // swing: from the stance's end to the next stance's start, lifted
        const float lift = (phase - 0.5f) * 2;
        const float from = speed * cycle_start + slide_mps * stride_s / 2, to = speed * (cycle_start + stride_s);
        z = from + (to - from) * lift;
        y = 0.08f + 0.1f * std::sin(float(M_PI) * lift);
      }
      clip.markers(3 * heel + 0, t) = side == 0 ? 0.1f : -0.1f;
      clip.markers(3 * heel + 1, t) = y;
      clip.markers(3 * heel + 2, t) = z;
    }
  }
  return clip;
}

}  // namespace

TEST_CASE("driven: gait measures read a procedural walk's cadence, step, speed and slide", "[eval][driven]") {
  const flow::Clip still_feet = procedural_walk(1.2f, 2.0f, 0.0f);
  const flow::GaitMeasure g = flow::measure_gait({&still_feet});
  REQUIRE(g.has_contacts());
  CHECK(g.cadence_hz == Approx(2.0).epsilon(0.15));
  CHECK(g.hips_mps == Approx(1.2).epsilon(0.02));
  CHECK(g.step_m == Approx(0.6).epsilon(0.15));
  CHECK(g.skate_mps < 0.01);
  const flow::Clip sliding = procedural_walk(1.2f, 2.0f, 0.2f);
  CHECK(flow::measure_gait({&sliding}).skate_mps == Approx(0.2).epsilon(0.1));
  // Two clips pool their contact frames.
  CHECK(flow::measure_gait({&still_feet, &sliding}).contact_frames == g.contact_frames * 2);
}

TEST_CASE("driven: every model, course span and mode measured, deterministic per seed", "[eval][driven]") {
  const std::string path = testgen::shipped_model("stmg-robust");
  REQUIRE_FALSE(path.empty());  // shipped in the repository
  flow::Evaluation eval;
  eval.threads = 2;
  eval.models.push_back({"stmg-robust", path, flow::load_model(path)});
  eval.fps = eval.models[0].model.fps;
  for (float speed : {1.0f, 1.3f, 1.5f}) {  // the data's walks at three speeds, one run
    flow::EvalClip c;
    c.name = "x_walk_" + std::to_string(int(speed * 10));
    c.world = procedural_walk(speed, 1.8f + 0.2f * (speed - 1), 0.05f);
    eval.clips.push_back(std::move(c));
  }
  flow::EvalClip run;
  run.name = "x_run_1";
  run.world = procedural_walk(2.8f, 2.6f, 0.1f);
  eval.clips.push_back(std::move(run));

  flow::DrivenOptions o;
  o.seeds = 2;
  o.min_reference = 1;
  o.courses = {{{{4, 1.3f, 0}}, {{"walk 1.3", 1, 4, false, 1.3f, 0}}},
               {{{2, 1.3f, 0}, {2, 3.0f, 0}}, {{"to a run", 2.5f, 4, true, 3.0f, 0}}}};
  const flow::DrivenStudy a = flow::run_driven(eval, o);
  REQUIRE(a.rows.size() == 2 * std::size(flow::kDrivenModes));
  CHECK(a.references[0][0].clips == std::vector<int>{1});  // the walk nearest 1.3 m/s
  CHECK(a.references[1][0].clips == std::vector<int>{3});  // the run
  for (const flow::DrivenRow& r : a.rows) {
    CHECK(r.runs == 2);
    CHECK(r.gait.hips_mps > 0.5);                                                 // it walks
    CHECK(r.reference_skate == Approx(r.course == 0 ? 0.05 : 0.1).epsilon(0.3));  // the walk's or the run's slide
  }
  // The same seeds give the same frames; root motion gives other ones.
  const flow::DrivenStudy b = flow::run_driven(eval, o);
  const flow::DrivenRow* integrated = a.find(0, 0, 0, flow::DrivenMode::Integrated);
  const flow::DrivenRow* follow = a.find(0, 0, 0, flow::DrivenMode::Follow);
  REQUIRE(integrated);
  REQUIRE(follow);
  CHECK(b.find(0, 0, 0, flow::DrivenMode::Integrated)->gait.skate_mps == integrated->gait.skate_mps);
  CHECK(b.find(0, 0, 0, flow::DrivenMode::Follow)->gait.hips_mps == follow->gait.hips_mps);
  CHECK(follow->gait.hips_mps != integrated->gait.hips_mps);

  // The report: a row without contacts reads "no contacts", never a skating number.
  flow::DrivenStudy none = a;
  for (flow::DrivenRow& r : none.rows) r.gait.contact_frames = 0;
  const std::string md = flow::driven_markdown(eval, none);
  CHECK(md.find("no contacts") != std::string::npos);
  CHECK(md.find("× ·") == std::string::npos);
  const nlohmann::json j = flow::driven_json(eval, a);
  CHECK(j.at("rows").size() == a.rows.size());
  CHECK(j.at("spans").at(1).at("gait") == "run");
}
