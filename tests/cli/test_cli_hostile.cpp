// test_cli_hostile.cpp — the command line's side of issue 40: options that size work are bounded
// with a message naming the range, divergence is a result (generate exits 1 unless
// --allow-divergence), and score refuses a model whose output is not finite.
#include "flow/exchange/clip_io.h"
#include "flow/io/limits.h"
#include "flow/io/npz.h"
#include "flow/model/development_model.h"
#include "flow/model/model_file.h"
#include "flow/motion/synthetic_walk.h"
#include "tests/cli_run.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>

namespace {

namespace fs = std::filesystem;

using testcli::flowstep;
using testcli::one_line_error;
using testcli::Run;

struct Files {
  std::string dir, model, exploding, broken, clip;
};

const Files& files() {
  static const Files f = [] {
    Files out;
    out.dir = testdata::temp_dir() + "/cli_hostile";
    fs::create_directories(out.dir);
    out.model = out.dir + "/mg.safetensors";
    out.exploding = out.dir + "/exploding.safetensors";
    out.broken = out.dir + "/broken.safetensors";
    out.clip = out.dir + "/walk.npz";
    flow::FlowModel model = flow::make_development_model(flow::Variant::MG, 9, flow::small_hyperparameters());
    flow::save_model(out.model, model);
    // Every ActNorm, inverted, scales by e^6: the first generated pose is far too large and the
    // generator's divergence guard trips (as the viewer's test makes one).
    flow::FlowModel exploding = model;
    for (flow::FlowStep& step : exploding.flow_steps) step.actnorm.logs.setConstant(-6.0f);
    flow::prepare(exploding);
    flow::save_model(out.exploding, exploding);
    // An ActNorm shift of 1e30: every latent is too large to square in float, its density not finite.
    flow::FlowModel broken = model;
    broken.flow_steps[0].actnorm.bias.setConstant(1e30f);
    flow::prepare(broken);
    flow::save_model(out.broken, broken);
    flow::WalkOptions o;
    o.seconds = 3.0f;
    flow::save_clip_npz(out.clip, flow::synthetic_walk(o).clip);
    return out;
  }();
  return f;
}

}  // namespace

TEST_CASE("cli hostile: a diverging generate exits 1 unless --allow-divergence", "[cli][hostile]") {
  const Files& f = files();
  const std::string out = f.dir + "/diverged.npz";
  const Run refused = flowstep("generate --model " + f.exploding + " --frames 20 -o " + out);
  CHECK(refused.status == 1);
  CHECK_THAT(refused.err, Catch::Contains("diverged.npz: the generation diverged at frame") &&
                              Catch::Contains("--allow-divergence accepts such a run"));
  const flow::NpzArchive kept = flow::read_npz(out);  // written for a look all the same
  CHECK(flow::npy_to_ints(kept.at("diverged"), "diverged")[0] == 1);
  CHECK(flow::npy_to_ints(kept.at("allow_divergence"), "allow_divergence")[0] == 0);

  const Run allowed = flowstep("generate --model " + f.exploding + " --frames 20 --allow-divergence -o " + out);
  CHECK(allowed.status == 0);
  CHECK_THAT(allowed.err, Catch::Contains("(diverged at frame"));
  CHECK(flow::npy_to_ints(flow::read_npz(out).at("allow_divergence"), "allow_divergence")[0] == 1);

  const Run sound = flowstep("generate --model " + f.model + " --frames 20 -o " + f.dir + "/sound.npz");
  CHECK(sound.status == 0);
}

TEST_CASE("cli hostile: a diverging generate --path exits 1 unless --allow-divergence", "[cli][hostile]") {
  const Files& f = files();
  const std::string path = f.dir + "/line.json", out = f.dir + "/walked.npz";
  std::ofstream(path) << R"({"waypoints": [{"x": 0, "z": 0, "speed": 1.3}, {"x": 3, "z": 0}]})";
  const Run refused = flowstep("generate --model " + f.exploding + " --path " + path + " -o " + out);
  CHECK(refused.status == 1);
  CHECK_THAT(refused.err, Catch::Contains("walked.npz: the walk diverged at frame"));
  CHECK(flow::npy_to_ints(flow::read_npz(out).at("allow_divergence"), "allow_divergence")[0] == 0);
  const Run allowed = flowstep("generate --model " + f.exploding + " --path " + path + " --allow-divergence -o " + out);
  CHECK(allowed.status == 0);
  CHECK(flow::npy_to_ints(flow::read_npz(out).at("allow_divergence"), "allow_divergence")[0] == 1);
  CHECK(flowstep("generate --model " + f.model + " --path " + path + " -o " + f.dir + "/sound_walk.npz").status == 0);
}

TEST_CASE("cli hostile: score refuses a model whose output is not finite", "[cli][hostile]") {
  const Files& f = files();
  const Run broken = flowstep("score --model " + f.broken + " --clip " + f.clip);
  CHECK(one_line_error(broken));
  CHECK_THAT(broken.err, Catch::Contains("broken.safetensors: its log-likelihood of frame") &&
                             Catch::Contains("the model's output is not finite"));
  CHECK(broken.out.empty());  // no JSON with "mean": null
  CHECK(flowstep("score --model " + f.model + " --clip " + f.clip).status == 0);
}

TEST_CASE("cli hostile: options that size work are bounded, the range named", "[cli][hostile]") {
  const Files& f = files();
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {"metrics " + f.clip + " --median-s 1e7", "--median-s must be in [0, 5] s, got 1e+07"},
      {"metrics " + f.clip + " --min-step-s -1", "--min-step-s must be in [0, 5] s, got -1"},
      {"metrics " + f.clip + " --vtol-step 1e-9", "--vtol-step must be in [0.0003995, 10] m/s"},
      {"metrics " + f.clip + " --fps 1e-9", "--fps must be 0 (the file's rate) or in [1, 1000] fps, got 1e-09"},
      {"import " + f.clip + " --fps 0.5 -o " + f.dir + "/slow.npz", "cannot resample to 0.5 fps: the rate must be in"},
      {"export " + f.clip + " --fps 0.5 -o " + f.dir + "/slow.csv", "cannot resample to 0.5 fps"},
      {"generate --model " + f.model + " --frames 9000000 -o " + f.dir + "/long.npz",
       "--frames must be in [1, " + std::to_string(flow::limits::kMaxClipFrames) + "], got 9000000"},
  };
  for (const Case& c : cases) {
    INFO(c.args);
    const auto start = std::chrono::steady_clock::now();
    const Run r = flowstep(c.args);
    CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < 5.0);
    CHECK(one_line_error(r));
    CHECK_THAT(r.err, Catch::Contains(c.message));
  }
  CHECK_FALSE(fs::exists(f.dir + "/slow.npz"));
  CHECK(flowstep("metrics " + f.clip + " --median-s 0.5").status == 0);
}
