// test_cli_ranges.cpp — commands held to what the model was trained on (flow/model/control_range.h).
#include "flow/exchange/clip_io.h"
#include "flow/io/npz.h"
#include "flow/model/control_range.h"
#include "flow/model/development_model.h"
#include "flow/model/model_file.h"
#include "flow/motion/features.h"
#include "flow/motion/synthetic_walk.h"
#include "tests/cli_run.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

namespace {

namespace fs = std::filesystem;
using testcli::flowstep;
using testcli::one_line_error;

struct Files {
  std::string dir, trained, recorded, untrained, walk;
};

const Files& files() {
  static const Files f = [] {
    Files out;
    out.dir = testdata::temp_dir() + "/cli_ranges";
    fs::create_directories(out.dir);
    flow::FlowModel model = flow::make_development_model(flow::Variant::MG, 9, flow::small_hyperparameters());
    out.untrained = out.dir + "/untrained.safetensors";
    flow::save_model(out.untrained, model);
    // A file that says it was trained but records no range: derived from its normalization.
    model.norm.control_mean = Eigen::VectorXf::Zero(3);
    model.norm.control_mean[0] = 0.05f;  // per frame: 1 m/s forward at 20 fps
    model.norm.control_std = Eigen::VectorXf::Zero(3);
    model.norm.control_std << 0.025f, 0.005f, 0.01f;
    model.training = R"({"steps": 100})";
    out.trained = out.dir + "/trained.safetensors";
    flow::save_model(out.trained, model);
    model.training = R"({"steps": 100, "control_range": {"forward_m_s": [-0.5, 2.5], "sideways_m_s": [-0.3, 0.3],)"
                     R"( "turn_rad_s": [-1.0, 1.0], "source": "training controls, 0.1 to 99.9 percentile"}})";
    out.recorded = out.dir + "/recorded.safetensors";
    flow::save_model(out.recorded, model);

    flow::WalkOptions o;
    o.seconds = 3.0f;
    out.walk = out.dir + "/walk.npz";
    flow::save_clip_npz(out.walk, flow::synthetic_walk(o).clip);
    return out;
  }();
  return f;
}

}  // namespace

TEST_CASE("a model's control range: recorded, derived from its normalization, or none", "[ranges]") {
  const Files& f = files();
  const flow::ControlRange derived = flow::control_range(flow::load_model(f.trained));
  CHECK(derived.low[0] == Approx((0.05 - 4 * 0.025) * 20));
  CHECK(derived.high[0] == Approx((0.05 + 4 * 0.025) * 20));
  CHECK(derived.high[1] == Approx(4 * 0.005 * 20));
  CHECK(derived.source.find("normalization") != std::string::npos);
  const flow::ControlRange recorded = flow::control_range(flow::load_model(f.recorded));
  CHECK(recorded.high[0] == Approx(2.5));
  CHECK(recorded.low[2] == Approx(-1.0));
  CHECK(recorded.source == "training controls, 0.1 to 99.9 percentile");
  CHECK(flow::control_range(flow::load_model(f.untrained)).contains(Eigen::Vector3f(1e9f, 0, 0)));

  // The record the trainer writes from its controls: the 0.1 and 99.9 percentiles per axis.
  Eigen::MatrixXf controls = Eigen::MatrixXf::Zero(3, 10001);
  for (int t = 0; t <= 10000; ++t) controls(0, t) = 0.1f * t / 10000.0f;  // 0 .. 2 m/s at 20 fps
  const nlohmann::json j = flow::control_range_json(controls, 20.0f);
  CHECK(j["forward_m_s"][0].get<double>() == Approx(0.002).margin(1e-3));
  CHECK(j["forward_m_s"][1].get<double>() == Approx(1.998).margin(1e-3));
}

TEST_CASE("the shipped models' ranges hold a walk and a run, and refuse 50 m/s", "[ranges][model_file]") {
  for (const char* name : {"stmg", "mg", "smg"}) {
    const std::string path = std::string(FLOWSTEP_SOURCE_DIR) + "/assets/models/" + name + ".safetensors";
    if (!fs::exists(path)) continue;
    const flow::ControlRange r = flow::control_range(flow::load_model(path));
    INFO(name << ": " << flow::describe(r));
    CHECK(r.contains(Eigen::Vector3f(1.4f, 0, 0)));
    CHECK(r.contains(Eigen::Vector3f(3.0f, 0, 0.5f)));
    CHECK_FALSE(r.contains(Eigen::Vector3f(50.0f, 0, 0)));
    CHECK_FALSE(r.contains(Eigen::Vector3f(1.0f, 0, 20.0f)));
  }
}

TEST_CASE("generate --constant beyond the model's range is refused, naming the range", "[cli][ranges]") {
  const Files& f = files();
  const std::string out = f.dir + "/fast.npz";
  for (const char* constant : {"50,0,0", "1e9,0,0", "1,0,720"}) {
    const testcli::Run r =
        flowstep("generate --model " + f.recorded + " --constant " + std::string(constant) + " --frames 5 -o " + out);
    INFO(r.err);
    CHECK(r.status == 1);
    CHECK(one_line_error(r));
    CHECK(r.err.find("beyond what " + f.recorded + " was trained on") != std::string::npos);
    CHECK(r.err.find("forward -0.50..2.50 m/s") != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
  CHECK(flowstep("generate --model " + f.recorded + " --constant 1.2,0,10 --frames 5 -o " + out).status == 0);
  // An untrained file has no range to hold to.
  CHECK(flowstep("generate --model " + f.untrained + " --constant 50,0,0 --frames 5 -o " + out).status == 0);
}

TEST_CASE("generate --controls beyond the range is clamped, with a note", "[cli][ranges]") {
  const Files& f = files();
  flow::WalkOptions o;
  o.seconds = 3.0f;
  o.speed = 4.0f;  // faster than recorded.safetensors' 2.5 m/s
  const std::string fast = f.dir + "/fast_walk.npz", out = f.dir + "/clamped.npz";
  flow::save_clip_npz(fast, flow::synthetic_walk(o).clip);
  const testcli::Run r = flowstep("generate --model " + f.recorded + " --seed-clip " + fast + " --controls " + fast +
                                  " --frames 20 -o " + out);
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.err.find("held to the model's range") != std::string::npos);
  const std::vector<float> controls = flow::npy_to_floats(flow::read_npz(out).at("controls"), "controls");
  for (size_t t = 0; t < controls.size() / 3; ++t) CHECK(controls[3 * t] * 20.0f <= 2.5f + 1e-4f);
}
