// test_path.cpp — paths: their JSON and its checks, the curve, and the look-ahead controller driving a
// kinematic root (the root moves exactly as commanded, or as a root that does not quite obey).
#include "flow/core/error.h"
#include "flow/motion/path.h"
#include "flow/motion/path_follow.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <random>

namespace {

// The issue's test course: a straight, a 90-degree corner, a stop, an S-bend at a run, a walk again.
flow::Path test_course() {
  return flow::parse_path(R"({"waypoints": [
    {"x": 0, "z": 0, "speed": 1.2}, {"x": 5, "z": 0, "speed": 1.2},
    {"x": 5, "z": 5, "speed": 1.2, "stop": 1.0},
    {"x": 8, "z": 7, "speed": 2.5}, {"x": 11, "z": 5, "speed": 2.5}, {"x": 14, "z": 7, "speed": 1.2},
    {"x": 17, "z": 7}]})",
                          "course.json");
}

std::string error_of(const std::string& json) {
  try {
    flow::parse_path(json, "p.json");
  } catch (const flow::Error& e) {
    return e.what();
  }
  return "";
}

struct Walk {
  Eigen::Matrix2Xd roots;
  std::vector<Eigen::Vector3f> controls;
  flow::PathFollower follower;
};

// Drives a root by the controller; `obey` scales the displacement the root really makes and `drift`
// adds a sideways slip per frame (metres), as a root that follows the feet rather than the command.
Walk drive(const flow::Path& path, float fps, double obey = 1.0, double drift = 0.0) {
  Walk walk{Eigen::Matrix2Xd(2, 0), {}, flow::make_follower(path)};
  flow::RootState root = flow::path_start(path);
  const int budget = flow::follow_frame_budget(path, fps);
  std::vector<Eigen::Vector2d> roots;
  while (!walk.follower.done && int(roots.size()) < budget) {
    Eigen::Vector3f c = flow::follow_step(walk.follower, root, fps);
    walk.controls.push_back(c);
    c[0] = float(c[0] * obey);
    c[1] = float(c[1] * obey + drift);
    root = flow::advance_root(root, c.data());
    roots.emplace_back(root.x, root.z);
  }
  walk.roots.resize(2, Eigen::Index(roots.size()));
  for (size_t t = 0; t < roots.size(); ++t) walk.roots.col(Eigen::Index(t)) = roots[t];
  return walk;
}

}  // namespace

TEST_CASE("path: the documented JSON loads, saves and loads back", "[path]") {
  const flow::Path path = test_course();
  REQUIRE(path.waypoints.size() == 7);
  CHECK(path.waypoints[2].stop_s == 1.0f);
  CHECK(path.waypoints[3].speed == 2.5f);
  const flow::Path again = flow::parse_path(flow::path_to_json(path), "again.json");
  REQUIRE(again.waypoints.size() == path.waypoints.size());
  for (size_t i = 0; i < path.waypoints.size(); ++i) {
    CHECK(again.waypoints[i].x == path.waypoints[i].x);
    CHECK(again.waypoints[i].speed == path.waypoints[i].speed);
    CHECK(again.waypoints[i].stop_s == path.waypoints[i].stop_s);
  }
  const std::string file = testdata::temp_dir() + "/course.json";
  flow::save_path(file, path);
  CHECK(flow::load_path(file).waypoints.size() == 7);
}

