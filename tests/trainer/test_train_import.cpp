// test_train_import.cpp — a model file into libtorch and back (trainer/import.h): an engine model
// imported and exported again is the same file tensor for tensor, the imported net generates what
// the engine generates, and a broken file is an error naming the tensor.
#include "flow/core/error.h"
#include "flow/model/flow_model.h"
#include "flow/model/model_file.h"
#include "trainer/export.h"
#include "trainer/import.h"

#include <catch2/catch.hpp>

#include <algorithm>

using namespace flow::train;
using flow::Variant;

namespace {

const flow::Hyperparameters kTiny{3, 12, 4, 2, 4, 2, 5};

}  // namespace

TEST_CASE("train import: engine model -> torch -> export gives back identical tensors", "[train][import]") {
  uint64_t seed = 11;
  for (auto variant : {Variant::MG, Variant::SMG, Variant::STMG}) {
    INFO(flow::variant_name(variant));
    const flow::FlowModel original = flow::make_random_model(variant, kTiny, seed++);
    const flow::SafeTensors file = flow::model_to_safetensors(original);
    ImportedModel imported = import_model(file, "random model");
    CHECK(imported.net->config.variant == variant);
    CHECK(imported.net->config.hyper.hidden == kTiny.hidden);

    const flow::SafeTensors again = model_file(*imported.net, imported.checkpoint);
    REQUIRE(again.tensors.size() == file.tensors.size());
    for (const auto& [name, tensor] : file.tensors) {
      INFO(name);
      REQUIRE(again.tensors.count(name) == 1);
      const flow::Tensor& copy = again.tensors.at(name);
      CHECK(copy.dtype == tensor.dtype);
      CHECK(copy.shape == tensor.shape);
      CHECK(copy.bytes == tensor.bytes);  // bit-exact, not merely close
    }
    const flow::FlowModel reloaded = flow::model_from_safetensors(again, "re-exported model");
    CHECK(reloaded.variant == variant);
    CHECK(reloaded.hyper.stgcn_channels == kTiny.stgcn_channels);
    CHECK(reloaded.fps == original.fps);
    CHECK(reloaded.bone_lengths == original.bone_lengths);
  }
}

TEST_CASE("train import: the imported net generates the engine's frames with the LSTM state carried",
          "[train][import]") {
  // A float16 or int8 file reaches the net widened, as the engine's batches see it: an int8 level
  // taken for its value (without the row scale) would be off by two orders of magnitude.
  for (auto variant : {Variant::MG, Variant::STMG})
    for (auto format : {flow::WeightFormat::F32, flow::WeightFormat::F16, flow::WeightFormat::I8}) {
      INFO(flow::variant_name(variant) << ", " << flow::weight_format_name(format) << " file");
      flow::FlowModel written = flow::make_random_model(variant, kTiny, 5);
      flow::set_weight_format(written, format);
      const flow::SafeTensors file = flow::model_to_safetensors(written);
      ImportedModel imported = import_model(file, "random model");
      flow::FlowModel engine = flow::model_from_safetensors(file, "random model");
      flow::set_weight_format(engine, flow::WeightFormat::F32);  // the same numbers as the net's
      torch::manual_seed(2);
      torch::InferenceMode inference;
      LstmStates states;
      flow::FlowState engine_state = flow::make_flow_state(engine, 1);
      flow::FlowWorkspace work = flow::make_flow_workspace(engine, 1);
      Eigen::MatrixXf x(flow::kPoseDim, 1);
      Eigen::VectorXf ll(1);
      double worst = 0;
      for (int frame = 0; frame < 5; ++frame) {
        const Context ctx{torch::randn({1, kTiny.history, flow::kPoseDim}),
                          torch::randn({1, flow::kControlDim * (kTiny.history + 1)}),
                          1,
                          {},
                          {}};
        const torch::Tensor z = 0.8 * torch::randn({1, flow::kPoseDim});
        const torch::Tensor torch_x = imported.net->inverse(z, ctx, &states).contiguous();
        using Map = Eigen::Map<const Eigen::MatrixXf>;
        flow::inverse(engine, Map(z.data_ptr<float>(), flow::kPoseDim, 1),
                      Map(ctx.history.data_ptr<float>(), engine.history_rows(), 1),
                      Map(ctx.controls.data_ptr<float>(), engine.control_rows(), 1), engine_state, work, x, ll);
        worst = std::max(worst, double((x - Map(torch_x.data_ptr<float>(), flow::kPoseDim, 1)).cwiseAbs().maxCoeff()));
      }
      CHECK(worst < 1e-4);
      CHECK(states.size() == size_t(kTiny.flow_steps));
    }
}

TEST_CASE("train import: a pose predictor added to a model starts as that model and then learns", "[train][import]") {
  for (auto variant : {Variant::MG, Variant::STMG}) {
    INFO(flow::variant_name(variant));
    const flow::FlowModel engine = flow::make_random_model(variant, kTiny, 7);
    ImportedModel imported = import_model(flow::model_to_safetensors(engine), "random");
    FlowNet with = add_predictor(imported.net, 9);
    CHECK(with->config.hyper.predictor == 9);
    CHECK_THROWS_WITH(add_predictor(with, 9), Catch::Contains("already has a pose predictor"));
    torch::manual_seed(4);
    const int64_t rows = 16;
    const Context ctx{0.5 * torch::randn({rows, kTiny.history, flow::kPoseDim}),
                      0.5 * torch::randn({rows, flow::kControlDim * (kTiny.history + 1)}),
                      1,
                      {},
                      {}};
    const torch::Tensor x = torch::randn({rows, flow::kPoseDim});
    {
      torch::NoGradGuard no_grad;
      CHECK(torch::allclose(log_likelihood(with->forward(x, ctx)), log_likelihood(imported.net->forward(x, ctx))));
    }
    // One optimizer step moves only the predictor (the rest frozen here) and raises the likelihood.
    for (auto& p : with->named_parameters()) p.value().set_requires_grad(p.key().rfind("predictor.", 0) == 0);
    std::vector<torch::Tensor> trained;
    for (auto& p : with->parameters())
      if (p.requires_grad()) trained.push_back(p);
    torch::optim::Adam adam(trained, torch::optim::AdamOptions(1e-3));
    const double before = log_likelihood(with->forward(x, ctx)).mean().item<double>();
    for (int i = 0; i < 20; ++i) {
      adam.zero_grad();
      (-log_likelihood(with->forward(x, ctx)).mean()).backward();
      adam.step();
    }
    CHECK(log_likelihood(with->forward(x, ctx)).mean().item<double>() > before + 1.0);
  }
}

TEST_CASE("train import: a broken model file is an error naming the tensor", "[train][import]") {
  flow::SafeTensors file = flow::model_to_safetensors(flow::make_random_model(Variant::SMG, kTiny, 3));
  SECTION("missing tensor") {
    file.tensors.erase("steps.1.cond.lstm.weight_hh_l0");
    CHECK_THROWS_WITH(import_model(file, "bad.safetensors"),
                      Catch::Contains("bad.safetensors") && Catch::Contains("steps.1.cond.lstm.weight_hh_l0"));
  }
  SECTION("wrong shape") {
    flow::Tensor& t = file.tensors.at("steps.0.actnorm.bias");
    t.shape = {int64_t(t.size() / 3), 3};
    CHECK_THROWS_WITH(import_model(file, "bad.safetensors"), Catch::Contains("steps.0.actnorm.bias"));
  }
  SECTION("not a file") { CHECK_THROWS_AS(import_model("/nonexistent/model.safetensors"), flow::Error); }
}
