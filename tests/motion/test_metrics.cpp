// test_metrics.cpp — footstep and bone-length analysis, the windowed form and `flowstep metrics`.
#include "flow/core/error.h"
#include "flow/exchange/clip_io.h"
#include "flow/motion/metrics.h"
#include "flow/motion/synthetic_walk.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

using namespace flow;

namespace {

// Stances of at least the options' minimum footstep duration.
int true_footsteps(const flow::Walk& w, const FootstepOptions& o) {
  const int min_frames = std::max(1, static_cast<int>(std::ceil(o.min_step_s * w.clip.fps - 1e-4)));
  return flow::count_stances(w.contact[0], min_frames) + flow::count_stances(w.contact[1], min_frames);
}

// The walk with a planted heel that jitters by up to `mm` millimetres per frame (capture noise).
flow::Walk jittery_walk(float mm) {
  flow::Walk w = flow::synthetic_walk();
  unsigned seed = 12345;
  auto noise = [&] {
    seed = seed * 1103515245u + 12345u;
    return ((seed >> 8) % 2001 / 1000.0f - 1.0f) * mm * 1e-3f;
  };
  for (int t = 0; t < w.clip.frames(); ++t)
    for (int side = 0; side < 2; ++side)
      if (w.contact[side][t]) {
        const int heel = side == 0 ? LHeel : RHeel;
        w.clip.markers(3 * heel, t) += noise();
        w.clip.markers(3 * heel + 2, t) += noise();
      }
  return w;
}

// A still pose whose LHandIndex bone (a leaf) breathes by +-amplitude over whole periods.
Clip breathing_bone_clip(float amplitude, int frames) {
  const Clip walk = flow::synthetic_walk().clip;
  Clip clip;
  clip.markers = walk.markers.col(0).replicate(1, frames);
  const Eigen::Vector3f hand = marker_at(clip.markers, 0, LHand);
  const Eigen::Vector3f dir = (marker_at(clip.markers, 0, LHandIndex) - hand).normalized();
  for (int t = 0; t < frames; ++t)
    clip.markers.block<3, 1>(3 * LHandIndex, t) += amplitude * std::sin(2 * M_PI * t / frames) * dir;
  return clip;
}

std::string run_cli(const std::string& args, int* status) {
  const std::string out = testdata::temp_dir() + "/metrics.out";
  *status = std::system((std::string(FLOWSTEP_EXE) + " " + args + " >" + out + " 2>&1").c_str());
  std::ifstream in(out);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

TEST_CASE("horizontal speed ignores vertical motion", "[metrics]") {
  Eigen::MatrixXf m = Eigen::MatrixXf::Zero(kPoseDim, 5);
  for (int t = 0; t < 5; ++t) {
    m(3 * LHeel, t) = 0.1f * t;        // 2 m/s at 20 fps along x
    m(3 * LHeel + 1, t) = 0.5f * t;    // and climbing fast
    m(3 * RHeel + 2, t) = -0.05f * t;  // 1 m/s along -z
  }
  const auto left = horizontal_speed(m, LHeel, 20), right = horizontal_speed(m, RHeel, 20);
  for (int t = 0; t < 5; ++t) {
    CHECK(left[t] == Approx(2.0f));
    CHECK(right[t] == Approx(1.0f));
  }
}

TEST_CASE("a clean synthetic walk: every definition finds the true footsteps", "[metrics]") {
  const flow::Walk w = flow::synthetic_walk();
  // Swept to 1 m/s: this stick figure's swing peaks at 4.9 m/s (a recorded walk's at ~3.5), so the
  // default sweep to 4 m/s reaches into its swings and counts their slow ends as extra runs.
  for (FootstepOptions o : {FootstepOptions{}, FootstepOptions::literal()}) {
    o.vtol_max = 1.0f;
    const int truth = true_footsteps(w, o);
    REQUIRE(truth >= 10);
    const FootstepStats s = footstep_stats(w.clip, o);
    CHECK(s.f_est == truth);
    // 60% of the gait cycle, less the frame at each end whose central difference sees the swing.
    CHECK(s.mu == Approx(0.6 * 1.1 - 0.1).margin(0.06));
    CHECK(s.sigma < 0.15);
    CHECK(s.seconds == Approx(6.0));
    REQUIRE(s.curve.size() == 200);
    CHECK(s.curve.front().vtol == Approx(0.005f));
    CHECK(s.curve.back().vtol == Approx(1.0f));
    const auto first = std::find_if(s.curve.begin(), s.curve.end(), [&](auto& p) { return p.count >= 0.95 * s.f_est; });
    CHECK(first->vtol == s.vtol95);
  }
}

TEST_CASE("jittering stances fragment the literal count but not the robust one", "[metrics]") {
  const flow::Walk w = jittery_walk(1.5f);
  const FootstepStats robust = footstep_stats(w.clip);
  const FootstepStats literal = footstep_stats(w.clip, FootstepOptions::literal());
  // Where the tolerance crosses the noise level one stance may still split in two: within 10%.
  const int truth = true_footsteps(w, FootstepOptions{});
  CHECK(robust.f_est >= truth);
  CHECK(robust.f_est <= truth + 1);
  CHECK(robust.mu > 0.4);
  CHECK(literal.f_est > 2 * true_footsteps(w, FootstepOptions::literal()));
  CHECK(literal.mu < 0.2);
}

TEST_CASE("a standing clip has one footstep per heel", "[metrics]") {
  const Clip still = breathing_bone_clip(0.0f, 40);
  const FootstepStats s = footstep_stats(still);
  CHECK(s.f_est == 2);
  CHECK(s.vtol95 == Approx(0.005f));
  CHECK(s.mu == Approx(2.0));
  CHECK(s.sigma == Approx(0).margin(1e-9));
}

TEST_CASE("bone lengths: rigid bones have sigma 0, a breathing bone its RMS", "[metrics]") {
  const float a = 0.01f;
  const Clip clip = breathing_bone_clip(a, 40);
  const Eigen::MatrixXf lengths = bone_lengths(clip.markers);
  REQUIRE(lengths.rows() == kBones);
  REQUIRE(lengths.cols() == 40);
  const int index_bone = LHandIndex - 1;
  const BoneStats own = bone_stats(clip);
  REQUIRE(own.per_bone.size() == kBones);
  CHECK(own.per_bone[index_bone].name == "LHandIndex");
  CHECK(own.per_bone[index_bone].sigma == Approx(a / std::sqrt(2.0)).epsilon(1e-3));
  CHECK(own.per_bone[index_bone].rmse == Approx(a / std::sqrt(2.0)).epsilon(1e-3));
  CHECK(own.per_bone[0].sigma == Approx(0).margin(1e-6));
  CHECK(own.sigma == Approx(a / std::sqrt(2.0) / kBones).epsilon(1e-3));
  CHECK(own.rmse == Approx(a / std::sqrt(2.0 * kBones)).epsilon(1e-3));

  Eigen::VectorXf reference = mean_bone_lengths(clip);
  CHECK(reference[0] == Approx(lengths(0, 0)));
  reference.array() += 0.02f;  // every reference bone 2 cm longer
  const BoneStats vs = bone_stats(clip, reference);
  CHECK(vs.per_bone[0].rmse == Approx(0.02).epsilon(1e-3));
  CHECK(vs.per_bone[index_bone].rmse == Approx(std::sqrt(0.02 * 0.02 + a * a / 2.0)).epsilon(1e-3));
  CHECK(vs.sigma == Approx(own.sigma));
}

TEST_CASE("bad metric input is an error", "[metrics]") {
  Clip clip = flow::synthetic_walk().clip;
  FootstepOptions zero_step;
  zero_step.vtol_step = 0;
  CHECK_THROWS_AS(footstep_stats(clip, zero_step), Error);
  FootstepOptions upside_down;
  upside_down.vtol_max = 0.001f;
  CHECK_THROWS_AS(footstep_stats(clip, upside_down), Error);
  Clip one = clip;
  one.markers = clip.markers.leftCols(1);
  CHECK_THROWS_AS(footstep_stats(one), Error);
  Clip nan = clip;
  nan.markers(3 * LHeel, 4) = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS(footstep_stats(nan), Error);
  CHECK_THROWS_AS(bone_stats(nan), Error);
  CHECK_THROWS_AS(bone_stats(clip, Eigen::VectorXf::Ones(3)), Error);
  Clip empty;
  empty.markers.resize(kPoseDim, 0);
  CHECK_THROWS_AS(bone_stats(empty), Error);
  CHECK_THROWS_AS(make_footstep_window(0, 20), Error);
}

TEST_CASE("the windowed footstep analysis agrees with the batch one", "[metrics]") {
  flow::WalkOptions o;
  o.seconds = 12;
  const flow::Walk w = flow::synthetic_walk(o);
  FootstepWindow whole = make_footstep_window(20, o.fps), recent = make_footstep_window(4, o.fps);
  for (int t = 0; t < w.clip.frames(); ++t) {
    push_pose(whole, w.clip.markers.col(t).data());
    push_pose(recent, w.clip.markers.col(t).data());
    if (t % 20 == 0) analyze(recent);  // as the viewer would, every so often
  }
  const FootstepStats batch = footstep_stats(w.clip);
  const FootstepStats& all = analyze(whole);
  CHECK(std::abs(all.f_est - batch.f_est) <= 1);
  CHECK(all.mu == Approx(batch.mu).margin(0.05));
  const FootstepStats& last = analyze(recent);
  CHECK(last.seconds == Approx(4.0));
  CHECK(last.steps_per_second() == Approx(2 / 1.1).margin(0.5));
}

TEST_CASE("flowstep metrics prints the documented JSON", "[metrics][cli]") {
  const std::string clip_path = testdata::temp_dir() + "/walk.npz";
  save_clip_npz(clip_path, flow::synthetic_walk().clip);
  int status = 0;
  const std::string out = run_cli("metrics " + clip_path + " --reference " + clip_path, &status);
  REQUIRE(status == 0);
  const nlohmann::json j = nlohmann::json::parse(out);
  for (const char* key : {"f_est", "vtol95", "mu", "sigma", "curve"}) CHECK(j["footsteps"].contains(key));
  CHECK(j["footsteps"]["f_est"].get<int>() >= 10);
  CHECK(j["footsteps"]["curve"][0].size() == 2);
  CHECK(j["bones"]["per_bone"].size() == kBones);
  CHECK(j["bones"]["per_bone"][0]["name"] == "LHipJoint");
  CHECK(j["bones"]["rmse"].get<double>() >= 0);

  const nlohmann::json literal =
      nlohmann::json::parse(run_cli("metrics " + clip_path + " --literal --vtol-step 0.01", &status));
  CHECK(status == 0);
  CHECK(literal["footsteps"]["curve"].size() == 400);
}

TEST_CASE("flowstep metrics on bad input exits non-zero with one line", "[metrics][cli]") {
  int status = 0;
  std::string out = run_cli("metrics /nonexistent/clip.npz", &status);
  CHECK(status != 0);
  CHECK(std::count(out.begin(), out.end(), '\n') == 1);
  const std::string clip_path = testdata::temp_dir() + "/walk2.npz";
  save_clip_npz(clip_path, flow::synthetic_walk().clip);
  out = run_cli("metrics " + clip_path + " --vtol-step -1", &status);
  CHECK(status != 0);
  CHECK(std::count(out.begin(), out.end(), '\n') == 1);
}

TEST_CASE("Bandai walks: 1.6-2.2 footsteps per second, steps of 0.3-0.8 s", "[metrics][data]") {
  REQUIRE_SHARED_DATA();
  for (const char* name :
       {"dataset-2_walk_normal_001", "dataset-2_walk_masculine_005", "dataset-2_walk_youthful_010"}) {
    const Clip clip = load_clip(testdata::bandai_clip(name));  // 20 fps
    const FootstepStats s = footstep_stats(clip);
    const FootstepStats literal = footstep_stats(clip, FootstepOptions::literal());
    const BoneStats bones = bone_stats(clip);
    INFO(name << ": " << s.f_est << " steps in " << s.seconds << " s = " << s.steps_per_second() << "/s, mu " << s.mu
              << " s, sigma " << s.sigma << " s, vtol95 " << s.vtol95 << "; literal " << literal.f_est << " steps = "
              << literal.steps_per_second() << "/s, mu " << literal.mu << " s; bone sigma " << bones.sigma);
    CHECK(clip.fps == 20.0f);
    CHECK(s.steps_per_second() >= 1.6);
    CHECK(s.steps_per_second() <= 2.2);
    CHECK(s.mu >= 0.3);
    CHECK(s.mu <= 0.8);
    CHECK(bones.sigma < 0.005);
  }
}

TEST_CASE("flowstep metrics: a clip too short or too still gets a message in the JSON, not NaN", "[metrics][cli]") {
  int status = 0;
  flow::WalkOptions o;
  o.seconds = 0.5f;  // 10 frames
  const std::string short_path = testdata::temp_dir() + "/short.npz";
  save_clip_npz(short_path, flow::synthetic_walk(o).clip);
  nlohmann::json j = nlohmann::json::parse(run_cli("metrics " + short_path, &status));
  CHECK(status == 0);
  REQUIRE(j["footsteps"].contains("error"));
  CHECK(j["footsteps"]["error"].get<std::string>().rfind("too short", 0) == 0);
  CHECK(j["bones"]["rmse"].is_number());

  const std::string still_path = testdata::temp_dir() + "/still.npz";
  save_clip_npz(still_path, breathing_bone_clip(0.0f, 60));
  j = nlohmann::json::parse(run_cli("metrics " + still_path, &status));
  CHECK(status == 0);
  REQUIRE(j["footsteps"].contains("error"));
  CHECK(j["footsteps"]["error"].get<std::string>().rfind("too still", 0) == 0);
  // A still foot on the ground is planted: contacts, zero skating, numbers not NaN.
  CHECK(j["skating"]["heels"]["median_mps"].get<double>() == Approx(0).margin(1e-6));

  const std::string walk_path = testdata::temp_dir() + "/walk3.npz";
  o.seconds = 6;
  o.slide_mps = 0.43f;
  save_clip_npz(walk_path, flow::synthetic_walk(o).clip);
  j = nlohmann::json::parse(run_cli("metrics " + walk_path, &status));
  CHECK(status == 0);
  CHECK(j["footsteps"]["f_est"].get<int>() > 0);
  CHECK(j["skating"]["heels"]["median_mps"].get<double>() == Approx(0.43).epsilon(0.1));
  CHECK(j["skating"]["LToe"]["slide_cm"].get<double>() > 10);
}
