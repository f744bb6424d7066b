// test_cli_generate.cpp — `flowstep generate`, `reconstruct` and `score` run as a user would: the
// built binary on a random-weight model saved to a temporary directory.
#include "flow/exchange/clip_io.h"
#include "flow/io/npz.h"
#include "flow/model/development_model.h"
#include "flow/model/model_file.h"
#include "flow/motion/features.h"
#include "flow/motion/synthetic_walk.h"
#include "tests/cli_run.h"
#include "tests/generated_walk.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

namespace fs = std::filesystem;

using testcli::flowstep;
using testcli::one_line_error;
using testcli::Run;

// A saved model and a saved walk clip, made once.
struct Files {
  std::string dir, model, clip;
};

const Files& files() {
  static const Files f = [] {
    Files out;
    out.dir = testdata::temp_dir() + "/cli_generate";
    fs::create_directories(out.dir);
    out.model = out.dir + "/stmg.safetensors";
    out.clip = out.dir + "/walk.npz";
    flow::save_model(out.model, flow::make_development_model(flow::Variant::STMG, 31, flow::small_hyperparameters()));
    flow::WalkOptions o;
    o.seconds = 3.0f;
    flow::save_clip_npz(out.clip, flow::synthetic_walk(o).clip);
    return out;
  }();
  return f;
}

std::vector<int64_t> shape(const flow::NpzArchive& a, const std::string& name) { return a.at(name).shape; }

}  // namespace

TEST_CASE("cli generate: writes the documented arrays", "[cli][generate]") {
  const Files& f = files();
  const std::string out = f.dir + "/gen.npz";
  const Run r = flowstep("generate --model " + f.model +
                         " --constant 1.2,0,10 --frames 40 --missing left-leg "
                         "--seed 5 -o " +
                         out);
  INFO(r.err);
  REQUIRE(r.status == 0);
  const flow::NpzArchive a = flow::read_npz(out);
  CHECK(shape(a, "markers") == std::vector<int64_t>{40, 21, 3});
  CHECK(shape(a, "controls") == std::vector<int64_t>{40, 3});
  CHECK(shape(a, "fps").empty());
  CHECK(shape(a, "log_likelihood") == std::vector<int64_t>{40});
  CHECK(shape(a, "diverged").empty());
  CHECK(shape(a, "diverged_frame").empty());
  CHECK(shape(a, "missing") == std::vector<int64_t>{21});
  CHECK(flow::npy_to_ints(a.at("diverged"), "diverged")[0] == 0);
  CHECK(flow::npy_to_ints(a.at("diverged_frame"), "diverged_frame")[0] == -1);
  CHECK(flow::npy_to_ints(a.at("missing"), "missing")[flow::LKnee] == 1);
  const std::vector<float> controls = flow::npy_to_floats(a.at("controls"), "controls");
  const Eigen::Vector3f expected = flow::controls_from_rates(1.2f, 0.0f, 10.0f, 20.0f);
  CHECK(controls[3 * 39 + 0] == Approx(expected[0]));
  CHECK(controls[3 * 39 + 2] == Approx(expected[2]));
  for (float v : flow::npy_to_floats(a.at("log_likelihood"), "ll")) REQUIRE(std::isfinite(v));

  // The same seed gives the same file contents; another seed does not.
  REQUIRE(flowstep("generate --model " + f.model + " --constant 1.2,0,10 --frames 40 --missing left-leg --seed 5 -o " +
                   f.dir + "/gen2.npz")
              .status == 0);
  REQUIRE(flowstep("generate --model " + f.model + " --constant 1.2,0,10 --frames 40 --missing left-leg --seed 6 -o " +
                   f.dir + "/gen3.npz")
              .status == 0);
  const auto markers = [](const std::string& p) { return flow::npy_to_floats(flow::read_npz(p).at("markers"), p); };
  CHECK(markers(out) == markers(f.dir + "/gen2.npz"));
  CHECK(markers(out) != markers(f.dir + "/gen3.npz"));
}

