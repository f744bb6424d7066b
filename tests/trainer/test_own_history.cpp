// test_own_history.cpp — training on the model's own frames (trainer/own_history.h): which history
// slots get the model's samples, that they are its samples, and that missing markers stay missing.
#include "trainer/checkpoint.h"
#include "trainer/own_history.h"
#include "trainer/trainer.h"

#include "flow/motion/skeleton.h"
#include "tests/test_data.h"
#include "tests/trainer/train_cache.h"

#include <catch2/catch.hpp>

#include <filesystem>

using namespace flow::train;

TEST_CASE("own history: the window's own frames in each history are the model's samples of them", "[train]") {
  const std::string dir = testdata::temp_dir();
  testdata::write_synthetic_cache(dir + "/cache.npz");
  TrainingData data = load_training_data(dir + "/cache.npz");
  torch::manual_seed(3);
  FlowNet model(testdata::tiny_config(flow::Variant::MG));
  model->set_normalization({data.pose_mean, data.pose_std, data.control_mean, data.control_std});
  {
    torch::NoGradGuard no_grad;  // couplings away from the identity, so that a sample differs from its input
    for (auto& p : model->parameters()) p.add_(0.05 * torch::randn_like(p));
  }
  const WindowShape shape{model->config.hyper.history, 6};
  Augmentation augment;
  augment.frame_dropout = 0;
  augment.marker_dropout = 1.0;  // every window loses 1..2 markers
  augment.max_markers = 2;
  std::mt19937_64 rng(5);
  const Batch b = make_batch(data, data.train, sample_windows(data.train, shape, 4, rng), shape, &augment, torch::kCPU);

  torch::NoGradGuard no_grad;
  const auto history = own_history(*model, b, data.masked_pose, 0.0);  // τ 0: the mode, reproducible
  const auto mode = model->inverse(torch::zeros_like(b.x), b.context);
  const int64_t windows = 4, th = shape.history, rows = b.x.size(0);
  const auto masked = data.masked_pose.view({flow::kMarkers, 3});
  int replaced = 0, kept = 0, still_missing = 0;
  for (int64_t t = 0; t < shape.frames; ++t)
    for (int64_t w = 0; w < windows; ++w)
      for (int64_t slot = 0; slot < th; ++slot) {
        const int64_t r = t * windows + w, j = th - slot;  // slot holds the frame j before t
        const auto got = history[r][slot];
        if (j > t) {  // before the window: the data's (augmented) frame
          CHECK(torch::equal(got, b.context.history[r][slot]));
          ++kept;
          continue;
        }
        const auto source = mode[(t - j) * windows + w].view({flow::kMarkers, 3});
        const auto anchor = b.context.anchor[r].view({flow::kMarkers, 3});
        for (int m = 0; m < flow::kMarkers; ++m) {
          const bool missing = torch::equal(anchor[m], masked[m]);
          still_missing += missing;
          CHECK(torch::allclose(got.view({flow::kMarkers, 3})[m], missing ? masked[m] : source[m], 1e-5, 1e-6));
        }
        ++replaced;
      }
  CHECK(replaced > 0);
  CHECK(kept > 0);
  CHECK(still_missing >= replaced);  // every window lost at least one marker
  CHECK(rows == shape.frames * windows);
  // The samples are not the data: the replacement changed the history.
  CHECK(!torch::allclose(history, b.context.history, 1e-3, 1e-3));
  std::filesystem::remove_all(dir);
}

TEST_CASE("own history: a tiny model trains on its own frames, from scratch and recorded", "[train]") {
  const std::string dir = testdata::temp_dir();
  testdata::write_synthetic_cache(dir + "/cache.npz");
  TrainOptions o = testdata::tiny_training(dir, flow::Variant::MG, 40);
  o.own_history = 0.8;
  const TrainSummary s = train(o);
  CHECK(s.steps == 40);
  CHECK(std::isfinite(s.val_nll));
  CHECK(s.train_nll < s.first_nll - 5);  // it learns
  CHECK(read_checkpoint(o.checkpoint).info.at("options").at("own_history_temperature").get<double>() == 0.8);
  std::filesystem::remove_all(dir);
}
