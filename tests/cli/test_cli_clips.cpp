// test_cli_clips.cpp — clips in and out of the studio by command line: a take with gaps filled by
// `reconstruct --missing auto`, gaps in `metrics`, CSV import, metadata in what generate writes.
#include "flow/exchange/clip_export.h"
#include "flow/exchange/clip_io.h"
#include "flow/io/npz.h"
#include "flow/model/development_model.h"
#include "flow/model/model_file.h"
#include "flow/motion/synthetic_walk.h"
#include "tests/cli_run.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>

namespace {

namespace fs = std::filesystem;
using testcli::flowstep;
using testcli::one_line_error;

struct Files {
  std::string dir, model, take, complete;
  flow::Clip truth;  // the take before its gaps
};

// A model, a 3 s walk at 20 fps and the same walk as a mocap take with two gaps (NaN): LElbow on
// frames [20, 32), RKnee on [40, 45).
const Files& files() {
  static const Files f = [] {
    Files out;
    out.dir = testdata::temp_dir() + "/cli_clips";
    fs::create_directories(out.dir);
    out.model = out.dir + "/stmg.safetensors";
    flow::save_model(out.model, flow::make_development_model(flow::Variant::STMG, 31, flow::small_hyperparameters()));
    flow::WalkOptions o;
    o.seconds = 3.0f;
    out.truth = flow::synthetic_walk(o).clip;
    out.complete = out.dir + "/walk.npz";
    flow::save_clip_npz(out.complete, out.truth);
    flow::Clip take = out.truth;
    const float nan = std::nanf("");
    for (int t = 20; t < 32; ++t) take.markers.block<3, 1>(3 * flow::LElbow, t).setConstant(nan);
    for (int t = 40; t < 45; ++t) take.markers.block<3, 1>(3 * flow::RKnee, t).setConstant(nan);
    const float fps = take.fps;
    flow::NpzArchive a;
    a["markers"] = flow::npy_from_floats({take.frames(), flow::kMarkers, 3}, take.markers.data());
    a["fps"] = flow::npy_from_floats({}, &fps);
    out.take = out.dir + "/take.npz";
    flow::write_npz(out.take, a);
    return out;
  }();
  return f;
}

bool in_gap(int t, int j) {
  return (j == flow::LElbow && t >= 20 && t < 32) || (j == flow::RKnee && t >= 40 && t < 45);
}

nlohmann::json metadata(const flow::NpzArchive& a) {
  const auto& bytes = a.at("metadata").bytes;
  return nlohmann::json::parse(std::string(bytes.begin(), bytes.end()));
}

}  // namespace

TEST_CASE("cli reconstruct --missing auto fills exactly the take's gaps", "[cli][reconstruct][gaps]") {
  const Files& f = files();
  const std::string out = f.dir + "/filled.npz";
  const testcli::Run r = flowstep("reconstruct --model " + f.model + " --clip " + f.take + " --missing auto -o " + out);
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.err.find("2 gaps") != std::string::npos);
  const flow::NpzArchive a = flow::read_npz(out);
  const std::vector<float> markers = flow::npy_to_floats(a.at("markers"), "markers");
  const std::vector<int64_t> missing = flow::npy_to_ints(a.at("missing"), "missing");
  const int frames = f.truth.frames();
  int masked = 0, changed_observed = 0, filled = 0;
  for (int t = 0; t < frames; ++t)
    for (int j = 0; j < flow::kMarkers; ++j) {
      CHECK((missing[size_t(21 * t + j)] != 0) == in_gap(t, j));
      masked += missing[size_t(21 * t + j)] != 0;
      bool same = true, finite = true;
      for (int c = 0; c < 3; ++c) {
        const float v = markers[size_t(63 * t + 3 * j + c)];
        same = same && v == f.truth.markers(3 * j + c, t);
        finite = finite && std::isfinite(v);
      }
      CHECK(finite);
      if (in_gap(t, j))
        filled += !same;
      else
        changed_observed += !same;
    }
  CHECK(masked == 12 + 5);
  CHECK(changed_observed == 0);  // what the take saw comes out bit for bit
  CHECK(filled == 12 + 5);       // every gap got the model's fill
  CHECK(metadata(a)["model"] == f.model);

  CHECK(one_line_error(
      flowstep("reconstruct --model " + f.model + " --clip " + f.complete + " --missing auto -o " + out + "x")));
  CHECK(one_line_error(flowstep("reconstruct --model " + f.model + " --clip " + f.take +
                                " --missing auto --frames 0:10 -o " + out + "x")));
  CHECK_FALSE(fs::exists(out + "x"));
}

TEST_CASE("cli metrics reports a take's gaps", "[cli][metrics][gaps]") {
  const Files& f = files();
  const testcli::Run r = flowstep("metrics " + f.take);
  INFO(r.err);
  REQUIRE(r.status == 0);
  const nlohmann::json gaps = nlohmann::json::parse(r.out)["gaps"];
  CHECK(gaps["count"] == 2);
  CHECK(gaps["longest_frames"] == 12);
  CHECK(gaps["longest_s"].get<double>() == Approx(0.6));
  CHECK(gaps["longest_marker"] == "LElbow");
  CHECK(gaps["frames_with_gaps"] == 17);
  CHECK(gaps["per_marker"]["RKnee"] == 1);
  const nlohmann::json none = nlohmann::json::parse(flowstep("metrics " + f.complete).out)["gaps"];
  CHECK(none["count"] == 0);
}

TEST_CASE("cli import of a CSV take, and generate's metadata", "[cli][csv]") {
  const Files& f = files();
  const std::string csv = f.dir + "/take.csv", npz = f.dir + "/from_csv.npz";
  REQUIRE(flowstep("export " + f.take + " -o " + csv).status == 0);
  const testcli::Run r = flowstep("import " + csv + " -o " + npz);
  INFO(r.err);
  REQUIRE(r.status == 0);
  const flow::NpzArchive a = flow::read_npz(npz);
  CHECK(metadata(a)["markers_unit"] == "m");
  const std::vector<float> m = flow::npy_to_floats(a.at("markers"), "markers");
  int nan = 0;
  for (float v : m) nan += std::isnan(v);
  CHECK(nan == 3 * (12 + 5));  // the gaps survive NPZ -> CSV -> NPZ

  // A broken cell: one line naming the file, the line and the column; nothing written.
  std::string text = testcli::slurp(csv);
  const size_t row = text.find('\n', text.find('\n') + 1) + 1;  // the second data row (line 3)
  text.replace(text.find(',', text.find(',', row) + 1) + 1, 0, "x");
  std::ofstream(f.dir + "/bad.csv") << text;
  const testcli::Run bad = flowstep("import " + f.dir + "/bad.csv -o " + f.dir + "/bad.npz");
  CHECK(one_line_error(bad));
  CHECK(bad.err.find("bad.csv:3: column 'Hip_x_m'") != std::string::npos);
  CHECK_FALSE(fs::exists(f.dir + "/bad.npz"));

  const std::string generated = f.dir + "/gen.npz";
  REQUIRE(flowstep("generate --model " + f.model + " --frames 10 -o " + generated).status == 0);
  const nlohmann::json meta = metadata(flow::read_npz(generated));
  CHECK(meta["model"] == f.model);
  CHECK(meta["fps"] == 20.0);
  CHECK(meta["controls"][0] == "forward m/frame");
}