TEST_CASE("path: bad paths are refused on one line naming the file and the problem", "[path]") {
  const auto one_line = [](const std::string& e) { return !e.empty() && e.find('\n') == std::string::npos; };
  const std::string few = error_of(R"({"waypoints": [{"x": 0, "z": 0, "speed": 1}]})");
  CHECK(one_line(few));
  CHECK(few.find("p.json") != std::string::npos);
  CHECK(few.find("at least 2 waypoints") != std::string::npos);
  const std::string fast = error_of(R"({"waypoints": [{"x": 0, "z": 0, "speed": 9}, {"x": 1, "z": 0}]})");
  CHECK(fast.find("waypoint 0: speed 9") != std::string::npos);
  CHECK(error_of(R"({"waypoints": [{"x": 0, "z": 0, "speed": 0}, {"x": 1, "z": 0}]})").find("outside") !=
        std::string::npos);
  const std::string huge = error_of(R"({"waypoints": [{"x": 0, "z": 0, "speed": 1}, {"x": 1e999, "z": 0}]})");
  INFO(huge);
  CHECK((huge.find("not finite") != std::string::npos || huge.find("not valid JSON") != std::string::npos));
  CHECK(one_line(huge));
  CHECK(error_of(R"({"waypoints": [{"x": 0, "z": 0, "speed": 1}, {"x": 0, "z": 0}]})").find("less than") !=
        std::string::npos);
  CHECK(error_of(R"({"waypoints": [{"x": 0, "z": 0, "speed": 1}, {"x": 1}]})").find("needs \"x\" and \"z\"") !=
        std::string::npos);
  CHECK(error_of(R"({"waypoints": [{"x": 0, "y": 1, "z": 0, "speed": 1}, {"x": 1, "z": 0}]})").find("floor") !=
        std::string::npos);
  CHECK(error_of(R"({"waypoints": [{"x": 0, "z": 0, "spead": 1}, {"x": 1, "z": 0}]})").find("'spead'") !=
        std::string::npos);
  CHECK(error_of(R"({"waypoints": [{"x": "0", "z": 0, "speed": 1}, {"x": 1, "z": 0}]})").find("must be a number") !=
        std::string::npos);
  CHECK(error_of(R"({"waypoints": [{"x": 0, "z": 0, "speed": 1, "stop": -1}, {"x": 1, "z": 0}]})").find("stop") !=
        std::string::npos);
  CHECK(one_line(error_of("{\"waypoints\": [\n")));
  CHECK(error_of("[1, 2]").find("\"waypoints\" array") != std::string::npos);
  CHECK_THROWS_WITH(flow::load_path(testdata::temp_dir() + "/no-such-path.json"), Catch::Contains("no-such-path.json"));
}

TEST_CASE("path: the curve passes through every waypoint, continuous in arc length", "[path]") {
  const flow::Path path = test_course();
  const flow::PathCurve curve = flow::make_curve(path);
  REQUIRE(curve.waypoint_s.size() == path.waypoints.size());
  for (size_t i = 0; i < path.waypoints.size(); ++i) {
    const Eigen::Vector2d w(path.waypoints[i].x, path.waypoints[i].z);
    CHECK((flow::curve_point(curve, curve.waypoint_s[i]) - w).norm() < 1e-9);
  }
  for (size_t i = 1; i < curve.points.size(); ++i) REQUIRE((curve.points[i] - curve.points[i - 1]).norm() < 0.05);
  // The curve is no shorter than the polygon's chords and rounds the corner without a loop: it stays
  // within half a metre of the first two legs.
  CHECK(curve.length() > 5 + 5 + std::hypot(3, 2) * 3 + 3 - 1e-6);
  for (double s = 0; s < curve.waypoint_s[2]; s += 0.1) {
    const Eigen::Vector2d q = flow::curve_point(curve, s);
    REQUIRE(std::min(std::abs(q.y()), std::abs(q.x() - 5)) < 0.5);
  }
  // Projection finds the arc length of a point beside the curve.
  const Eigen::Vector2d t = flow::curve_tangent(curve, 2.0),
                        beside = flow::curve_point(curve, 2.0) + 0.3 * Eigen::Vector2d(-t.y(), t.x());
  CHECK(flow::closest_s(curve, beside, 0, curve.length()) == Approx(2.0).margin(0.02));
}

