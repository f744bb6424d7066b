// test_rollout_loss.cpp — the planted-foot loss on the model's own rollouts (trainer/rollout_loss.h):
// that each generated frame's history and newest frame hold the frames generated before it, masked where the
// window misses markers; that the loss is the generated feet's carried slide where the data plants
// them; that its gradient runs back through the rollout; and that training on it slows the slide.
#include "trainer/checkpoint.h"
#include "trainer/rollout_loss.h"
#include "trainer/trainer.h"

#include "flow/motion/skeleton.h"
#include "tests/test_data.h"
#include "tests/trainer/train_cache.h"

#include <catch2/catch.hpp>

#include <filesystem>

using namespace flow::train;

namespace {

struct Setup {
  TrainingData data;
  FlowNet model{nullptr};
  Batch batch;
};

// A tiny STMG, its couplings away from the identity, and a batch whose windows each lose a marker or
// two from their history.
Setup setup(const std::string& dir, int64_t frames) {
  testdata::write_synthetic_cache(dir + "/cache.npz");
  Setup s;
  s.data = load_training_data(dir + "/cache.npz");
  torch::manual_seed(3);
  FlowConfig config = testdata::tiny_config(flow::Variant::STMG);
  s.model = FlowNet(config);
  s.model->set_normalization({s.data.pose_mean, s.data.pose_std, s.data.control_mean, s.data.control_std});
  {
    torch::NoGradGuard no_grad;
    for (auto& p : s.model->parameters()) p.add_(0.05 * torch::randn_like(p));
  }
  const WindowShape shape{config.hyper.history, frames};
  Augmentation augment;
  augment.frame_dropout = 0;
  augment.marker_dropout = 1.0;
  augment.max_markers = 2;
  std::mt19937_64 rng(5);
  s.batch = make_batch(s.data, s.data.train, sample_windows(s.data.train, shape, 4, rng), shape, &augment, torch::kCPU);
  return s;
}

}  // namespace

TEST_CASE("rollout loss: each frame is generated from the frames generated before it", "[train]") {
  const std::string dir = testdata::temp_dir();
  Setup s = setup(dir, 8);
  FlowNetImpl& net = *s.model;
  const Context& ctx = s.batch.context;
  const int64_t windows = 4, th = net.config.hyper.history, frames = 6;  // frames > T_h: whole histories own
  torch::NoGradGuard no_grad;
  const RolloutLoss rollout = rollout_contact_loss(net, s.batch, s.data.masked_pose, {frames, 0.0, 10.0});  // the mode
  REQUIRE(rollout.frames.size(0) == frames * windows);
  auto rows = [&](const torch::Tensor& t, int64_t frame) { return t.narrow(0, frame * windows, windows); };

  // Written out: the engine's loop, frame by frame, its LSTM states carried, the history shifted on.
  const auto missing = observed_markers(rows(ctx.clean_newest, 0), net.norm).logical_not();
  REQUIRE(missing.any().item<bool>());
  auto seen = [&](torch::Tensor pose) {  // what the engine's history holds: the missing markers masked
    auto markers = pose.clone().view({windows, flow::kMarkers, 3});
    const auto masked = s.data.masked_pose.view({flow::kMarkers, 3});
    for (int64_t w = 0; w < windows; ++w)
      for (int m = 0; m < flow::kMarkers; ++m)
        if (missing[w][m].item<bool>()) markers[w][m] = masked[m];
    return markers.view({windows, flow::kPoseDim});
  };
  LstmStates states(net.flow_steps.size());
  auto history = rows(ctx.history, 0).clone();
  auto newest = rows(ctx.clean_newest, 0);
  for (int64_t r = 0; r < frames; ++r) {
    const int64_t older = th - std::min(r, th);  // the data's frames before the window, still in frame r's history
    CHECK(torch::equal(history.narrow(1, 0, older), rows(ctx.history, r).narrow(1, 0, older)));
    const auto frame =
        net.inverse(torch::zeros({windows, flow::kPoseDim}), {history, rows(ctx.controls, r), 1, {}, newest}, &states);
    CHECK(torch::allclose(rows(rollout.frames, r), frame, 1e-4, 1e-5));
    newest = seen(frame);
    history = torch::cat({history.narrow(1, 1, th - 1), newest.unsqueeze(1)}, 1);
  }
  // Frame 0 is the teacher-forced mode's (a true history); the later ones are not.
  const auto teacher = net.inverse(torch::zeros_like(s.batch.x), ctx);
  CHECK(torch::allclose(rows(rollout.frames, 0), rows(teacher, 0), 1e-4, 1e-5));
  CHECK(!torch::allclose(rows(rollout.frames, frames - 1), rows(teacher, frames - 1), 1e-3, 1e-3));

  // Within 10 m everything is planted: the loss is the mean carried slide of the generated feet over
  // frames 1..R-1 (frame 0's previous frame is the data's).
  const double real = s.batch.weight.narrow(0, windows, (frames - 1) * windows).sum().item<double>();
  CHECK(rollout.planted == Approx(4 * real));
  double sum = 0;
  for (int64_t r = 1; r < frames; ++r) {
    const Context carry{rows(ctx.history, r), rows(ctx.controls, r), 1, {}, rows(rollout.frames, r - 1)};
    const auto before = carried_pose(carry, net.norm).view({windows, flow::kMarkers, 3});
    const auto now = rows(rollout.frames, r).view({windows, flow::kMarkers, 3});
    const auto std = net.norm.pose_std.view({flow::kMarkers, 3});
    for (int64_t w = 0; w < windows; ++w)
      for (int marker : {flow::LHeel, flow::LToe, flow::RHeel, flow::RToe})
        sum += rows(s.batch.weight, r)[w].item<double>() *
               ((now[w][marker] - before[w][marker]) * std[marker]).square().sum().item<double>() * 1e4;
  }
  CHECK(rollout.loss.item<double>() == Approx(sum / rollout.planted).epsilon(1e-3));
  // A tolerance no frame of the data meets: nothing planted.
  CHECK(rollout_contact_loss(net, s.batch, s.data.masked_pose, {frames, 0.0, 1e-6}).planted == 0);
  std::filesystem::remove_all(dir);
}

