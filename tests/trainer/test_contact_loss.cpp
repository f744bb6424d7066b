// test_contact_loss.cpp — the planted-foot loss on the flow's mode or a sample (trainer/contact_loss.h):
// what it counts as planted (from the history's foot or the data's), that it is the mode's (or the
// sample's) distance to the data, and that training on it moves the mode's planted feet toward the data.
#include "trainer/checkpoint.h"
#include "trainer/contact_loss.h"
#include "trainer/export.h"
#include "trainer/import.h"
#include "trainer/trainer.h"

#include "flow/io/safetensors.h"
#include "flow/motion/skeleton.h"
#include "tests/test_data.h"
#include "tests/trainer/train_cache.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace flow::train;

namespace {

TrainOptions tiny_run(const std::string& dir, const std::string& name, double contact_weight) {
  TrainOptions o = testdata::tiny_training(dir, flow::Variant::MG, 40);
  o.checkpoint = dir + "/" + name + ".ckpt";
  o.val_every = 20;
  o.val_windows = 8;
  o.contact_weight = contact_weight;
  o.contact.tolerance_m = 10.0;  // the synthetic "feet" move ~6 cm a frame: all of them count
  return o;
}

struct Trained {
  TrainSummary summary;
  ImportedModel model;
  Batch batch;  // the validation clip's windows, unaugmented: the run's own validation batch
};

Trained trained(const std::string& dir, const TrainOptions& o, const TrainingData& data) {
  const TrainSummary summary = train(o);
  export_model(o.checkpoint, dir + "/m.safetensors", flow::WeightFormat::F32, "test export");
  ImportedModel m = import_model(dir + "/m.safetensors");
  m.net->set_normalization({data.pose_mean, data.pose_std, data.control_mean, data.control_std});
  const WindowShape shape{o.model.hyper.history, o.window.frames};
  Batch b = make_batch(data, data.validation, tiled_windows(data.validation, shape, 8), shape, nullptr, torch::kCPU);
  return {summary, std::move(m), std::move(b)};
}

}  // namespace

TEST_CASE("contact loss: the mode's squared distance to the data at the planted foot markers", "[train]") {
  const std::string dir = testdata::temp_dir();
  testdata::write_synthetic_cache(dir + "/cache.npz");
  const TrainingData data = load_training_data(dir + "/cache.npz");
  Trained t = trained(dir, tiny_run(dir, "mle", 0.0), data);
  FlowNetImpl& net = *t.model.net;
  torch::NoGradGuard no_grad;
  const double real_frames = t.batch.weight.sum().item<double>();
  REQUIRE(real_frames > 0);

  // Everything within 10 m of where it was: every foot marker of every real frame is planted, and the
  // loss is the plain mean over them, written out here from the mode and the data.
  const ContactLoss all = contact_loss(net, t.batch, {10.0});
  CHECK(all.planted == Approx(4 * real_frames));
  const int64_t rows = t.batch.x.size(0);
  auto metres = [&](const torch::Tensor& s) { return s * data.pose_std + data.pose_mean; };
  const auto mode = metres(net.inverse(torch::zeros_like(t.batch.x), t.batch.context)).view({rows, 21, 3});
  const auto truth = metres(t.batch.x).view({rows, 21, 3});
  auto squared_cm = [&](const torch::Tensor& drawn) {  // summed over the real frames' foot markers
    double sum = 0;
    for (int64_t r = 0; r < rows; ++r)
      for (int marker : {flow::LHeel, flow::LToe, flow::RHeel, flow::RToe})
        sum += t.batch.weight[r].item<double>() * (drawn[r][marker] - truth[r][marker]).square().sum().item<double>() *
               1e4;
    return sum;
  };
  CHECK(all.loss.item<double>() == Approx(squared_cm(mode) / all.planted).epsilon(1e-4));
  CHECK(all.loss.item<double>() > 0);

  // At τ > 0 it scores one sample, z ~ N(0, τ²) inverted: the same draw gives the same distance.
  torch::manual_seed(5);
  const ContactLoss drawn = contact_loss(net, t.batch, {10.0, 0.8});
  torch::manual_seed(5);
  const auto sample = metres(net.inverse(0.8 * torch::randn_like(t.batch.x), t.batch.context)).view({rows, 21, 3});
  CHECK(drawn.planted == all.planted);
  CHECK(drawn.loss.item<double>() == Approx(squared_cm(sample) / drawn.planted).epsilon(1e-4));
  CHECK(drawn.loss.item<double>() != Approx(all.loss.item<double>()).epsilon(1e-3));

  // A tolerance no frame meets: nothing planted, nothing to hold.
  const ContactLoss none = contact_loss(net, t.batch, {1e-6});
  CHECK(none.planted == 0);
  CHECK(none.loss.item<double>() == 0);

  // A marker the history misses has no carried position: it is never planted.
  Batch masked = t.batch;
  masked.context.clean_newest = masked.context.history.select(1, -1).clone();
  auto heel = masked.context.clean_newest.view({rows, 21, 3}).select(1, flow::LHeel);
  heel.copy_(data.masked_pose.view({21, 3})[flow::LHeel].expand_as(heel));
  CHECK(contact_loss(net, masked, {10.0}).planted == Approx(3 * real_frames));

  // --contact-unobserved judges it from the data's previous frame, which the window holds for every
  // frame but its first: the missed heel is planted there too.
  const int64_t columns = rows / t.batch.context.frames;
  const double first_frames = t.batch.weight.narrow(0, 0, columns).sum().item<double>();
  REQUIRE(first_frames < real_frames);
  CHECK(contact_loss(net, masked, {10.0, 0, true}).planted == Approx(4 * real_frames - first_frames));
  // Where the history is complete and clean (validation), the data's previous frame is the history's
  // newest: both rules count the same markers, at a tolerance that splits them.
  int split = 0;
  for (double tolerance : {0.02, 0.05, 0.1}) {
    const ContactLoss judged = contact_loss(net, t.batch, {tolerance}),
                      from_data = contact_loss(net, t.batch, {tolerance, 0, true});
    CHECK(from_data.planted == judged.planted);
    CHECK(from_data.loss.item<double>() == Approx(judged.loss.item<double>()));
    split += judged.planted > 0 && judged.planted < 4 * real_frames;
  }
  CHECK(split > 0);
  std::filesystem::remove_all(dir);
}

