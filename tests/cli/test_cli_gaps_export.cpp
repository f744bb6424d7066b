// test_cli_gaps_export.cpp — gaps kept honest on export (CSV empty cells, NPZ NaN, BVH and glTF only
// with --fill, which says so), and --fps meaning the output's rate in import and export alike.
#include "flow/exchange/clip_io.h"
#include "flow/io/npz.h"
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
  std::string dir, walk, take;
};

const Files& files() {
  static const Files f = [] {
    Files out;
    out.dir = testdata::temp_dir() + "/cli_gaps_export";
    fs::create_directories(out.dir);
    flow::WalkOptions o;
    o.seconds = 3.0f;
    flow::Clip walk = flow::synthetic_walk(o).clip;
    out.walk = out.dir + "/walk.npz";
    flow::save_clip_npz(out.walk, walk);
    flow::Clip take = walk;
    for (int t = 20; t < 32; ++t) take.markers.block<3, 1>(3 * flow::LElbow, t).setConstant(std::nanf(""));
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

}  // namespace

TEST_CASE("export keeps gaps as gaps: CSV empty cells, NPZ NaN, BVH only with --fill", "[cli][gaps][export]") {
  const Files& f = files();
  const std::string csv = f.dir + "/gaps.csv", npz = f.dir + "/gaps.npz", bvh = f.dir + "/gaps.bvh";
  REQUIRE(flowstep("export " + f.take + " -o " + csv).status == 0);
  CHECK(testcli::slurp(csv).find(",,,") != std::string::npos);
  REQUIRE(flowstep("export " + f.take + " -o " + npz).status == 0);
  int nan = 0;
  for (float v : flow::npy_to_floats(flow::read_npz(npz).at("markers"), "markers")) nan += std::isnan(v);
  CHECK(nan == 3 * 12);

  fs::remove(bvh);
  const testcli::Run refused = flowstep("export " + f.take + " -o " + bvh);
  INFO(refused.err);
  CHECK(refused.status == 1);
  CHECK(refused.err.find("flowstep: error: " + bvh) != std::string::npos);  // after load's note on the gaps
  CHECK(refused.err.find("1 gaps, 12 marker-frames, the longest 12 frames (LElbow)") != std::string::npos);
  CHECK(refused.err.find("--fill") != std::string::npos);
  CHECK_FALSE(fs::exists(bvh));
  const std::string glb = f.dir + "/gaps.glb";
  CHECK(flowstep("export " + f.take + " -o " + glb).status == 1);
  CHECK_FALSE(fs::exists(glb));
  const testcli::Run filled = flowstep("export " + f.take + " --fill -o " + bvh);
  INFO(filled.err);
  REQUIRE(filled.status == 0);
  CHECK(filled.err.find("filled the clip's 1 gaps") != std::string::npos);
  CHECK(fs::exists(bvh));
}

TEST_CASE("cli: --fps means the output's rate in import and export; 0 keeps the source's", "[cli][fps]") {
  const Files& f = files();  // the walk is at 20 fps
  const std::string a = f.dir + "/a.npz", b = f.dir + "/b.npz";
  REQUIRE(flowstep("import " + f.walk + " --fps 0 -o " + a).status == 0);
  REQUIRE(flowstep("export " + f.walk + " --fps 40 -o " + b).status == 0);
  flow::LoadOptions keep;
  keep.fps = 0.0f;
  CHECK(flow::load_clip(a, keep).fps == 20.0f);
  CHECK(flow::load_clip(b, keep).fps == 40.0f);
}
