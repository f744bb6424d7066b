// test_model_file.cpp — models to and from safetensors: exact round trips, the shipped sizes, and
// clear errors for files that are not the model they claim to be.
#include "flow/core/error.h"
#include "flow/model/model_file.h"
#include "tests/load_error.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>

namespace {

using flow::Variant;

flow::Hyperparameters small_hyper() {
  flow::Hyperparameters h;
  h.flow_steps = 2;
  h.hidden = 7;
  h.history = 3;
  h.sgcn_layers = 2;
  h.sgcn_channels = 4;
  h.stgcn_layers = 1;
  h.stgcn_channels = 5;
  return h;
}

std::string temp_file(const std::string& name) { return testdata::temp_dir() + "/" + name; }

// Every parameter of a, compared with b's of the same name.
float max_parameter_difference(flow::FlowModel& a, flow::FlowModel& b) {
  const flow::Parameters pa = flow::list_parameters(a), pb = flow::list_parameters(b);
  REQUIRE(pa.size() == pb.size());
  float worst = 0;
  for (size_t i = 0; i < pa.size(); ++i) {
    REQUIRE(pa[i].name == pb[i].name);
    flow::for_each_element(pa[i], [&](int64_t, int64_t offset) {
      worst = std::max(worst, std::abs(pa[i].data[offset] - pb[i].data[offset]));
    });
  }
  return worst;
}

using testdata::load_error;

}  // namespace

TEST_CASE("a saved model loads back with identical weights, metadata and outputs", "[model_file]") {
  for (Variant v : {Variant::MG, Variant::SMG, Variant::STMG}) {
    INFO(flow::variant_name(v));
    flow::FlowModel model = flow::make_random_model(v, small_hyper(), 21);
    model.fps = 30;
    const std::string path = temp_file("model.safetensors");
    flow::save_model(path, model);
    flow::FlowModel back = flow::load_model(path);
    CHECK(back.variant == v);
    CHECK(back.hyper.flow_steps == 2);
    CHECK(back.hyper.stgcn_channels == 5);
    CHECK(back.fps == 30);
    CHECK(back.bone_lengths == model.bone_lengths);
    CHECK(back.seed_poses == model.seed_poses);
    CHECK(back.seed_controls == model.seed_controls);
    CHECK(back.norm.pose_std == model.norm.pose_std);
    CHECK(back.license == model.license);
    CHECK(back.training == model.training);
    CHECK(max_parameter_difference(model, back) == 0.0f);
    CHECK(back.flow_steps[1].invconv.W == model.flow_steps[1].invconv.W);  // derived buffers rebuilt

    flow::FlowModel half = model;
    flow::set_weight_format(half, flow::WeightFormat::F16);
    CHECK(half.flow_steps[0].cond.lstm.weight.isApprox(model.flow_steps[0].cond.lstm.weight, 1e-3f));
    flow::save_model(path, half);
    const flow::SafeTensors file = flow::read_safetensors(path);
    for (const auto& [name, tensor] : file.tensors) {  // the LSTM and output matrices, and only they
      const bool matrix =
          name.find(".lstm.weight_") != std::string::npos || name.find(".out.weight") != std::string::npos;
      INFO(name);
      CHECK((tensor.dtype == flow::DType::F16) == matrix);
    }
    flow::FlowModel back16 = flow::load_model(path);
    CHECK(flow::weight_format(back16) == flow::WeightFormat::F16);
    CHECK(max_parameter_difference(half, back16) == 0.0f);
    CHECK(back16.seed_poses == model.seed_poses);  // normalization and seed stay float32
    CHECK(flow::weight_format(back) == flow::WeightFormat::F32);
  }
}

// SMG on the raw history and STMG with an ST-GCN in every step: the encoder is named in the file and
// read back (stmg.safetensors ships per_step).
TEST_CASE("files keep the history encoder they name", "[model_file]") {
  const std::pair<Variant, flow::HistoryEncoder> cases[] = {{Variant::SMG, flow::HistoryEncoder::Raw},
                                                            {Variant::STMG, flow::HistoryEncoder::PerStep}};
  for (const auto& [variant, encoder] : cases) {
    INFO(flow::variant_name(variant));
    flow::Hyperparameters hyper = small_hyper();
    hyper.encoder = encoder;
    flow::FlowModel model = flow::make_random_model(variant, hyper, 3);
    const flow::SafeTensors file = flow::model_to_safetensors(model);
    CHECK(nlohmann::json::parse(file.metadata.at("hyperparameters")).at("encoder") == flow::encoder_name(encoder));
    flow::FlowModel back = flow::model_from_safetensors(file, "encoder.safetensors");
    CHECK(back.hyper.encoder == encoder);
    CHECK(max_parameter_difference(model, back) == 0.0f);
  }
}

