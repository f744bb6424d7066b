// test_path_walk.cpp — a shipped model walks a short course: its hip follows the path and passes every
// waypoint (the issue's targets), and the take ends at the last waypoint.
#include "flow/model/model_file.h"
#include "flow/model/path_walk.h"
#include "tests/generated_walk.h"

#include <catch2/catch.hpp>

TEST_CASE("path walk: stmg-robust walks a corner, a stop and a run on the path", "[path][walk]") {
  const std::string file = testgen::shipped_model("stmg-robust");
  if (file.empty()) {
    WARN("skipped: assets/models/stmg-robust.safetensors not found");
    return;
  }
  const flow::FlowModel model = flow::load_model(file);
  // A straight, a 90-degree corner with a stop after it, a run, a walk again: about 12 s.
  const flow::Path path = flow::parse_path(R"({"waypoints": [
    {"x": 0, "z": 0, "speed": 1.2}, {"x": 3, "z": 0, "speed": 1.2},
    {"x": 3, "z": 3, "speed": 2.2, "stop": 0.8}, {"x": 6, "z": 5, "speed": 1.2}, {"x": 8, "z": 5}]})",
                                           "short.json");
  flow::PathWalkOptions options;
  options.temperature = 0.8f;
  options.seed = 1;
  const flow::PathWalk walk = flow::walk_path(model, path, options);
  REQUIRE(walk.diverged_at < 0);
  REQUIRE(walk.arrived);
  const flow::PathCurve curve = flow::make_curve(path);
  const flow::PathError error = flow::measure_path_error(path, curve, flow::hip_track(walk.clip));
  INFO("frames " << walk.clip.frames() << ", hip to path mean " << error.mean_m << " m, max " << error.max_m
                 << " m, worst waypoint " << error.worst_waypoint << " at " << error.worst_waypoint_m << " m");
  CHECK(error.mean_m < 0.15);
  CHECK(error.worst_waypoint_m < 0.25);
  // It starts at the first waypoint and the controls it recorded are the ones that drove it.
  const Eigen::Matrix2Xd hips = flow::hip_track(walk.clip);
  CHECK(hips.col(0).norm() < 0.25);
  CHECK(walk.clip.controls.cols() == walk.clip.frames());
}