TEST_CASE("path follow: a kinematic root walks the test course on the path", "[path]") {
  const flow::Path path = test_course();
  const float fps = 20;
  const Walk walk = drive(path, fps);
  INFO("frames " << walk.roots.cols());
  REQUIRE(walk.follower.done);
  const flow::PathError error = flow::measure_path_error(path, walk.follower.curve, walk.roots);
  INFO("mean " << error.mean_m << " max " << error.max_m << " worst waypoint " << error.worst_waypoint << " at "
               << error.worst_waypoint_m);
  CHECK(error.mean_m < 0.05);
  CHECK(error.worst_waypoint_m < 0.15);
  // It ends at the last waypoint, standing.
  const Eigen::Vector2d end(17, 7);
  CHECK((walk.roots.rightCols(1) - end).norm() < 0.15);
  CHECK(walk.controls.back().head<2>().norm() * fps < 0.05);

  // The speeds: a walk on the first leg, a run in the S-bend, a stand at the stop.
  double fastest_walk = 0, fastest_run = 0;
  int standing = 0;
  const flow::PathCurve& curve = walk.follower.curve;
  for (Eigen::Index t = 0; t < walk.roots.cols(); ++t) {
    const double speed = double(walk.controls[size_t(t)].head<2>().norm()) * fps;
    const double s = flow::closest_s(curve, walk.roots.col(t), 0, curve.length());
    if (s < curve.waypoint_s[1]) fastest_walk = std::max(fastest_walk, speed);
    if (s > curve.waypoint_s[3] && s < curve.waypoint_s[4]) fastest_run = std::max(fastest_run, speed);
    if ((walk.roots.col(t) - Eigen::Vector2d(5, 5)).norm() < 0.2 && speed < 0.1) ++standing;
  }
  CHECK(fastest_walk == Approx(1.2).margin(0.05));
  CHECK(fastest_run > 2.3);
  CHECK(standing >= int(0.8 * fps));
  // Smooth: the commanded speed changes by less than 4 m/s^2 (a spring, never a step).
  for (size_t t = 1; t < walk.controls.size(); ++t)
    REQUIRE((walk.controls[t] - walk.controls[t - 1]).head<2>().norm() * fps * fps < 4.0);
}

TEST_CASE("path follow: it reads the actual root, so a root that slips still follows the path", "[path]") {
  const flow::Path path = test_course();
  // Forward movement 15 % short of the command and a slip to the left of 0.1 m/s.
  const Walk walk = drive(path, 20, 0.85, 0.005);
  REQUIRE(walk.follower.done);
  const flow::PathError error = flow::measure_path_error(path, walk.follower.curve, walk.roots);
  INFO("mean " << error.mean_m << " worst waypoint " << error.worst_waypoint_m);
  CHECK(error.mean_m < 0.1);
  CHECK(error.worst_waypoint_m < 0.2);
}

TEST_CASE("path follow: at a stop with a facing, it turns to face it", "[path]") {
  const flow::Path path = flow::parse_path(
      R"({"waypoints": [{"x": 0, "z": 0, "speed": 1.0}, {"x": 0, "z": 3, "speed": 1.0, "stop": 2.0, "facing": 90},
                        {"x": 3, "z": 3}]})",
      "facing.json");
  flow::PathFollower follower = flow::make_follower(path);
  flow::RootState root = flow::path_start(path);
  CHECK(root.heading == Approx(0).margin(1e-9));  // facing the second waypoint, +z
  double best = 10;
  for (int t = 0; t < 400 && !follower.done; ++t) {
    const Eigen::Vector3f c = flow::follow_step(follower, root, 20);
    root = flow::advance_root(root, c.data());
    if (follower.standing && follower.next_stop == 1)
      best = std::min(best, std::abs(std::remainder(root.heading - M_PI / 2, 2 * M_PI)));
  }
  CHECK(follower.done);
  CHECK(best < 0.05);
}

TEST_CASE("path follow: random paths with hairpins, runs and stops are walked to the end past every waypoint",
          "[path]") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int k = 0; k < 200; ++k) {
    flow::Path path;
    double x = 0, z = 0;
    const int n = 2 + int(rng() % 8);
    for (int i = 0; i < n; ++i) {
      flow::Waypoint w;
      w.x = x;
      w.z = z;
      w.speed = float(0.2 + 3.8 * unit(rng));
      if (rng() % 4 == 0) w.stop_s = float(2 * unit(rng));
      if (rng() % 5 == 0) w.facing = float(360 * unit(rng) - 180);
      path.waypoints.push_back(w);
      const double step = 0.1 + 6 * unit(rng), angle = 2 * M_PI * unit(rng);  // any turn, hairpins too
      x += step * std::cos(angle);
      z += step * std::sin(angle);
    }
    const Walk walk = drive(path, 20);
    INFO("path " << k << ": " << flow::path_to_json(path));
    REQUIRE(walk.follower.done);
    for (const Eigen::Vector3f& c : walk.controls) REQUIRE(c.allFinite());
    CHECK(flow::measure_path_error(path, walk.follower.curve, walk.roots).worst_waypoint_m < 0.25);
  }
}
