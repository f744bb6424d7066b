// test_held_feet.cpp — targets with the planted feet held (trainer/held_feet.h): which markers move,
// by how much, and that a batch without an error to hold is left as it was.
#include "trainer/checkpoint.h"
#include "trainer/held_feet.h"
#include "trainer/trainer.h"

#include "flow/motion/skeleton.h"
#include "tests/test_data.h"
#include "tests/trainer/train_cache.h"

#include <catch2/catch.hpp>

#include <filesystem>

using namespace flow::train;

namespace {

bool is_foot(int m) { return m == flow::LHeel || m == flow::LToe || m == flow::RHeel || m == flow::RToe; }

}  // namespace

TEST_CASE("held feet: a planted foot's target keeps the anchor's error by how still it stands; the rest, the data's", "[train]") {
  const std::string dir = testdata::temp_dir();
  testdata::write_synthetic_cache(dir + "/cache.npz");
  const TrainingData data = load_training_data(dir + "/cache.npz");
  const Normalization norm{data.pose_mean, data.pose_std, data.control_mean, data.control_std};
  const WindowShape shape{4, 6};
  Augmentation augment;
  augment.frame_dropout = 0;
  augment.marker_dropout = 1.0;  // every window loses a foot marker or two, often enough
  augment.max_markers = 6;
  augment.drift = 0.05;
  torch::manual_seed(11);
  std::mt19937_64 rng(5);
  const Batch original = make_batch(data, data.train, sample_windows(data.train, shape, 16, rng), shape, &augment, torch::kCPU);
  const int64_t rows = original.x.size(0);

  // Where the data's and the anchor's frame t−1 stand in frame t's body frame (standardized).
  Context clean = original.context;
  clean.anchor = original.previous;
  const auto truth = carried_pose_shift(clean, norm, Shift::Full).view({rows, flow::kMarkers, 3});
  const auto anchor = carried_pose_shift(original.context, norm, Shift::Full).view({rows, flow::kMarkers, 3});
  const auto observed = observed_markers(original.context.anchor, norm);
  const auto x = original.x.view({rows, flow::kMarkers, 3});
  const auto moved_m = ((x - truth) * data.pose_std.view({1, flow::kMarkers, 3})).norm(2, 2);  // (M, 21)

  // A tolerance that three quarters of the foot markers' frame-to-frame motion falls under.
  std::vector<float> foot_motion;
  for (int64_t r = 0; r < rows; ++r)
    for (int m = 0; m < flow::kMarkers; ++m)
      if (is_foot(m)) foot_motion.push_back(moved_m[r][m].item<float>());
  const size_t quartile = foot_motion.size() * 3 / 4;
  std::nth_element(foot_motion.begin(), foot_motion.begin() + quartile, foot_motion.end());
  const double tolerance = foot_motion[quartile];

  Batch b = original;
  const double held = hold_planted_feet(b, norm, tolerance);
  const auto got = b.x.view({rows, flow::kMarkers, 3});
  double expected = 0;
  int64_t missing_feet = 0, mostly_held = 0, moving_feet = 0;
  for (int64_t r = 0; r < rows; ++r)
    for (int m = 0; m < flow::kMarkers; ++m) {
      const double moved = moved_m[r][m].item<double>();
      const bool planted = is_foot(m) && moved < tolerance;
      const bool counts = planted && observed[r][m].item<bool>() && original.weight[r].item<float>() > 0;
      missing_feet += planted && !observed[r][m].item<bool>();
      // Held by how still the data keeps it: the data's own motion from frame t−1, added to where the
      // anchor put that frame, for a foot standing still; the data's target for one moving `tolerance`.
      const double w = counts ? 1 - moved / tolerance : 0;
      expected += w;
      mostly_held += w > 0.5;
      moving_feet += is_foot(m) && !planted;
      const auto want = x[r][m] + w * (anchor[r][m] - truth[r][m]);
      CHECK(torch::allclose(got[r][m], want, 1e-5, 1e-6));
    }
  CHECK(held == Approx(expected).epsilon(1e-4));
  CHECK(mostly_held > 0);
  CHECK(moving_feet > 0);
  CHECK(missing_feet > 0);  // planted feet that the anchor misses were seen, and kept the data's target
  // The drift moved the held feet: the targets are not the data's.
  CHECK(!torch::allclose(b.x, original.x, 1e-4, 1e-5));

  Batch none = original;
  CHECK(hold_planted_feet(none, norm, 0.0) == 0);
  CHECK(torch::equal(none.x, original.x));

  // Without drift the anchor is the data: holding changes nothing, whatever counts as planted.
  augment.drift = 0;
  std::mt19937_64 same(5);
  Batch clean_batch = make_batch(data, data.train, sample_windows(data.train, shape, 16, same), shape, &augment, torch::kCPU);
  const auto before = clean_batch.x.clone();
  CHECK(hold_planted_feet(clean_batch, norm, 100.0) > 0);
  CHECK(torch::allclose(clean_batch.x, before, 1e-5, 1e-6));

  Batch validation = make_batch(data, data.validation, tiled_windows(data.validation, shape, 4), shape, nullptr, torch::kCPU);
  CHECK_THROWS_WITH(hold_planted_feet(validation, norm, 0.01), Catch::Contains("augmented"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("held feet: a tiny model trains with its planted feet held, and the run records it", "[train]") {
  const std::string dir = testdata::temp_dir();
  testdata::write_synthetic_cache(dir + "/cache.npz");
  TrainOptions o = testdata::tiny_training(dir, flow::Variant::STMG, 20);
  o.augment.drift = 0.05;
  o.hold_planted = true;
  const TrainSummary s = train(o);
  CHECK(s.steps == 20);
  CHECK(std::isfinite(s.val_nll));
  CHECK(s.train_nll < s.first_nll - 1);  // it learns
  CHECK(read_checkpoint(o.checkpoint).info.at("options").at("hold_planted").at("tolerance_m").get<double>() == 0.01);
  std::filesystem::remove_all(dir);
}
