// test_clip_export.cpp — BVH export (rotations fitted to the markers) re-imported through flowstep's
// own reader, CSV export, and failures that must leave no file behind.
#include "flow/core/error.h"
#include "flow/exchange/clip_export.h"
#include "flow/exchange/clip_io.h"
#include "flow/exchange/retarget.h"
#include "flow/io/atomic_write.h"
#include "flow/io/bvh.h"
#include "tests/assimp_client.h"
#include "tests/generated_walk.h"
#include "tests/test_data.h"

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace {

namespace fs = std::filesystem;

// A body of rigid bones (offsets x left, y up, z forward) whose joints all swing smoothly while the
// root walks a curve: a BVH of fixed offsets can reproduce it exactly.
flow::Clip rigid_clip(int frames = 60, float fps = 20.0f) {
  using namespace flow;
  std::array<Eigen::Vector3d, kMarkers> offset;
  offset[Hip] = Eigen::Vector3d::Zero();
  const auto set_side = [&](int hip, int knee, int heel, int toe, int shoulder, int elbow, int hand, int index,
                            double side) {
    offset[hip] = {0.1 * side, -0.05, 0};
    offset[knee] = {0, -0.42, 0.02};
    offset[heel] = {0, -0.42, -0.03};
    offset[toe] = {0, -0.05, 0.15};
    offset[shoulder] = {0.18 * side, -0.05, 0};
    offset[elbow] = {0.02 * side, -0.25, 0};
    offset[hand] = {0, -0.25, 0.05};
    offset[index] = {0, -0.08, 0.02};
  };
  set_side(LHipJoint, LKnee, LHeel, LToe, LShoulder, LElbow, LHand, LHandIndex, 1);
  set_side(RHipJoint, RKnee, RHeel, RToe, RShoulder, RElbow, RHand, RHandIndex, -1);
  offset[LowerBack] = {0, 0.1, 0};
  offset[Spine] = {0, 0.2, 0};
  offset[Neck] = {0, 0.25, 0};
  offset[Head] = {0, 0.15, 0.05};

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(-1, 1);
  std::array<Eigen::Vector3d, kMarkers> axis;
  std::array<double, kMarkers> phase;
  for (int j = 0; j < kMarkers; ++j) {
    axis[j] = Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng)).normalized();
    phase[j] = 3 * uniform(rng);
  }
  Clip clip;
  clip.fps = fps;
  clip.markers.resize(kPoseDim, frames);
  for (int t = 0; t < frames; ++t) {
    const double time = t / static_cast<double>(fps);
    std::array<Eigen::Matrix3d, kMarkers> global;
    std::array<Eigen::Vector3d, kMarkers> world;
    for (int j = 0; j < kMarkers; ++j) {
      const Eigen::Matrix3d swing = Eigen::AngleAxisd(0.6 * std::sin(5 * time + phase[j]), axis[j]).toRotationMatrix();
      if (j == Hip) {
        global[j] = Eigen::AngleAxisd(0.4 * time, Eigen::Vector3d::UnitY()) * swing;
        world[j] = {1.2 * std::sin(0.4 * time), 0.95 + 0.02 * std::sin(9 * time), 1.2 * time};
      } else {
        const int p = kParents[j];
        global[j] = global[p] * swing;
        world[j] = world[p] + global[p] * offset[j];
      }
      clip.markers.block<3, 1>(3 * j, t) = world[j].cast<float>();
    }
  }
  return clip;
}

struct MarkerError {
  double max_m = 0, mean_m = 0;
};

MarkerError marker_error(const flow::Clip& a, const flow::Clip& b) {
  REQUIRE(a.frames() == b.frames());
  MarkerError e;
  for (int t = 0; t < a.frames(); ++t)
    for (int m = 0; m < flow::kMarkers; ++m) {
      const double d = (flow::marker_at(a.markers, t, m) - flow::marker_at(b.markers, t, m)).norm();
      e.max_m = std::max(e.max_m, d);
      e.mean_m += d / (a.frames() * flow::kMarkers);
    }
  return e;
}

flow::Clip export_and_reimport(const flow::Clip& clip, const std::string& name) {
  const std::string path = testdata::temp_dir() + "/" + name + ".bvh";
  flow::write_clip_bvh(path, clip);
  testassimp::check_bvh(path);  // a real client reads it as flowstep meant it
  flow::LoadOptions load;
  load.fps = clip.fps;
  return flow::load_clip(path, load);
}