TEST_CASE("random models are deterministic for a seed and non-trivial", "[model_file]") {
  flow::FlowModel a = flow::make_random_model(Variant::STMG, small_hyper(), 5);
  flow::FlowModel b = flow::make_random_model(Variant::STMG, small_hyper(), 5);
  flow::FlowModel c = flow::make_random_model(Variant::STMG, small_hyper(), 6);
  CHECK(max_parameter_difference(a, b) == 0.0f);
  CHECK(max_parameter_difference(a, c) > 0.1f);
  CHECK(a.seed_poses == b.seed_poses);
  for (const flow::FlowStep& step : a.flow_steps) {
    CHECK(step.cond.out.weight.norm() > 0.1f);
    CHECK(!step.invconv.P.isIdentity());
    CHECK(step.invconv.L.norm() > 0.01f);
  }
}

TEST_CASE("the shipped sizes have comparable parameter counts and files under 16 MB", "[model_file]") {
  std::vector<int64_t> counts;
  for (Variant v : {Variant::MG, Variant::SMG, Variant::STMG}) {
    const flow::FlowModel model = flow::make_random_model(v, flow::default_hyperparameters(v), 1);
    const std::string path = temp_file(std::string(flow::variant_name(v)) + ".safetensors");
    flow::save_model(path, model);
    const auto bytes = std::filesystem::file_size(path);
    INFO(flow::variant_name(v) << ": " << flow::parameter_count(model) << " parameters, " << bytes << " bytes");
    CHECK(bytes < 16u * 1000 * 1000);
    counts.push_back(flow::parameter_count(model));
    std::filesystem::remove(path);
  }
  const auto [lo, hi] = std::minmax_element(counts.begin(), counts.end());
  CHECK(double(*hi) / double(*lo) < 1.2);
}

