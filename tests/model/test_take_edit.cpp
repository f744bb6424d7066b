// test_take_edit.cpp — edits on a take the shipped model made: a regenerated span keeps every other
// frame and joins both ends without a pop; a splice keeps the first take, moves the second rigidly and
// joins it; trim keeps its span; bad spans and rates are refused on one line.
#include "flow/core/error.h"
#include "flow/exchange/clip_io.h"
#include "flow/exchange/dataset.h"
#include "flow/model/model_file.h"
#include "flow/model/path_walk.h"
#include "flow/model/take_edit.h"
#include "flow/motion/join_check.h"
#include "tests/generated_walk.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

namespace {

struct Fixture {
  std::string file;
  std::unique_ptr<flow::FlowModel> model;
  flow::Clip take;
  double pop_mps2 = 0;  // the 99th percentile of whole-body acceleration of the model's bundled seed
};

// A 10 s take: a walk with a turn, from the model's seed.
const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture out;
    out.file = testgen::shipped_model("stmg-robust");
    if (out.file.empty()) return out;
    out.model = std::make_unique<flow::FlowModel>(flow::load_model(out.file));
    const flow::Path path = flow::parse_path(
        R"({"waypoints": [{"x": 0, "z": 0, "speed": 1.3}, {"x": 5, "z": 0, "speed": 1.3}, {"x": 8, "z": 4}]})",
        "take.json");
    flow::PathWalkOptions options;
    options.seed = 4;
    out.take = flow::walk_path(*out.model, path, options).clip;
    flow::Features seed;
    seed.fps = out.model->fps;
    seed.poses = out.model->seed_poses;
    seed.controls = out.model->seed_controls;
    out.pop_mps2 = flow::body_acceleration_quantile({flow::to_world(seed)}, 0.99);
    return out;
  }();
  return f;
}

void check_joint(const flow::Clip& clip, int frame, double pop, const char* what) {
  const flow::JoinCheck join = flow::check_join(clip, frame);
  INFO(what << " at frame " << frame << ": acceleration " << join.acceleration_mps2 << " m/s^2 (99th percentile " << pop
            << "), " << join.planted_feet << " planted feet stepped " << join.planted_step_m << " m");
  CHECK(join.acceleration_mps2 < pop);
  CHECK(join.planted_step_m < 0.02);
}

}  // namespace

TEST_CASE("take edit: a regenerated span keeps every other frame and joins both ends", "[edit]") {
  const Fixture& f = fixture();
  if (!f.model) {
    WARN("skipped: assets/models/stmg-robust.safetensors not found");
    return;
  }
  REQUIRE(f.take.frames() > 120);
  const flow::FrameSpan span = flow::span_frames(f.take, 2.0, 4.0, "take.npz");
  CHECK(span.begin == 40);
  CHECK(span.end == 80);
  flow::SpanFillOptions options;
  options.seed = 9;
  flow::EditInfo info;
  const flow::Clip out = flow::regenerate_span(*f.model, f.take, span, options, "take.npz", &info);
  REQUIRE(out.frames() == f.take.frames());
  CHECK(out.markers.leftCols(span.begin) == f.take.markers.leftCols(span.begin));
  CHECK(out.markers.rightCols(f.take.frames() - span.end) == f.take.markers.rightCols(f.take.frames() - span.end));
  CHECK(out.controls.leftCols(span.begin) == f.take.controls.leftCols(span.begin));
  // The span is new motion, not the old.
  CHECK((out.markers.middleCols(span.begin, 40) - f.take.markers.middleCols(span.begin, 40)).norm() > 0.1);
  INFO("candidate " << info.fill.candidate << ", arrival error " << info.fill.arrival_error_m << " m");
  check_joint(out, span.begin, f.pop_mps2, "start");
  check_joint(out, span.end, f.pop_mps2, "end");
}

TEST_CASE("take edit: a span regenerated faster and turning moves the frames after it rigidly", "[edit]") {
  const Fixture& f = fixture();
  if (!f.model) return;
  const flow::FrameSpan span{40, 80};
  flow::SpanFillOptions options;
  options.seed = 3;
  flow::ControlEdit controls;
  controls.speed_scale = 1.4f;
  controls.turn_dps = 30;
  const flow::Clip out = flow::regenerate_span(*f.model, f.take, span, options, "take.npz", nullptr, controls);
  const int after = f.take.frames() - span.end;
  CHECK(out.markers.leftCols(span.begin) == f.take.markers.leftCols(span.begin));
  // The middle of the span runs at 1.4 times the speed and turns 30 degrees/s more.
  const flow::Features in = flow::to_features(f.take);
  CHECK(out.controls.col(60).head<2>().norm() == Approx(1.4 * in.controls.col(60).head<2>().norm()).epsilon(1e-4));
  CHECK(out.controls(2, 60) == Approx(in.controls(2, 60) + 30 * M_PI / 180 / 20).margin(1e-5));
  // The frames after: elsewhere on the floor, the same motion (distances and heights kept).
  CHECK((out.markers.rightCols(after) - f.take.markers.rightCols(after)).norm() > 1.0);
  for (int t = span.end; t < f.take.frames(); t += 17) {
    const Eigen::Vector3f d0 =
        flow::marker_at(f.take.markers, t, flow::Head) - flow::marker_at(f.take.markers, t, flow::RToe);
    const Eigen::Vector3f d1 =
        flow::marker_at(out.markers, t, flow::Head) - flow::marker_at(out.markers, t, flow::RToe);
    CHECK(d1.norm() == Approx(d0.norm()).margin(1e-4));
    CHECK(out.markers(3 * flow::RToe + 1, t) == Approx(f.take.markers(3 * flow::RToe + 1, t)).margin(1e-5));
  }
  check_joint(out, span.begin, f.pop_mps2, "start (controls edited)");
  check_joint(out, span.end, f.pop_mps2, "end (controls edited)");
  CHECK_THROWS_WITH(flow::regenerate_span(*f.model, f.take, span, options, "take.npz", nullptr, {9.0f, 0.0f}),
                    Catch::Contains("speed scale"));
}