std::vector<std::string> split(const std::string& line, char separator) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  for (std::string field; std::getline(in, field, separator);) fields.push_back(field);
  return fields;
}

bool has_leftovers(const std::string& dir, const std::string& stem) {
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().filename().string().rfind(stem, 0) == 0) return true;
  return false;
}

}  // namespace

TEST_CASE("a rigid clip exported as BVH re-imports exactly through flowstep's reader", "[clip_export]") {
  const flow::Clip clip = rigid_clip();
  const flow::Clip back = export_and_reimport(clip, "rigid");
  CHECK(back.fps == Approx(clip.fps));
  const MarkerError e = marker_error(clip, back);
  CHECK(e.max_m < 1e-4);  // printed to 1e-6 cm and degrees: far below the 1 cm asked of real clips
}

TEST_CASE("a real Bandai walk exported as BVH re-imports within 1 cm of every marker", "[clip_export]") {
  REQUIRE_SHARED_DATA();
  flow::LoadOptions load;
  load.fps = 20;
  // An "active" walk: the shrugging shoulders make its Neck-shoulder bones the least rigid of the sample.
  for (const char* name : {"dataset-2_walk_normal_001", "dataset-2_walk_active_031"}) {
    const flow::Clip clip = flow::load_clip(testdata::bandai_clip(name), load);
    const MarkerError e = marker_error(clip, export_and_reimport(clip, name));
    INFO(name << ": max " << 1000 * e.max_m << " mm, mean " << 1000 * e.mean_m << " mm");
    CHECK(e.max_m < 0.01);
    CHECK(e.mean_m < 0.002);
  }
}

TEST_CASE("the exported BVH names a joint per marker and turns smoothly", "[clip_export]") {
  REQUIRE_SHARED_DATA();
  flow::LoadOptions load;
  load.fps = 20;
  const flow::Clip clip = flow::load_clip(testdata::bandai_clip("dataset-2_walk-turn-left_normal_010"), load);
  const std::string path = testdata::temp_dir() + "/turn.bvh";
  flow::write_clip_bvh(path, clip);
  const flow::Bvh bvh = flow::read_bvh(path);
  testassimp::check_bvh(path);
  CHECK(bvh.frames == clip.frames());
  CHECK(bvh.frame_time == Approx(1.0 / clip.fps).epsilon(1e-8));
  for (std::string_view name : flow::kMarkerNames) CHECK(flow::find_joint(bvh, name));
  const auto map = flow::detect_joint_map(bvh);
  REQUIRE(map);
  CHECK(map->name == "flowstep");
  CHECK(bvh.joints[0].name == "Hip");
  CHECK(bvh.joints[0].channels.size() == 6);
  // Unwrapped, twist-free rotations: no channel jumps by more than 30 degrees in a frame (0.05 s).
  double largest_step = 0;
  for (int f = 1; f < bvh.frames; ++f)
    for (const flow::BvhJoint& joint : bvh.joints)
      for (size_t c = 0; c < joint.channels.size(); ++c)
        if (joint.channels[c] >= flow::BvhChannel::Xrotation)
          largest_step = std::max(largest_step, std::abs(bvh.frame(f)[joint.first_channel + c] -
                                                         bvh.frame(f - 1)[joint.first_channel + c]));
  CHECK(largest_step < 30.0);
}

TEST_CASE("format_bvh writes what parse_bvh reads back", "[clip_export]") {
  const flow::Bvh bvh = flow::fit_clip_bvh(rigid_clip(10));
  const flow::Bvh back = flow::parse_bvh(flow::format_bvh(bvh), "memory.bvh");
  REQUIRE(back.joints.size() == bvh.joints.size());
  for (size_t j = 0; j < bvh.joints.size(); ++j) {
    CHECK(back.joints[j].name == bvh.joints[j].name);
    CHECK(back.joints[j].parent == bvh.joints[j].parent);
  }
  CHECK((flow::world_positions(back) - flow::world_positions(bvh)).cwiseAbs().maxCoeff() < 1e-4);  // cm
}