TEST_CASE("model files that are not what they claim give clear errors", "[model_file]") {
  const flow::FlowModel model = flow::make_random_model(Variant::SMG, small_hyper(), 3);
  const flow::SafeTensors good = flow::model_to_safetensors(model);
  CHECK(load_error(good).empty());
  flow::SafeTensors file = good;

  SECTION("missing tensor") {
    file.tensors.erase("steps.1.cond.sgcn.0.importance");
    CHECK_THAT(load_error(file), Catch::Contains("missing tensor 'steps.1.cond.sgcn.0.importance'"));
  }
  SECTION("wrong shape") {
    const float zeros[8] = {};
    file.tensors["steps.0.actnorm.bias"] = flow::tensor_from_floats({8}, zeros);
    CHECK_THAT(load_error(file), Catch::Contains("'steps.0.actnorm.bias' has shape [8], expected [63]"));
  }
  SECTION("integer dtype") {
    flow::Tensor& t = file.tensors["norm.pose_std"];
    t.dtype = flow::DType::I32;
    CHECK_THAT(load_error(file), Catch::Contains("expected a floating-point type"));
  }
  SECTION("variant metadata naming a different model") {
    file.metadata["variant"] = "STMG";  // the same blocks, but a temporal kernel of 3 where SMG's is 1
    CHECK_THAT(load_error(file), Catch::Contains("'encoder.0.tcn.weight' has shape [5, 5, 1], expected [5, 5, 3]"));
    file.metadata["variant"] = "MG";
    CHECK_THAT(load_error(file), Catch::Contains("steps.0.invconv.P' has shape [3, 3], expected [63, 63]"));
    file.metadata["variant"] = "XG";
    CHECK_THAT(load_error(file), Catch::Contains("unknown variant 'XG'"));
  }
  SECTION("hyperparameters that do not match the tensors") {
    file.metadata["hyperparameters"] = R"({"K": 3, "hidden": 7, "history": 3, "sgcn_layers": 2,
        "sgcn_channels": 4, "stgcn_layers": 1, "stgcn_channels": 5, "encoder": "shared"})";
    CHECK_THAT(load_error(file), Catch::Contains("missing tensor 'steps.2.actnorm.bias'"));
    file.metadata["hyperparameters"] = R"({"K": 2, "encoder": "shared"})";
    CHECK_THAT(load_error(file), Catch::Contains("'hidden' is missing"));
    file.metadata["hyperparameters"] = R"({"K": 2, "hidden": 7, "history": 3, "sgcn_layers": 2,
        "sgcn_channels": 4, "stgcn_layers": 1, "stgcn_channels": 5, "encoder": "per_step"})";
    CHECK_THAT(load_error(file), Catch::Contains("encoder = per_step is not one SMG has"));
    file.metadata["hyperparameters"] = R"({"K": 2, "hidden": 7, "history": 3, "sgcn_layers": 2,
        "sgcn_channels": 4, "stgcn_layers": 1, "stgcn_channels": 5})";
    CHECK_THAT(load_error(file), Catch::Contains("'encoder' is missing"));
    file.metadata["hyperparameters"] = "{K: 2";
    CHECK_THAT(load_error(file), Catch::Contains("'hyperparameters' is not valid JSON"));
  }
  SECTION("an extra tensor") {
    file.tensors["steps.0.cond.stgcn.readout.bias"] = good.tensors.at("norm.control_mean");
    CHECK_THAT(load_error(file), Catch::Contains("unexpected tensor 'steps.0.cond.stgcn.readout.bias'"));
  }
  SECTION("a removed feature: the version that had it is named") {
    file.metadata["format_version"] = "1";
    CHECK_THAT(load_error(file), Catch::Contains("format_version 1 was last read by flowstep 0.8.0"));
    file = good;
    nlohmann::json hyper = nlohmann::json::parse(good.metadata.at("hyperparameters"));
    hyper["shift"] = false;  // as 0.8.0 wrote every file: read
    file.metadata["hyperparameters"] = hyper.dump();
    CHECK(load_error(file).empty());
    hyper["shift"] = "horizontal";
    file.metadata["hyperparameters"] = hyper.dump();
    CHECK_THAT(load_error(file), Catch::Contains("the pose shift, which flowstep 0.8.0 had"));
  }
  SECTION("format and version") {
    file.metadata["format"] = "something-else";
    CHECK_THAT(load_error(file), Catch::Contains("not a flowstep model"));
    file = good;
    file.metadata["format_version"] = "3";
    CHECK_THAT(load_error(file), Catch::Contains("unsupported format_version '3' (this build reads 2)"));
    file = good;
    file.metadata.erase("skeleton");
    CHECK_THAT(load_error(file), Catch::Contains("no 'skeleton'"));
  }
  SECTION("bad values") {
    std::vector<float> values = flow::tensor_to_floats(file.tensors["steps.1.cond.out.weight"], "w");
    values[3] = std::nanf("");
    file.tensors["steps.1.cond.out.weight"] =
        flow::tensor_from_floats(file.tensors["steps.1.cond.out.weight"].shape, values.data());
    CHECK_THAT(load_error(file), Catch::Contains("contains NaN"));
    file = good;
    const float not_a_permutation[9] = {1, 1, 0, 0, 0, 0, 0, 0, 1};
    file.tensors["steps.0.invconv.P"] = flow::tensor_from_floats({3, 3}, not_a_permutation);
    CHECK_THAT(load_error(file), Catch::Contains("not a permutation"));
    file = good;
    const float zero_std[3] = {1, 0, 1};
    file.tensors["norm.control_std"] = flow::tensor_from_floats({3}, zero_std);
    CHECK_THAT(load_error(file), Catch::Contains("'norm.control_std' must be positive"));
    file = good;
    file.metadata["fps"] = "fast";
    CHECK_THAT(load_error(file), Catch::Contains("'fps' = 'fast'"));
  }
  SECTION("a seed shorter than the history") {
    const float pose[63] = {};
    file.tensors["seed.poses"] = flow::tensor_from_floats({1, 63}, pose);
    CHECK_THAT(load_error(file), Catch::Contains("S >= history"));
  }
  SECTION("a different skeleton") {
    file.metadata["skeleton"] = flow::model_to_safetensors(model).metadata["skeleton"];
    std::string& s = file.metadata["skeleton"];
    s.replace(s.find("LKnee"), 5, "Knee_");
    CHECK_THAT(load_error(file), Catch::Contains("a different skeleton"));
  }
  SECTION("a truncated file") {
    const std::string path = temp_file("truncated.safetensors");
    flow::write_safetensors(path, good);
    std::filesystem::resize_file(path, std::filesystem::file_size(path) - 100);
    CHECK_THROWS_AS(flow::load_model(path), flow::Error);
  }
}