TEST_CASE("contact loss: training on it brings the mode's planted feet closer to the data", "[train]") {
  const std::string dir = testdata::temp_dir();
  testdata::write_synthetic_cache(dir + "/cache.npz");
  const TrainingData data = load_training_data(dir + "/cache.npz");
  double loss[2];
  for (int weighted = 0; weighted < 2; ++weighted) {
    Trained t = trained(dir, tiny_run(dir, weighted ? "contact" : "mle", weighted ? 20.0 : 0.0), data);
    torch::NoGradGuard no_grad;
    loss[weighted] = contact_loss(*t.model.net, t.batch, {10.0}).loss.item<double>();
  }
  INFO("maximum likelihood " << loss[0] << " cm², with the contact loss " << loss[1] << " cm²");
  CHECK(loss[1] < 0.7 * loss[0]);

  // On a sample (--contact-temperature), unobserved feet too: it trains, and the run records both.
  TrainOptions sampled = tiny_run(dir, "sampled", 20.0);
  sampled.contact.temperature = 0.8;
  sampled.contact.unobserved = true;
  sampled.augment.limb_dropout = 0.5;
  CHECK(train(sampled).train_steps == sampled.train_steps);
  const auto options = read_checkpoint(sampled.checkpoint).info.at("options").at("contact_loss");
  CHECK(options.at("temperature").get<double>() == 0.8);
  CHECK(options.at("unobserved").get<bool>());
  std::filesystem::remove_all(dir);
}

TEST_CASE("contact loss: every validation reports the mode's planted-foot error, in the log and the model file",
          "[train]") {
  const std::string dir = testdata::temp_dir();
  testdata::write_synthetic_cache(dir + "/cache.npz");
  const TrainingData data = load_training_data(dir + "/cache.npz");
  const TrainOptions o = tiny_run(dir, "mle", 0.0);  // reported without the loss too
  Trained t = trained(dir, o, data);
  torch::NoGradGuard no_grad;
  const double expected = std::sqrt(contact_loss(*t.model.net, t.batch, {o.contact.tolerance_m}).loss.item<double>());
  CHECK(t.summary.val_planted_cm == Approx(expected).epsilon(1e-4));
  const auto training = nlohmann::json::parse(flow::read_safetensors(dir + "/m.safetensors").metadata.at("training"));
  CHECK(training.at("validation_planted_cm").get<double>() == Approx(expected).epsilon(1e-4));

  std::ifstream log(std::filesystem::path(o.checkpoint).replace_extension(".csv"));
  std::string header, row, last;
  std::getline(log, header);
  CHECK(header == "step,elapsed_s,lr,train_nll,val_nll,frames_per_s,val_planted_cm");
  while (std::getline(log, row)) last = row;
  CHECK(std::stod(last.substr(last.rfind(',') + 1)) == Approx(expected).margin(1e-3));  // printed to 3 decimals
  std::filesystem::remove_all(dir);
}
