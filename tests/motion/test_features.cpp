// test_features.cpp — world <-> body-frame features, controls and their integration.
#include "flow/core/error.h"
#include "flow/exchange/clip_io.h"
#include "flow/motion/features.h"
#include "flow/motion/synthetic_walk.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <limits>

using namespace flow;

namespace {

float max_abs_diff(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) { return (a - b).cwiseAbs().maxCoeff(); }

}  // namespace

TEST_CASE("integrate_controls follows the documented axes", "[features]") {
  Eigen::MatrixXf c = Eigen::MatrixXf::Zero(3, 4);
  c.col(1) << 1, 0, 0;                             // one metre forward, facing +z
  c.col(2) << 0, 0, static_cast<float>(M_PI / 2);  // turn to face +x
  c.col(3) << 1, 0.5f, 0;                          // forward along +x, sideways (left) toward -z
  const auto s = integrate_controls({2, 3, 0}, c);
  REQUIRE(s.size() == 4);
  CHECK(s[1].x == Approx(2));
  CHECK(s[1].z == Approx(4));
  CHECK(s[2].heading == Approx(M_PI / 2));
  CHECK(s[3].x == Approx(3));
  CHECK(s[3].z == Approx(3.5));
}

TEST_CASE("a straight walk gives constant forward controls and no turn", "[features]") {
  flow::WalkOptions o;
  o.sway_m = 0;
  const flow::Walk walk = flow::synthetic_walk(o);
  const Features f = to_features(walk.clip);
  REQUIRE(f.frames() == walk.clip.frames());
  CHECK(f.start.x == Approx(o.x0).margin(1e-4));
  CHECK(f.start.z == Approx(o.z0).margin(1e-4));
  CHECK(f.start.heading == Approx(o.heading0).margin(1e-4));
  for (int t = 0; t < f.frames(); ++t) {
    CHECK(f.controls(0, t) == Approx(o.speed / o.fps).margin(1e-5));
    CHECK(f.controls(1, t) == Approx(0).margin(1e-5));
    CHECK(f.controls(2, t) == Approx(0).margin(1e-5));
    // The Hip sits above the root; the left shoulder is at +x, the head leans forward (+z).
    CHECK(f.poses(3 * Hip, t) == Approx(0).margin(1e-4));
    CHECK(f.poses(3 * Hip + 1, t) == Approx(0.95f));
    CHECK(f.poses(3 * LShoulder, t) == Approx(0.18f).margin(1e-4));
    CHECK(f.poses(3 * Head + 2, t) == Approx(0.05f).margin(1e-4));
  }
}

TEST_CASE("a turning walk: the turn control is the heading rate, the root follows the arc", "[features]") {
  flow::WalkOptions o;
  o.turn_dps = 40;
  o.seconds = 8;
  o.sway_m = 0;
  const flow::Walk walk = flow::synthetic_walk(o);
  const Features f = to_features(walk.clip);
  const auto root = integrate_controls(f.start, f.controls);
  const float turn = static_cast<float>(o.turn_dps * M_PI / 180 / o.fps);
  for (int t = 1; t < f.frames(); ++t) CHECK(f.controls(2, t) == Approx(turn).margin(2e-4));
  for (int t = 0; t < f.frames(); t += 10) {  // smoothing shrinks the 1.9 m arc by about 5 mm
    CHECK(std::hypot(root[t].x - walk.path[t].x, root[t].z - walk.path[t].z) < 0.007);
    CHECK(std::remainder(root[t].heading - walk.path[t].heading, 2 * M_PI) == Approx(0).margin(0.01));
  }
}

TEST_CASE("world -> features -> world round trip within 1 mm on a synthetic walk", "[features]") {
  flow::WalkOptions o;
  o.turn_dps = -25;
  o.seconds = 20;
  const Clip clip = flow::synthetic_walk(o).clip;
  const Clip back = to_world(to_features(clip));
  REQUIRE(back.frames() == clip.frames());
  CHECK(max_abs_diff(back.markers, clip.markers) < 1e-3f);
  CHECK(back.controls.cols() == clip.frames());
  CHECK(back.fps == clip.fps);
}

