// test_augment.cpp — mirroring and time reversal are exact for the feature conventions.
#include "flow/core/error.h"
#include "flow/motion/augment.h"
#include "flow/motion/synthetic_walk.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace flow;

namespace {

float max_abs_diff(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) { return (a - b).cwiseAbs().maxCoeff(); }

Features turning_walk_features() {
  flow::WalkOptions o;
  o.turn_dps = 35;
  o.seconds = 8;
  return to_features(flow::synthetic_walk(o).clip);
}

// Reflects world markers about the vertical plane through the root `s` along its heading.
Eigen::MatrixXf reflect_about(const Eigen::MatrixXf& markers, const RootState& s) {
  const Eigen::Vector3f left(std::cos(s.heading), 0, -std::sin(s.heading));  // the plane's normal
  const Eigen::Vector3f origin(s.x, 0, s.z);
  Eigen::MatrixXf out(markers.rows(), markers.cols());
  for (int t = 0; t < markers.cols(); ++t)
    for (int j = 0; j < kMarkers; ++j) {
      const Eigen::Vector3f p = markers.block<3, 1>(3 * kMirror[j], t);
      out.block<3, 1>(3 * j, t) = p - 2 * left.dot(p - origin) * left;
    }
  return out;
}

}  // namespace

TEST_CASE("mirroring swaps sides and negates the lateral axis and controls", "[augment]") {
  const Features f = turning_walk_features();
  const Features m = mirror(f);
  for (int t = 0; t < f.frames(); t += 7) {
    CHECK(m.poses(3 * RShoulder, t) == -f.poses(3 * LShoulder, t));
    CHECK(m.poses(3 * RShoulder + 1, t) == f.poses(3 * LShoulder + 1, t));
    CHECK(m.poses(3 * Head + 2, t) == f.poses(3 * Head + 2, t));
    CHECK(m.controls(0, t) == f.controls(0, t));
    CHECK(m.controls(1, t) == -f.controls(1, t));
    CHECK(m.controls(2, t) == -f.controls(2, t));
  }
}

TEST_CASE("mirroring twice and reversing twice are identities", "[augment]") {
  const Features f = turning_walk_features();
  const Features mm = mirror(mirror(f));
  CHECK(mm.poses == f.poses);
  CHECK(mm.controls == f.controls);
  const Features rr = time_reverse(time_reverse(f));
  CHECK(rr.poses == f.poses);
  CHECK(max_abs_diff(rr.controls, f.controls) < 1e-6f);
  CHECK(rr.start.x == Approx(f.start.x).margin(1e-4));
  CHECK(rr.start.z == Approx(f.start.z).margin(1e-4));
  CHECK(rr.start.heading == Approx(f.start.heading).margin(1e-5));

  const Clip clip = to_world(f);
  CHECK(mirror_x(mirror_x(clip)).markers == clip.markers);
  CHECK(time_reverse(time_reverse(clip)).markers == clip.markers);
}

TEST_CASE("to_world of reversed features is the time-reversed world clip", "[augment]") {
  const Features f = turning_walk_features();
  const Clip forward = to_world(f);
  const Features r = time_reverse(f);
  const Clip backward = to_world(r);
  CHECK(max_abs_diff(backward.markers, forward.markers.rowwise().reverse()) < 1e-3f);
  // The reversed walk moves backwards: negative forward control, opposite turn.
  CHECK(r.controls.row(0).maxCoeff() < 0);
  CHECK(r.controls(2, 5) == Approx(-f.controls(2, f.frames() - 5)));
  CHECK(r.controls.col(0) == r.controls.col(1));
}

TEST_CASE("reversal commutes with feature extraction (the smoothing is symmetric)", "[augment]") {
  flow::WalkOptions o;
  o.turn_dps = -20;
  const Clip clip = flow::synthetic_walk(o).clip;
  const Features a = time_reverse(to_features(clip));
  const Features b = to_features(time_reverse(clip));
  CHECK(max_abs_diff(a.poses, b.poses) < 1e-4f);
  CHECK(max_abs_diff(a.controls, b.controls) < 1e-5f);
}

TEST_CASE("to_world of mirrored features reflects the world clip about the initial root plane", "[augment]") {
  const Features f = turning_walk_features();
  const Clip world = to_world(f);
  const Clip mirrored = to_world(mirror(f));
  CHECK(max_abs_diff(mirrored.markers, reflect_about(world.markers, f.start)) < 1e-3f);
}

TEST_CASE("world mirroring about x = 0 matches feature mirroring", "[augment]") {
  flow::WalkOptions o;
  o.turn_dps = 30;
  const Clip clip = flow::synthetic_walk(o).clip;
  const Clip m = mirror_x(clip);
  CHECK(m.markers(3 * LHeel, 3) == -clip.markers(3 * RHeel, 3));
  CHECK(m.markers(3 * LHeel + 2, 3) == clip.markers(3 * RHeel + 2, 3));
  const Features a = mirror(to_features(clip)), b = to_features(m);
  CHECK(max_abs_diff(a.poses, b.poses) < 1e-4f);
  CHECK(max_abs_diff(a.controls, b.controls) < 1e-5f);
  CHECK(b.start.heading == Approx(-a.start.heading).margin(1e-5));
}

TEST_CASE("augmenting malformed features is an error", "[augment]") {
  Features f = turning_walk_features();
  f.poses = f.poses.topRows(10).eval();  // eval: assigning a block of itself would read freed memory
  CHECK_THROWS_AS(mirror(f), Error);
  Features g = turning_walk_features();
  g.controls = g.controls.topRows(2).eval();
  CHECK_THROWS_AS(time_reverse(g), Error);
}