TEST_CASE("rollout loss: a commanded rollout is driven by its window's mean control, held", "[train]") {
  const std::string dir = testdata::temp_dir();
  Setup s = setup(dir, 8);
  FlowNetImpl& net = *s.model;
  const int64_t windows = 4, frames = 6;
  torch::NoGradGuard no_grad;
  RolloutRule commanded{frames, 0.0, 10.0};
  commanded.commanded = 1.0;
  commanded.commanded_tolerance_m = 10.0;  // every generated foot counts as planted, as every data foot does
  const RolloutLoss held = rollout_contact_loss(net, s.batch, s.data.masked_pose, commanded);

  // Written out: the same batch with every frame's controls replaced by the mean over the rollout.
  Batch constant = s.batch;
  const auto& controls = s.batch.context.controls;
  const int64_t slots = controls.size(1) / 3;
  const auto mean =
      controls.narrow(0, 0, frames * windows).view({frames, windows, slots, 3}).mean(std::vector<int64_t>{0, 2});
  constant.context.controls = mean.repeat({1, slots}).repeat({s.batch.context.frames, 1});
  const RolloutLoss expected = rollout_contact_loss(net, constant, s.data.masked_pose, {frames, 0.0, 10.0});
  CHECK(torch::allclose(held.frames, expected.frames, 1e-4, 1e-5));
  CHECK(held.planted == expected.planted);
  CHECK(held.loss.item<double>() == Approx(expected.loss.item<double>()).epsilon(1e-4));
  const RolloutLoss own = rollout_contact_loss(net, s.batch, s.data.masked_pose, {frames, 0.0, 10.0});
  CHECK(!torch::allclose(held.frames, own.frames, 1e-3, 1e-3));

  // Planted is judged on the rollout there: a tolerance no generated foot meets plants nothing, though
  // the data's tolerance would plant every foot.
  commanded.commanded_tolerance_m = 1e-6;
  CHECK(rollout_contact_loss(net, s.batch, s.data.masked_pose, commanded).planted == 0);
  std::filesystem::remove_all(dir);
}

TEST_CASE("rollout loss: its gradient reaches the weights through the sampled rollout", "[train]") {
  const std::string dir = testdata::temp_dir();
  Setup s = setup(dir, 8);
  const RolloutLoss rollout = rollout_contact_loss(*s.model, s.batch, s.data.masked_pose, {6, 0.8, 10.0});
  REQUIRE(rollout.loss.requires_grad());
  rollout.loss.backward();
  double norm = 0;
  for (const auto& p : s.model->parameters())
    if (p.grad().defined()) norm += p.grad().square().sum().item<double>();
  CHECK(norm > 0);
  CHECK(std::isfinite(norm));
  std::filesystem::remove_all(dir);
}

TEST_CASE("rollout loss: training on it slows the rollout's planted feet, and the run records it", "[train]") {
  const std::string dir = testdata::temp_dir();
  testdata::write_synthetic_cache(dir + "/cache.npz");
  const TrainingData data = load_training_data(dir + "/cache.npz");
  double slide[2];
  for (int weighted = 0; weighted < 2; ++weighted) {
    TrainOptions o = testdata::tiny_training(dir, flow::Variant::MG, 120);
    o.checkpoint = dir + (weighted ? "/rollout.ckpt" : "/mle.ckpt");
    o.contact.tolerance_m = 10.0;  // the synthetic "feet" move ~6 cm a frame: all of them count
    o.rollout_weight = weighted ? 20.0 : 0.0;
    o.rollout.frames = 6;
    CHECK(train(o).train_steps == 120);
    const Checkpoint c = read_checkpoint(o.checkpoint);
    CHECK(c.info.at("options").contains("rollout_loss") == (weighted == 1));
    if (weighted) CHECK(c.info.at("options").at("rollout_loss").at("frames").get<int64_t>() == 6);
    FlowNet net(checkpoint_config(c));
    load_weights(o.checkpoint, *net);
    net->set_normalization({data.pose_mean, data.pose_std, data.control_mean, data.control_std});
    const WindowShape shape{o.model.hyper.history, o.window.frames};
    const Batch b =
        make_batch(data, data.validation, tiled_windows(data.validation, shape, 8), shape, nullptr, torch::kCPU);
    torch::NoGradGuard no_grad;
    slide[weighted] = rollout_contact_loss(*net, b, data.masked_pose, {6, 0.0, 10.0}).loss.item<double>();
  }
  INFO("maximum likelihood " << slide[0] << " cm², with the rollout loss " << slide[1] << " cm²");
  CHECK(slide[1] < 0.7 * slide[0]);
  std::filesystem::remove_all(dir);
}
