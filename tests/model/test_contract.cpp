// test_contract.cpp — the model contract written once (flow/model/contract.h): ranges, JSON, the blocks
// each variant has, what removed features' files get, and the carried pose against the controls' own
// integration.
#include "flow/core/error.h"
#include "flow/model/contract.h"
#include "flow/model/flow_model.h"
#include "flow/model/model_file.h"
#include "flow/motion/features.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <random>

using flow::HistoryEncoder;
using flow::Variant;

namespace {

std::string error_of(Variant v, const flow::Hyperparameters& h) {
  try {
    flow::validate(v, h);
  } catch (const flow::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("contract: one table of ranges, checked for the blocks a model has", "[contract]") {
  flow::Hyperparameters h = flow::default_hyperparameters(Variant::STMG);
  CHECK(error_of(Variant::STMG, h).empty());
  h.flow_steps = 65;
  CHECK_THAT(error_of(Variant::STMG, h), Catch::Contains("K = 65 is outside [1, 64]"));
  h = flow::default_hyperparameters(Variant::MG);
  h.stgcn_channels = 0;  // MG has no history graph: not its business
  CHECK(error_of(Variant::MG, h).empty());
  h.hidden = 5000;
  CHECK_THAT(error_of(Variant::MG, h), Catch::Contains("hidden = 5000 is outside [1, 4096]"));
  h = flow::default_hyperparameters(Variant::SMG);
  h.stgcn_channels = 0;
  CHECK_THAT(error_of(Variant::SMG, h), Catch::Contains("stgcn_channels = 0"));
  h.encoder = HistoryEncoder::Raw;  // SMG on the raw history: no history graph to size
  CHECK(error_of(Variant::SMG, h).empty());
  h.encoder = HistoryEncoder::PerStep;
  CHECK_THAT(error_of(Variant::SMG, h), Catch::Contains("encoder = per_step is not one SMG has"));
  CHECK_THAT(error_of(Variant::STMG, flow::Hyperparameters{8, 128, 10, 2, 16, 2, 16, HistoryEncoder::Raw}),
             Catch::Contains("not one STMG has"));
  // The engine and the trainer build from this one rule: a model the contract accepts is one the engine makes.
  CHECK_THROWS_WITH(flow::make_flow_model(Variant::MG, flow::Hyperparameters{100}), Catch::Contains("K = 100"));
}

TEST_CASE("contract: JSON round trip; the encoder named, the removed shift refused", "[contract]") {
  for (Variant v : {Variant::MG, Variant::SMG, Variant::STMG}) {
    flow::Hyperparameters h = flow::default_hyperparameters(v);
    h.hidden = 77;
    if (v == Variant::STMG) h.encoder = HistoryEncoder::PerStep;
    const nlohmann::json j = flow::hyperparameters_json(v, h);
    const flow::Hyperparameters back = flow::parse_hyperparameters(v, j);
    CHECK(back.hidden == 77);
    CHECK(back.encoder == flow::history_encoder(v, h));
    CHECK_FALSE(j.contains("shift"));
    nlohmann::json old = j;  // files of 0.8.0 and before name "shift": false
    old["shift"] = false;
    CHECK(flow::parse_hyperparameters(v, old).encoder == back.encoder);
    old.erase("encoder");  // format 1 implied the encoder by the variant: no longer read
    CHECK_THROWS_WITH(flow::parse_hyperparameters(v, old), Catch::Contains("'encoder' is missing"));
  }
  CHECK(flow::hyperparameters_json(Variant::MG, flow::Hyperparameters{}).at("encoder") == "raw");
  nlohmann::json bad = flow::hyperparameters_json(Variant::STMG, flow::default_hyperparameters(Variant::STMG));
  bad["encoder"] = "sideways";
  CHECK_THROWS_WITH(flow::parse_hyperparameters(Variant::STMG, bad),
                    Catch::Contains("'encoder' is missing or not one of"));
  bad["encoder"] = "shared";
  for (const nlohmann::json& removed : {nlohmann::json(true), nlohmann::json("horizontal")}) {
    bad["shift"] = removed;
    CHECK_THROWS_WITH(flow::parse_hyperparameters(Variant::STMG, bad),
                      Catch::Contains("'shift' = " + flow::quote_input(removed.dump()) +
                                      " is the pose shift, which flowstep 0.8.0 had"));
  }
  // A value of any size is quoted cut, never whole (the messages' 80-byte rule).
  bad["shift"] = std::string(100000, 'x');
  try {
    flow::parse_hyperparameters(Variant::STMG, bad);
    FAIL("a shift was accepted");
  } catch (const flow::Error& e) {
    CHECK(std::string(e.what()).size() < 400);
  }
}

TEST_CASE("contract: the pose predictor is optional in the JSON, and sized", "[contract]") {
  flow::Hyperparameters h = flow::default_hyperparameters(Variant::MG);
  CHECK_FALSE(flow::hyperparameters_json(Variant::MG, h).contains("predictor"));  // files without one unchanged
  h.predictor = 256;
  const nlohmann::json j = flow::hyperparameters_json(Variant::MG, h);
  CHECK(j.at("predictor") == 256);
  CHECK(flow::parse_hyperparameters(Variant::MG, j).predictor == 256);
  nlohmann::json bad = j;
  bad["predictor"] = "wide";
  CHECK_THROWS_WITH(flow::parse_hyperparameters(Variant::MG, bad), Catch::Contains("'predictor' is not an integer"));
  bad["predictor"] = 5000;
  CHECK_THROWS_WITH(flow::parse_hyperparameters(Variant::MG, bad),
                    Catch::Contains("predictor = 5000 is outside [0, 4096]"));
}

TEST_CASE("contract: the blocks and LSTM input of each variant", "[contract]") {
  const flow::Hyperparameters h{8, 128, 10, 2, 16, 2, 16, HistoryEncoder::Shared};
  CHECK(flow::input_layout(Variant::MG, h, 0).total() == 31 + 630 + 33);
  CHECK(flow::input_layout(Variant::MG, h, 1).total() == 32 + 630 + 33);
  CHECK(flow::input_layout(Variant::SMG, h, 0).total() == 21 * 16 + 21 * 16 + 33);
  CHECK(flow::temporal_kernel(Variant::SMG) == 1);
  CHECK(flow::temporal_kernel(Variant::STMG) == 3);
  // A shared encoder is one network of the model, not one per step.
  flow::FlowModel model = flow::make_flow_model(Variant::STMG, flow::Hyperparameters{3, 8, 4, 1, 4, 2, 6});
  int encoder = 0, per_step = 0;
  for (const flow::ParameterView& p : flow::list_parameters(model)) {
    encoder += p.name.rfind("encoder.", 0) == 0;
    per_step += p.name.find(".cond.stgcn.") != std::string::npos;
  }
  CHECK(encoder > 0);
  CHECK(per_step == 0);
  CHECK(model.encoder.kernel == 3);
}

TEST_CASE("the carried pose moves the previous pose by the controls: a world-fixed point lands where it is",
          "[contract]") {
  // Points fixed in the world, seen from a root that walks and turns by random controls: their body-frame
  // positions at t-1, carried by c_t, must be their positions at t (features.h's conventions).
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> step(-0.06f, 0.08f), turn(-0.15f, 0.15f), where(-2.0f, 2.0f);
  const int frames = 12;
  Eigen::MatrixXf controls(3, frames);
  for (int t = 0; t < frames; ++t) controls.col(t) << step(rng), 0.3f * step(rng), turn(rng);
  const std::vector<flow::RootState> root = flow::integrate_controls({0.3, -0.2, 0.4}, controls);
  Eigen::MatrixXf world(3, flow::kMarkers);
  for (int j = 0; j < flow::kMarkers; ++j) world.col(j) << where(rng), 0.1f + 0.08f * j, where(rng);
  const auto local = [&](int t) {  // body frame of t: R_y(-heading) (world - root)
    Eigen::VectorXf pose(flow::kPoseDim);
    const double c = std::cos(root[t].heading), s = std::sin(root[t].heading);
    for (int j = 0; j < flow::kMarkers; ++j) {
      const double dx = world(0, j) - root[t].x, dz = world(2, j) - root[t].z;
      pose.segment<3>(3 * j) << float(c * dx - s * dz), world(1, j), float(s * dx + c * dz);
    }
    return pose;
  };

  flow::Hyperparameters h = flow::default_hyperparameters(Variant::MG);
  h.history = 2;
  flow::FlowModel model = flow::make_random_model(Variant::MG, h, 9);  // non-trivial normalization
  const flow::Normalization& n = model.norm;
  const auto standardize = [&](const Eigen::VectorXf& v, const Eigen::VectorXf& mean, const Eigen::VectorXf& std) {
    return Eigen::VectorXf((v - mean).cwiseQuotient(std));
  };
  for (int t = 2; t < frames; ++t) {
    Eigen::MatrixXf history(2 * flow::kPoseDim, 1), c(3 * 3, 1), carried(flow::kPoseDim, 1);
    history.col(0) << standardize(local(t - 2), n.pose_mean, n.pose_std),
        standardize(local(t - 1), n.pose_mean, n.pose_std);
    for (int i = 0; i < 3; ++i)
      c.col(0).segment<3>(3 * i) = standardize(controls.col(t - 2 + i), n.control_mean, n.control_std);
    flow::carried_pose(model, history, c, carried);
    const Eigen::VectorXf expected = standardize(local(t), n.pose_mean, n.pose_std);
    const auto metres = [&](const Eigen::VectorXf& d) { return d.cwiseProduct(n.pose_std).cwiseAbs().maxCoeff(); };
    CHECK(metres(carried.col(0) - expected) < 1e-5f);

    // A marker missing in the previous frame (raw zero) is not carried; the others are as before.
    history.col(0).segment<3>(flow::kPoseDim + 3 * 4) =
        standardize(Eigen::VectorXf::Zero(flow::kPoseDim), n.pose_mean, n.pose_std).segment<3>(12);
    flow::carried_pose(model, history, c, carried);
    CHECK(carried.col(0).segment<3>(12).isZero());
    Eigen::VectorXf others = carried.col(0) - expected;
    others.segment<3>(12).setZero();
    CHECK(metres(others) < 1e-5f);
  }
}

TEST_CASE("the shipped model files load as the models they describe", "[contract][model_file]") {
  for (const char* name : {"mg", "smg", "stmg", "stmg-shared", "mg-robust", "stmg-robust"}) {
    const std::string path = std::string(FLOWSTEP_SOURCE_DIR) + "/assets/models/" + name + ".safetensors";
    if (!std::filesystem::exists(path)) continue;
    INFO(path);
    const flow::SafeTensors original = flow::read_safetensors(path);
    const flow::FlowModel model = flow::model_from_safetensors(original, path);
    // A format-2 file names its encoder.
    const std::string expected =
        nlohmann::json::parse(original.metadata.at("hyperparameters")).at("encoder").get<std::string>();
    CHECK(flow::encoder_name(flow::history_encoder(model.variant, model.hyper)) == expected);
    // Saved again, a model is a format-2 file with the same outputs.
    const flow::SafeTensors file = flow::model_to_safetensors(model);
    CHECK(file.metadata.at("format_version") == "2");
    const flow::FlowModel again = flow::model_from_safetensors(file, "resaved");
    CHECK(again.hyper.encoder == model.hyper.encoder);
    CHECK(flow::parameter_count(again) == flow::parameter_count(model));
  }
}