TEST_CASE("cli generate: --lock-feet locks the legs only and says so in the metadata", "[cli][generate][foot_lock]") {
  const Files& f = files();
  const std::string raw = f.dir + "/raw.npz", locked = f.dir + "/locked.npz";
  // A shipped model plants its feet, so the lock engages; a random one's feet may never settle.
  const std::string shipped = testgen::shipped_model("mg");
  const std::string common = "generate --model " + (shipped.empty() ? f.model : shipped) + " --seed-clip " + f.clip +
                             " --frames 30 --seed 4 -o ";
  REQUIRE(flowstep(common + raw).status == 0);
  const Run r = flowstep(common + locked + " --lock-feet");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.err, Catch::Contains("feet locked live on"));
  if (!shipped.empty()) CHECK_THAT(r.err, !Catch::Contains("on 0 frames"));
  const auto feet = [](const std::string& p) {
    const flow::NpzArchive archive = flow::read_npz(p);
    const auto& bytes = archive.at("metadata").bytes;
    return nlohmann::json::parse(std::string(bytes.begin(), bytes.end()))["feet"].get<std::string>();
  };
  CHECK(feet(raw) == "raw");
  CHECK(feet(locked) == "locked");
  // The first frame: the same sample, only the six leg markers below the hips may differ.
  const std::vector<float> a = flow::npy_to_floats(flow::read_npz(raw).at("markers"), raw);
  const std::vector<float> b = flow::npy_to_floats(flow::read_npz(locked).at("markers"), locked);
  for (int m = 0; m < flow::kMarkers; ++m) {
    const bool leg = m == flow::LKnee || m == flow::RKnee || m == flow::LHeel || m == flow::RHeel || m == flow::LToe ||
                     m == flow::RToe;
    if (!leg)
      for (int k = 0; k < 3; ++k) CHECK(a[size_t(3 * m + k)] == b[size_t(3 * m + k)]);
  }
}

TEST_CASE("cli generate: a seed clip drives it with its own controls", "[cli][generate]") {
  const Files& f = files();
  const std::string out = f.dir + "/seeded.npz";
  const Run r = flowstep("generate --model " + f.model + " --seed-clip " + f.clip + " --frames 30 -o " + out);
  INFO(r.err);
  REQUIRE(r.status == 0);
  const flow::NpzArchive a = flow::read_npz(out);
  CHECK(shape(a, "markers") == std::vector<int64_t>{30, 21, 3});
  const flow::Features walk = flow::to_features(flow::load_clip(f.clip));
  const std::vector<float> controls = flow::npy_to_floats(a.at("controls"), "controls");
  const int history = flow::small_hyperparameters().history;
  CHECK(controls[0] == Approx(walk.controls(0, history)));
  // Too many frames for the clip's controls: an error that says so.
  const Run long_run =
      flowstep("generate --model " + f.model + " --controls " + f.clip + " --frames 500 -o " + out + ".long.npz");
  CHECK(one_line_error(long_run));
  CHECK_THAT(long_run.err, Catch::Contains("--constant"));
  CHECK_FALSE(fs::exists(out + ".long.npz"));
}

