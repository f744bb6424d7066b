// test_bvh.cpp — BVH parsing, forward kinematics, joint-space resampling, malformed input.
#include "flow/core/error.h"
#include "flow/exchange/resample.h"
#include "flow/io/atomic_write.h"
#include "flow/io/bvh.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <random>

namespace {

std::string fixture(const std::string& name) { return std::string(FLOWSTEP_SOURCE_DIR) + "/tests/fixtures/" + name; }

Eigen::Vector3d joint_at(const Eigen::MatrixXd& world, int frame, int joint) {
  return world.block<3, 1>(3 * joint, frame);
}

const char* const kValidHeader =
    "HIERARCHY\nROOT a\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xrotation Yrotation Zrotation\n"
    "  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\nMOTION\n";

// The message of the flow::Error that parsing `text` throws ("" if it parses).
std::string parse_error(const std::string& text) {
  try {
    flow::parse_bvh(text, "bad.bvh");
  } catch (const flow::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("bvh: hierarchy, channels and frame time of a hand-written file", "[bvh]") {
  const flow::Bvh bvh = flow::read_bvh(fixture("two_bones.bvh"));
  REQUIRE(bvh.joints.size() == 3);
  CHECK(bvh.joints[0].name == "Root");
  CHECK(bvh.joints[1].name == "Arm");
  CHECK(bvh.joints[1].parent == 0);
  CHECK(bvh.joints[2].end_site);
  CHECK(bvh.joints[2].name == "Arm_End");
  CHECK(bvh.joints[1].first_channel == 6);
  CHECK(bvh.joints[1].channels[0] == flow::BvhChannel::Yrotation);
  CHECK(bvh.channels == 9);
  CHECK(bvh.frames == 3);
  CHECK(bvh.fps() == Approx(10.0));
  CHECK(flow::find_joint(bvh, "Arm") == 1);
  CHECK_FALSE(flow::find_joint(bvh, "Leg"));
}

TEST_CASE("bvh: forward kinematics composes rotations in channel order", "[bvh]") {
  const Eigen::MatrixXd world = flow::world_positions(flow::read_bvh(fixture("two_bones.bvh")));
  // Frame 0: rest pose.
  CHECK(joint_at(world, 0, 1).isApprox(Eigen::Vector3d(10, 0, 0)));
  CHECK(joint_at(world, 0, 2).isApprox(Eigen::Vector3d(10, 5, 0)));
  // Frame 1: root at (1,2,3) turned 90 deg about Y; the arm rolled 90 deg about its Z.
  CHECK(joint_at(world, 1, 0).isApprox(Eigen::Vector3d(1, 2, 3)));
  CHECK(joint_at(world, 1, 1).isApprox(Eigen::Vector3d(1, 2, -7)));
  CHECK(joint_at(world, 1, 2).isApprox(Eigen::Vector3d(1, 2, -2)));
  // Frame 2: arm "Yrotation 90 Xrotation 90" means R = Ry * Rx (the other order would give (10, 0, 5)).
  CHECK(joint_at(world, 2, 2).isApprox(Eigen::Vector3d(15, 0, 0)));
}

TEST_CASE("bvh: position channels replace the offset", "[bvh]") {
  const Eigen::MatrixXd world = flow::world_positions(flow::read_bvh(fixture("position_channels.bvh")));
  CHECK(joint_at(world, 0, 1).isApprox(Eigen::Vector3d(0, 90, 0)));  // not 180: OFFSET 0 90 0 + channel 90
  CHECK(joint_at(world, 1, 1).isApprox(Eigen::Vector3d(5, 80, 0)));  // "+5" parses too
}

TEST_CASE("bvh: resampling interpolates joint rotations, so bones stay rigid", "[bvh][resample]") {
  const flow::Bvh bvh = flow::read_bvh(fixture("two_bones.bvh"));
  CHECK(flow::resampled_frame_count(3, 10, 20) == 5);
  CHECK(flow::resampled_frame_count(343, 120, 20) == 58);  // 2.85 s -> 57 intervals
  const Eigen::MatrixXd world = flow::resample_bvh_positions(bvh, 20);
  REQUIRE(world.cols() == 5);
  CHECK(joint_at(world, 0, 2).isApprox(Eigen::Vector3d(10, 5, 0)));
  CHECK(joint_at(world, 2, 2).isApprox(Eigen::Vector3d(1, 2, -2)));  // an original frame
  // Halfway between frames 0 and 1: root at (0.5, 1, 1.5) turned 45 deg.
  const double h = 10 * std::sqrt(0.5);
  CHECK(joint_at(world, 1, 1).isApprox(Eigen::Vector3d(0.5 + h, 1, 1.5 - h), 1e-9));
  for (int t = 0; t < 5; ++t) {
    CHECK((joint_at(world, t, 1) - joint_at(world, t, 0)).norm() == Approx(10).epsilon(1e-12));
    CHECK((joint_at(world, t, 2) - joint_at(world, t, 1)).norm() == Approx(5).epsilon(1e-12));
  }
}

TEST_CASE("bvh: linear resampling of marker columns", "[resample]") {
  Eigen::MatrixXf frames(1, 4);
  frames << 0, 3, 6, 9;  // 3 units per frame at 30 fps
  const Eigen::MatrixXf out = flow::resample_linear(frames, 30, 20);
  REQUIRE(out.cols() == 3);
  CHECK(out(0, 1) == Approx(4.5f));
  CHECK(out(0, 2) == Approx(9.0f));
}

TEST_CASE("bvh: malformed files get an error naming file, line and problem", "[bvh]") {
  const std::string h = kValidHeader;
  struct Case {
    std::string text, message;
  };
  const std::vector<Case> cases = {
      {"", "bad.bvh: empty file"},
      {"  \n\n", "empty file"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n",
       "bad.bvh:6: unexpected end of file in HIERARCHY"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nMOTION\n", "bad.bvh:5: MOTION before joint 'a' is closed"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n}\n}\n", "bad.bvh:6: unmatched '}'"},
      {"HIERARCHY\nMOTION\nFrames: 0\nFrame Time: 0.1\n", "no ROOT joint"},
      {"HIERARCHY\nROOT a\n{\nCHANNELS 3 Xrotation Yrotation Zrotation\n}\nMOTION\n",
       "bad.bvh:5: joint 'a' has no OFFSET"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 x 0\n}\n", "bad.bvh:4: expected a number, got 'x'"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1000000000000 Xrotation\n",
       "bad.bvh:5: CHANNELS count must be 0 to 6"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Wrotation\n",
       "expected 3 channel names, got 'Wrotation'"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 2 Xrotation\n}\n", "expected 2 channel names, got '}'"},
      {"NOT A BVH\n", "bad.bvh:1: expected 'HIERARCHY', got 'NOT'"},
      {h + "Frames: 1000000000000\nFrame Time: 0.1\n0 0 0\n", "frame count"},
      {h + "Frames: 1000000\nFrame Time: 0.1\n0 0 0\n", "only 7 bytes follow (truncated?)"},
      {h + "Frames: -1\nFrame Time: 0.1\n", "frame count"},
      {h + "Frames: 2\nFrame Time: 0\n0 0 0\n0 0 0\n", "frame time must be"},
      {h + "Frames: 2\nFrame Time: 0.1\n0 0 0\n0 0\n", "bad.bvh:15: expected 3 channel values, got 2"},
      {h + "Frames: 2\nFrame Time: 0.1\n0 0 0\n0 0 0 0\n", "bad.bvh:15: expected 3 channel values, got more"},
      {h + "Frames: 2\nFrame Time: 0.1\n0 0 0\n0 abc 0\n", "bad.bvh:15: expected a number, got 'abc'"},
      {h + "Frames: 2\nFrame Time: 0.1\n0 0 0\n0 nan 0\n", "expected a number, got 'nan'"},
      {h + "Frames: 4\nFrame Time: 0.1\n0.0 0.0 0.0\n0.0 0.0 0.0\n0.0 0.0 0.0\n",
       "truncated: expected 4 frames, found 3"},
      {h + "Frames: 1\nFrame Time: 0.1\n0 0 0\n0 0 0\n", "unexpected data after the 1 declared frames"},
      {h + "Frames: 1\n", "expected 'Frame', got end of file"},
  };
  for (const Case& c : cases) {
    INFO(c.text);
    const std::string message = parse_error(c.text);
    CHECK_THAT(message, Catch::Contains(c.message));
    CHECK(message.rfind("bad.bvh:", 0) == 0);
  }
  CHECK(parse_error(h + "Frames: 2\nFrame Time: 0.1\n0 0 0\n\n1 2 3\n\n").empty());  // blank lines are fine
}

TEST_CASE("bvh: every truncation and random corruption of a file is an Error, never a crash", "[bvh]") {
  const std::string text = flow::read_file(fixture("two_bones.bvh"));
  for (size_t n = 0; n < text.size(); ++n) {
    try {
      flow::parse_bvh(text.substr(0, n), "cut.bvh");
    } catch (const flow::Error&) {}
  }
  std::mt19937 rng(7);
  const std::string garbage = "{}0123456789.-+eE \n\tXYZ";
  int errors = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string mutated = text;
    for (int k = 0; k < 3; ++k) mutated[rng() % mutated.size()] = garbage[rng() % garbage.size()];
    try {
      flow::parse_bvh(mutated, "mutated.bvh");
    } catch (const flow::Error&) {
      ++errors;
    }
  }
  CHECK(errors > 100);
}

TEST_CASE("bvh: missing file is an Error", "[bvh]") {
  CHECK_THROWS_WITH(flow::read_bvh("/nonexistent/walk.bvh"), Catch::Contains("/nonexistent/walk.bvh: cannot open"));
}

TEST_CASE("bvh: all 716 Bandai files parse quickly", "[bvh][data]") {
  REQUIRE_SHARED_DATA();
  const auto start = std::chrono::steady_clock::now();
  int files = 0;
  long frames = 0;
  for (const auto& entry : std::filesystem::directory_iterator(testdata::bandai_dir() + "/data")) {
    if (entry.path().extension() != ".bvh") continue;
    const flow::Bvh bvh = flow::read_bvh(entry.path().string());
    CHECK(bvh.joints.size() == 22 + 5);  // 22 joints and 5 End Sites
    frames += bvh.frames;
    ++files;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(files == 716);
  CHECK(frames == 106138);  // MANIFEST.tsv
  CHECK(seconds < 30.0);
}