TEST_CASE("CSV export has a header of marker coordinates and one exact row per frame", "[clip_export]") {
  flow::Clip clip = rigid_clip(12);
  const std::string path = testdata::temp_dir() + "/clip.csv";
  auto read_lines = [&] {
    std::ifstream in(path);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
  };

  flow::write_clip_csv(path, clip);
  std::vector<std::string> lines = read_lines();
  REQUIRE(lines.size() == 1 + 12);
  const std::vector<std::string> header = split(lines[0], ',');
  REQUIRE(header.size() == 2 + flow::kPoseDim);
  CHECK(header[0] == "frame");
  CHECK(header[1] == "time_s");  // every column names its unit
  CHECK(header[2] == "Hip_x_m");
  CHECK(header[3 + 3 * flow::LKnee] == "LKnee_y_m");
  CHECK(header.back() == "RHandIndex_z_m");
  const std::vector<std::string> row = split(lines[5], ',');
  REQUIRE(row.size() == header.size());
  CHECK(row[0] == "4");
  CHECK(std::stod(row[1]) == Approx(0.2));
  for (int r = 0; r < flow::kPoseDim; ++r) CHECK(std::stof(row[2 + r]) == clip.markers(r, 4));  // bit for bit

  clip.controls = Eigen::MatrixXf::Constant(flow::kControlDim, clip.frames(), 0.25f);
  flow::write_clip_csv(path, clip);
  lines = read_lines();
  const std::vector<std::string> with_controls = split(lines[0], ',');
  REQUIRE(with_controls.size() == 2 + flow::kPoseDim + 3);
  CHECK(with_controls[2 + flow::kPoseDim] == "forward_m_per_frame");
  CHECK(with_controls.back() == "turn_rad_per_frame");
  CHECK(split(lines[1], ',').back() == "0.25");
}

TEST_CASE("export failures throw flow::Error and leave no file", "[clip_export]") {
  const flow::Clip clip = rigid_clip(5);
  const std::string missing_dir = testdata::temp_dir() + "/no-such-dir";
  for (const std::string ext : {".bvh", ".csv"}) {
    const std::string path = missing_dir + "/out" + ext;
    const auto write = [&] { ext == ".bvh" ? flow::write_clip_bvh(path, clip) : flow::write_clip_csv(path, clip); };
    CHECK_THROWS_WITH(write(), Catch::Contains(path));
    CHECK_FALSE(fs::exists(missing_dir));
  }

  // A bad clip is refused before anything is written: the old file stays as it was.
  const std::string dir = testdata::temp_dir() + "/bad-clip";
  fs::create_directories(dir);
  const std::string path = dir + "/take.bvh";
  { std::ofstream(path) << "old"; }
  flow::Clip empty;
  CHECK_THROWS_AS(flow::write_clip_bvh(path, empty), flow::Error);
  CHECK_THROWS_WITH(flow::write_clip_csv(dir + "/take.csv", empty), Catch::Contains("empty clip"));
  flow::Clip broken = clip;
  broken.markers(7, 2) = std::nanf("");
  CHECK_THROWS_WITH(flow::write_clip_bvh(path, broken), Catch::Contains("NaN"));
  CHECK(flow::read_file(path) == "old");
  CHECK_FALSE(fs::exists(dir + "/take.csv"));
  CHECK_FALSE(has_leftovers(dir, "take.bvh.tmp"));
}

TEST_CASE("a generated clip exported as BVH re-imports within 3 cm (its bone lengths vary)", "[clip_export][model]") {
  // A BVH has one length per bone; a generated clip's bones breathe by a few centimetres, so the
  // fitted skeleton cannot meet every marker (a real clip is held to 1 cm above).
  double worst = 0, mean = 0;
  int clips = 0;
  for (const char* name : {"mg", "smg", "stmg"}) {
    const std::string path = testgen::shipped_model(name);
    if (path.empty()) continue;
    for (uint64_t seed : {1, 2}) {
      const flow::Clip clip = testgen::generated_walk(path, seed);
      const MarkerError e = marker_error(clip, export_and_reimport(clip, std::string("generated_") + name));
      INFO(name << " seed " << seed << ": BVH round trip max " << 1000 * e.max_m << " mm, mean " << 1000 * e.mean_m
                << " mm");
      CHECK(e.max_m < 0.03);
      worst = std::max(worst, e.max_m);
      mean += e.mean_m;
      ++clips;
    }
  }
  if (clips == 0) {
    WARN("skipped: no shipped models in assets/models");
    return;
  }
  CHECK(worst < 0.03);
  CHECK(mean / clips < 0.005);
}