TEST_CASE("cli generate: bad input is a one-line error and leaves no file", "[cli][generate]") {
  const Files& f = files();
  const std::string out = f.dir + "/bad.npz";
  const std::string common = " --frames 10 -o " + out;
  const Run cases[] = {
      flowstep("generate --model " + f.dir + "/missing.safetensors --constant 1,0,0" + common),
      flowstep("generate --model " + f.model + " --missing LKnee,Elbow" + common),
      flowstep("generate --model " + f.model + " --constant 1,0" + common),
      flowstep("generate --model " + f.model + " --constant 1,x,0" + common),
      flowstep("generate --model " + f.model + " --temperature -1" + common),
      flowstep("generate --model " + f.clip + common),  // not a model
  };
  for (const Run& r : cases) {
    INFO(r.err);
    CHECK(one_line_error(r));
  }
  CHECK_THAT(cases[1].err, Catch::Contains("Elbow"));
  CHECK_THAT(cases[2].err, Catch::Contains("--constant"));
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("cli reconstruct: fills the masked markers and stores the mask", "[cli][reconstruct]") {
  const Files& f = files();
  const std::string out = f.dir + "/rec.npz";
  const Run r = flowstep("reconstruct --model " + f.model + " --clip " + f.clip +
                         " --missing right-arm --frames 10:40 "
                         "--mode forward -o " +
                         out);
  INFO(r.err);
  REQUIRE(r.status == 0);
  const flow::NpzArchive a = flow::read_npz(out);
  const flow::Clip clip = flow::load_clip(f.clip);
  const int frames = clip.frames();
  CHECK(shape(a, "markers") == std::vector<int64_t>{frames, 21, 3});
  CHECK(shape(a, "missing") == std::vector<int64_t>{frames, 21});
  CHECK(shape(a, "log_likelihood") == std::vector<int64_t>{frames});
  CHECK(shape(a, "diverged_frame").empty());
  const std::vector<float> markers = flow::npy_to_floats(a.at("markers"), "markers");
  const std::vector<int64_t> missing = flow::npy_to_ints(a.at("missing"), "missing");
  int changed_observed = 0, changed_missing = 0, masked = 0;
  for (int t = 0; t < frames; ++t)
    for (int j = 0; j < flow::kMarkers; ++j) {
      bool same = true;
      for (int c = 0; c < 3; ++c) same = same && markers[size_t(63 * t + 3 * j + c)] == clip.markers(3 * j + c, t);
      const bool gone = missing[size_t(21 * t + j)] != 0;
      masked += gone;
      (gone ? changed_missing : changed_observed) += !same;
    }
  CHECK(masked == 30 * 4);
  CHECK(changed_observed == 0);
  CHECK(changed_missing > 0);

  CHECK(one_line_error(flowstep("reconstruct --model " + f.model + " --clip " + f.clip +
                                " --missing right-arm --frames 40:10 -o " + out + "x")));
  CHECK(one_line_error(flowstep("reconstruct --model " + f.model + " --clip " + f.clip +
                                " --missing right-arm --mode sideways -o " + out + "x")));
  CHECK_FALSE(fs::exists(out + "x"));
}

TEST_CASE("cli score: JSON with the mean and per-frame log-likelihood", "[cli][score]") {
  const Files& f = files();
  const Run r = flowstep("score --model " + f.model + " --clip " + f.clip);
  INFO(r.err);
  REQUIRE(r.status == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const int frames = flow::load_clip(f.clip).frames(), history = flow::small_hyperparameters().history;
  REQUIRE(j.at("per_frame").size() == size_t(frames));
  CHECK(j.at("per_frame")[0].is_null());
  CHECK(j.at("per_frame")[size_t(history)].is_number());
  CHECK(j.at("first_scored_frame") == history);
  double sum = 0;
  for (int t = history; t < frames; ++t) sum += j.at("per_frame")[size_t(t)].get<double>();
  CHECK(j.at("mean").get<double>() == Approx(sum / (frames - history)));
  CHECK(one_line_error(flowstep("score --model " + f.model + " --clip " + f.dir + "/nothing.npz")));
}

TEST_CASE("cli convert: an int8 model that scores like its source, and back to f32", "[cli][convert]") {
  const Files& f = files();
  const std::string int8 = f.dir + "/stmg.int8.safetensors", f32 = f.dir + "/stmg.f32.safetensors";
  const Run r = flowstep("convert " + f.model + " --weights int8 -o " + int8);
  INFO(r.err);
  REQUIRE(r.status == 0);
  const flow::FlowModel source = flow::load_model(f.model), converted = flow::load_model(int8);
  CHECK(flow::weight_format(converted) == flow::WeightFormat::I8);
  CHECK(flow::frame_weight_bytes(converted) < flow::frame_weight_bytes(source) * 0.6);
  const auto training = nlohmann::json::parse(converted.training);
  CHECK(training.at("converted").at("weights") == "int8");
  CHECK(training.at("converted").at("from") == "stmg.safetensors");
  CHECK(training.at("data") == nlohmann::json::parse(source.training).at("data"));  // the record is kept

  const auto mean_score = [&](const std::string& model) {
    const Run s = flowstep("score --model " + model + " --clip " + f.clip);
    REQUIRE(s.status == 0);
    return nlohmann::json::parse(s.out).at("mean").get<double>();
  };
  const double before = mean_score(f.model), after = mean_score(int8);
  CHECK(after != before);
  CHECK(std::abs(after - before) < 0.02 * std::abs(before) + 0.5);

  REQUIRE(flowstep("convert " + int8 + " --weights f32 -o " + f32).status == 0);  // widening keeps the values
  flow::FlowModel wide = flow::load_model(f32), narrow = converted;
  CHECK(flow::weight_format(wide) == flow::WeightFormat::F32);
  CHECK(wide.flow_steps[0].cond.lstm.weight == narrow.flow_steps[0].cond.lstm.weight);

  CHECK(one_line_error(flowstep("convert " + f.model + " --weights int4 -o " + f.dir + "/x.safetensors")));
  CHECK(one_line_error(flowstep("convert " + f.model + " --weights int8 -o " + f.model)));  // never over its input
  CHECK(flow::weight_format(flow::load_model(f.model)) == flow::weight_format(source));
  CHECK(one_line_error(flowstep("convert " + f.dir + "/nothing.safetensors -o " + f.dir + "/x.safetensors")));
  CHECK(!fs::exists(f.dir + "/x.safetensors"));
}