TEST_CASE("features do not depend on where the walk starts or which way it faces", "[features]") {
  flow::WalkOptions a, b;
  a.turn_dps = b.turn_dps = 15;
  b.x0 = -4;
  b.z0 = 7;
  b.heading0 = a.heading0 + 2.0;
  const Features fa = to_features(flow::synthetic_walk(a).clip);
  const Features fb = to_features(flow::synthetic_walk(b).clip);
  CHECK(max_abs_diff(fa.poses, fb.poses) < 1e-4f);
  CHECK(max_abs_diff(fa.controls, fb.controls) < 1e-5f);
  CHECK(fb.start.heading - fa.start.heading == Approx(2.0).margin(1e-4));
}

TEST_CASE("smoothing_s 0 puts the root exactly under the Hip", "[features]") {
  const Clip clip = flow::synthetic_walk().clip;
  const Features f = to_features(clip, FeatureOptions{0.0f});
  for (int t = 0; t < f.frames(); ++t) {
    CHECK(f.poses(3 * Hip, t) == Approx(0).margin(1e-5));
    CHECK(f.poses(3 * Hip + 2, t) == Approx(0).margin(1e-5));
  }
}

TEST_CASE("controls_from_rates converts physical rates to per-frame units", "[features]") {
  const Eigen::Vector3f c = controls_from_rates(1.2f, -0.4f, 90.0f, 20.0f);
  CHECK(c[0] == Approx(0.06f));
  CHECK(c[1] == Approx(-0.02f));
  CHECK(c[2] == Approx(M_PI / 40));
  CHECK_THROWS_AS(controls_from_rates(1, 0, 0, 0), Error);
}

TEST_CASE("degenerate input is an error, not a crash", "[features]") {
  Clip clip = flow::synthetic_walk().clip;
  Clip empty;
  empty.markers.resize(kPoseDim, 0);
  CHECK_THROWS_AS(to_features(empty), Error);
  Clip one = clip;
  one.markers = clip.markers.leftCols(1);
  CHECK_THROWS_AS(to_features(one), Error);
  Clip nan = clip;
  nan.markers(5, 7) = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS(to_features(nan), Error);
  Clip rows = clip;
  rows.markers = clip.markers.topRows(60);
  CHECK_THROWS_AS(to_features(rows), Error);
  Clip flat = clip;  // every marker at one point: no facing direction anywhere
  flat.markers.setZero();
  CHECK_THROWS_AS(to_features(flat), Error);

  Features f = to_features(clip);
  Features short_controls = f;
  short_controls.controls = f.controls.leftCols(3);
  CHECK_THROWS_AS(to_world(short_controls), Error);
  Features bad = f;
  bad.controls(2, 4) = std::numeric_limits<float>::infinity();
  CHECK_THROWS_AS(to_world(bad), Error);
  CHECK_THROWS_AS(integrate_controls({}, Eigen::MatrixXf::Zero(2, 5)), Error);
}

TEST_CASE("round trip within 1 mm on real Bandai and CMU clips", "[features][data]") {
  REQUIRE_SHARED_DATA();
  for (const std::string& path : {testdata::bandai_clip("dataset-2_walk_normal_001"),
                                  testdata::bandai_clip("dataset-2_walk-turn-left_masculine_003"),
                                  testdata::bandai_clip("dataset-2_run_youthful_010"), testdata::cmu_clip("02_01")}) {
    INFO(path);
    REQUIRE(std::filesystem::exists(path));
    const Clip clip = load_clip(path);
    const Features f = to_features(clip);
    CHECK(max_abs_diff(to_world(f).markers, clip.markers) < 1e-3f);
    CHECK(f.poses.row(3 * Hip + 1).minCoeff() > 0.5f);  // the Hip stays at hip height in the body frame
  }
}