TEST_CASE("take edit: a splice keeps the first take, joins a transition and moves the second rigidly", "[edit]") {
  const Fixture& f = fixture();
  if (!f.model) return;
  const flow::Clip a = flow::trim_take(f.take, {0, 80}), b = flow::trim_take(f.take, {100, 160});
  CHECK_THROWS_WITH(flow::trim_take(f.take, {100, f.take.frames() + 1}), Catch::Contains("not a span"));
  flow::SpanFillOptions options;
  options.seed = 2;
  const flow::Clip out = flow::splice_takes(*f.model, a, b, 20, options, "a.npz", "b.npz");
  REQUIRE(out.frames() == 80 + 20 + 60);
  CHECK(out.markers.leftCols(80) == a.markers);
  // b is moved rigidly: every distance between its markers within a frame is kept, heights too.
  for (int t = 0; t < b.frames(); t += 13) {
    const Eigen::Vector3f d0 = flow::marker_at(b.markers, t, flow::Head) - flow::marker_at(b.markers, t, flow::LToe);
    const Eigen::Vector3f d1 =
        flow::marker_at(out.markers, 100 + t, flow::Head) - flow::marker_at(out.markers, 100 + t, flow::LToe);
    CHECK(d1.norm() == Approx(d0.norm()).margin(1e-4));
    CHECK(out.markers(3 * flow::Head + 1, 100 + t) == Approx(b.markers(3 * flow::Head + 1, t)).margin(1e-5));
  }
  CHECK(out.controls.rightCols(60) == b.controls);
  check_joint(out, 80, f.pop_mps2, "start of the transition");
  check_joint(out, 100, f.pop_mps2, "end of the transition");
}

TEST_CASE("take edit: trim keeps its span; bad spans and rates are refused on one line", "[edit]") {
  const Fixture& f = fixture();
  if (!f.model) return;
  const flow::Clip trimmed = flow::trim_take(f.take, flow::span_frames(f.take, 1.0, 2.5, "t.npz"));
  REQUIRE(trimmed.frames() == 30);
  CHECK(trimmed.markers == f.take.markers.middleCols(20, 30));
  CHECK(trimmed.controls == f.take.controls.middleCols(20, 30));

  const double duration = f.take.frames() / double(f.take.fps);
  CHECK_THROWS_WITH(flow::span_frames(f.take, 2, duration + 5, "t.npz"),
                    Catch::Contains("t.npz: the span") && Catch::Contains("outside the take"));
  CHECK_THROWS_WITH(flow::span_frames(f.take, 3, 2, "t.npz"), Catch::Contains("empty or reversed"));
  flow::SpanFillOptions options;
  CHECK_THROWS_WITH(flow::regenerate_span(*f.model, f.take, {2, 30}, options, "t.npz"),
                    Catch::Contains("must start at least"));
  flow::Clip fast = f.take;
  fast.fps = 30;
  CHECK_THROWS_WITH(flow::splice_takes(*f.model, f.take, fast, 10, options, "a.npz", "b.npz"),
                    Catch::Contains("a.npz is at 20 fps and b.npz at 30 fps"));
  double a = 0, b = 0;
  CHECK_THROWS_WITH(flow::parse_span("2-4", "--span", a, b), Catch::Contains("--span: expected A:B"));
  flow::parse_span("2.5:4", "--span", a, b);
  CHECK(a == 2.5);
  CHECK(b == 4.0);
}

TEST_CASE("take edit: the joins stay under the 99th percentile of the test split's own acceleration", "[edit][data]") {
  REQUIRE_SHARED_DATA();
  const Fixture& f = fixture();
  if (!f.model) return;
  // The first 20 test-split clips at the model's rate: the data's own whole-body acceleration.
  const std::vector<std::string> names =
      flow::read_split_file(testdata::bandai_dir() + "/TEST_SPLIT_proposed.txt", testdata::bandai_dir());
  std::vector<flow::Clip> clips;
  for (size_t i = 0; i < names.size() && i < 20; ++i)
    clips.push_back(flow::load_clip(testdata::bandai_dir() + "/" + names[i]));
  const double pop = flow::body_acceleration_quantile(clips, 0.99);
  INFO("test split 99th percentile " << pop << " m/s^2 over " << clips.size() << " clips");
  REQUIRE(pop > 0);
  for (uint64_t seed = 0; seed < 3; ++seed) {
    flow::SpanFillOptions options;
    options.seed = seed;
    const flow::Clip out = flow::regenerate_span(*f.model, f.take, {40, 80}, options, "take.npz");
    check_joint(out, 40, pop, "start");
    check_joint(out, 80, pop, "end");
  }
}
