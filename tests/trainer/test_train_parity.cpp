// test_train_parity.cpp — one model, two implementations: a model trained by flowstep-train and
// exported must score frames and generate from z exactly as the Eigen engine does (docs/model.md is
// the contract both implement). Tiny models on a synthetic cache, so it runs in CI.
#include "flow/model/flow_model.h"
#include "flow/model/model_file.h"
#include "tests/test_data.h"
#include "tests/trainer/train_cache.h"
#include "trainer/checkpoint.h"
#include "trainer/export.h"
#include "trainer/trainer.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

using namespace flow::train;

namespace {

using ConstMap = Eigen::Map<const Eigen::MatrixXf>;

// Rows [t·B, t·B + B) of a (T·B, D) row-major tensor are the engine's D x B column-major batch.
ConstMap frame_columns(const torch::Tensor& rows, int64_t t, int64_t batch) {
  auto part = rows.narrow(0, t * batch, batch);
  return ConstMap(part.data_ptr<float>(), part.numel() / batch, batch);
}

}  // namespace

TEST_CASE("train parity: the engine and libtorch agree on log-likelihoods and on frames from z", "[train][parity]") {
  const std::string dir = testdata::temp_dir();
  testdata::write_synthetic_cache(dir + "/cache.npz");
  using flow::HistoryEncoder;
  struct Case {
    flow::Variant variant;
    HistoryEncoder encoder;
    int predictor = 0;
  };
  // Every encoder each variant may have, without and with the pose predictor.
  const Case cases[] = {
      {flow::Variant::MG, HistoryEncoder::Raw},        {flow::Variant::SMG, HistoryEncoder::Shared},
      {flow::Variant::SMG, HistoryEncoder::Raw},       {flow::Variant::STMG, HistoryEncoder::Shared},
      {flow::Variant::STMG, HistoryEncoder::PerStep},  {flow::Variant::MG, HistoryEncoder::Raw, 6},
      {flow::Variant::SMG, HistoryEncoder::Shared, 6}, {flow::Variant::STMG, HistoryEncoder::Shared, 6}};
  for (const Case& c : cases) {
    const flow::Variant variant = c.variant;
    INFO(flow::variant_name(variant) << " encoder " << flow::encoder_name(c.encoder) << " predictor " << c.predictor);
    TrainOptions o;
    o.cache = dir + "/cache.npz";
    o.checkpoint = dir + "/parity.ckpt";
    o.model = {variant, {3, 12, 4, 2, 4, 2, 5, c.encoder, c.predictor}};
    o.window.frames = 8;
    o.batch = 8;
    o.train_steps = 3;
    o.val_every = 3;
    o.progress = false;
    o.threads = 1;
    train(o);

    // Move every weight well away from the identity that training starts from.
    const Checkpoint checkpoint = read_checkpoint(o.checkpoint);
    FlowNet model(checkpoint_config(checkpoint));
    load_weights(o.checkpoint, *model);
    torch::manual_seed(3);
    {
      torch::NoGradGuard no_grad;
      for (auto& p : model->parameters())  // 1/sqrt(fan-in): keeps MG's 63x63 LU well conditioned
        p.add_(0.2 / std::sqrt(p.dim() > 1 ? static_cast<double>(p.size(-1)) : 1.0) * torch::randn_like(p));
    }
    save_checkpoint(o.checkpoint, *model, nullptr, checkpoint);
    const std::string path = dir + "/parity.safetensors";
    export_model(o.checkpoint, path, flow::WeightFormat::F32);
    const flow::FlowModel engine = flow::load_model(path);

    const TrainingData data = load_training_data(o.cache);
    model->set_normalization({data.pose_mean, data.pose_std, data.control_mean, data.control_std});
    const WindowShape shape{o.model.hyper.history, 8};
    const auto windows = tiled_windows(data.train, shape, 6);
    const int64_t batch = static_cast<int64_t>(windows.size());
    const Batch b = make_batch(data, data.train, windows, shape, nullptr, torch::kCPU);
    torch::NoGradGuard no_grad;
    const auto torch_ll = log_likelihood(model->forward(b.x, b.context)).contiguous();
    const auto z = (0.8 * torch::randn_like(b.x)).contiguous();
    const auto torch_x = model->inverse(z, b.context).contiguous();

    flow::FlowState scoring = flow::make_flow_state(engine, static_cast<int>(batch));
    flow::FlowState generating = flow::make_flow_state(engine, static_cast<int>(batch));
    flow::FlowWorkspace work = flow::make_flow_workspace(engine, static_cast<int>(batch));
    Eigen::MatrixXf out(flow::kPoseDim, batch);
    Eigen::VectorXf ll(batch);
    double worst_ll = 0, worst_x = 0;
    for (int64_t t = 0; t < shape.frames; ++t) {
      const auto history = frame_columns(b.context.history, t, batch);
      const auto controls = frame_columns(b.context.controls, t, batch);
      flow::forward(engine, frame_columns(b.x, t, batch), history, controls, scoring, work, out, ll);
      for (int64_t i = 0; i < batch; ++i) {
        const double expected = torch_ll[t * batch + i].item<double>();
        worst_ll = std::max(worst_ll, std::abs(ll[i] - expected) / std::max(1.0, std::abs(expected)));
      }
      flow::inverse(engine, frame_columns(z, t, batch), history, controls, generating, work, out, ll);
      worst_x = std::max(worst_x, static_cast<double>((out - frame_columns(torch_x, t, batch)).cwiseAbs().maxCoeff()));
    }
    CHECK(worst_ll < 1e-4);
    CHECK(worst_x < 1e-4);
    CHECK(torch_ll.std().item<double>() > 0.1);  // a model that tells frames apart
  }
  std::filesystem::remove_all(dir);
}
