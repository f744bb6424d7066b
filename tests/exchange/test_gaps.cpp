// test_gaps.cpp — mocap takes with gaps: NaN (NPZ) and empty cells (CSV) become a per-frame mask,
// the CSV reader (flow/io/csv.h) reads what `flowstep export` writes, bad cells are refused by line.
#include "flow/core/error.h"
#include "flow/exchange/clip_export.h"
#include "flow/exchange/clip_io.h"
#include "flow/exchange/gaps.h"
#include "flow/io/csv.h"
#include "flow/io/npz.h"
#include "flow/motion/synthetic_walk.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

flow::Clip walk(float seconds = 2.0f, float fps = 20.0f) {
  flow::WalkOptions o;
  o.seconds = seconds;
  o.fps = fps;
  return flow::synthetic_walk(o).clip;
}

// The walk with LHand unseen on frames [5, 12) and RToe on [0, 3): NaN written over them.
flow::Clip walk_with_gaps(flow::Clip* truth = nullptr) {
  flow::Clip clip = walk();
  if (truth) *truth = clip;
  for (int t = 5; t < 12; ++t) clip.markers.block<3, 1>(3 * flow::LHand, t).setConstant(kNan);
  for (int t = 0; t < 3; ++t) clip.markers(3 * flow::RToe + 1, t) = kNan;  // one coordinate is enough
  return clip;
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

flow::LoadOptions at_file_rate() {
  flow::LoadOptions o;
  o.fps = 0;
  return o;
}

}  // namespace

TEST_CASE("gaps: NaN markers become the unseen mask, with a straight-line placeholder", "[gaps]") {
  flow::Clip truth;
  flow::Clip clip = walk_with_gaps(&truth);
  flow::mark_gaps_from_nan(clip, "take.npz");
  REQUIRE(clip.has_gaps());
  REQUIRE(clip.unseen.size() == size_t(clip.frames()));
  int unseen = 0;
  for (int t = 0; t < clip.frames(); ++t)
    for (int m = 0; m < flow::kMarkers; ++m) {
      const bool expected = (m == flow::LHand && t >= 5 && t < 12) || (m == flow::RToe && t < 3);
      CHECK(clip.unseen[t][m] == expected);
      unseen += clip.unseen[t][m];
      if (!expected) CHECK(flow::marker_at(clip.markers, t, m) == flow::marker_at(truth.markers, t, m));
    }
  CHECK(unseen == 7 + 3);
  CHECK(clip.markers.allFinite());
  // Between the seen frames 4 and 12, halfway (frame 8) is their mean; before the first seen frame, held.
  const Eigen::Vector3f mid =
      0.5f * (flow::marker_at(truth.markers, 4, flow::LHand) + flow::marker_at(truth.markers, 12, flow::LHand));
  CHECK((flow::marker_at(clip.markers, 8, flow::LHand) - mid).norm() < 1e-5f);
  CHECK(flow::marker_at(clip.markers, 0, flow::RToe) == flow::marker_at(truth.markers, 3, flow::RToe));

  const flow::GapStats stats = flow::gap_stats(clip);
  CHECK(stats.gaps == 2);
  CHECK(stats.longest_frames == 7);
  CHECK(stats.longest_marker == flow::LHand);
  CHECK(stats.frames_with_gaps == 3 + 7);
  CHECK(stats.unseen_values == 10);
  CHECK(stats.gaps_per_marker[flow::RToe] == 1);

  flow::Clip complete = walk();
  flow::mark_gaps_from_nan(complete, "walk.npz");
  CHECK_FALSE(complete.has_gaps());
  CHECK(flow::gap_stats(complete).gaps == 0);
}

TEST_CASE("gaps: infinity and never-seen markers are refused with the place named", "[gaps]") {
  flow::Clip clip = walk();
  clip.markers(3 * flow::Head + 2, 9) = std::numeric_limits<float>::infinity();
  CHECK_THROWS_WITH(flow::mark_gaps_from_nan(clip, "take.npz"),
                    "take.npz: markers[9, 12, 2] (Head on frame 9) is infinite");
  clip = walk();
  clip.markers.row(3 * flow::LElbow).setConstant(kNan);
  CHECK_THROWS_WITH(flow::mark_gaps_from_nan(clip, "take.npz"), Catch::Contains("marker LElbow is never seen"));
}

TEST_CASE("gaps: the mask follows resampling (a blended frame is unseen if either source is)", "[gaps]") {
  std::vector<std::array<bool, flow::kMarkers>> unseen(7, std::array<bool, flow::kMarkers>{});
  unseen[3][flow::LKnee] = true;
  const auto at_20 = flow::resample_unseen(unseen, 30, 20);  // output k reads source 1.5 k
  REQUIRE(at_20.size() == 5);
  CHECK_FALSE(at_20[0][flow::LKnee]);  // source 0
  CHECK_FALSE(at_20[1][flow::LKnee]);  // source 1.5: frames 1 and 2
  CHECK(at_20[2][flow::LKnee]);        // source 3
  CHECK_FALSE(at_20[3][flow::LKnee]);  // source 4.5
  CHECK(flow::resample_unseen({}, 30, 20).empty());
}

TEST_CASE("gaps: an NPZ take with NaN loads with its gaps and saves them back as NaN", "[gaps][clip_io]") {
  const std::string dir = testdata::temp_dir();
  flow::Clip truth;
  const flow::Clip raw = walk_with_gaps(&truth);
  const float fps = 20.0f;
  flow::NpzArchive take;
  take["markers"] = flow::npy_from_floats({raw.frames(), flow::kMarkers, 3}, raw.markers.data());
  take["fps"] = flow::npy_from_floats({}, &fps);
  flow::write_npz(dir + "/take.npz", take);

  const flow::Clip clip = flow::load_clip(dir + "/take.npz");
  REQUIRE(clip.has_gaps());
  CHECK(flow::gap_stats(clip).gaps == 2);
  flow::save_clip_npz(dir + "/again.npz", clip, {"a.safetensors"});
  const flow::NpzArchive again = flow::read_npz(dir + "/again.npz");
  const std::vector<float> m = flow::npy_to_floats(again.at("markers"), "markers");
  for (int t = 0; t < raw.frames(); ++t)
    for (int r = 0; r < flow::kPoseDim; ++r) {
      const bool gap = clip.unseen[t][r / 3];
      CHECK(std::isnan(m[63 * t + r]) == gap);
      if (!gap) CHECK(m[63 * t + r] == truth.markers(r, t));
    }
  // Units and provenance travel with the file.
  const auto& bytes = again.at("metadata").bytes;
  const nlohmann::json meta = nlohmann::json::parse(std::string(bytes.begin(), bytes.end()));
  CHECK(meta["markers_unit"] == "m");
  CHECK(meta["up"] == "y");
  CHECK(meta["fps"] == 20.0);
  CHECK(meta["controls"][2] == "turn rad/frame");
  CHECK(meta["model"] == "a.safetensors");
  CHECK(meta["feet"] == "raw");
  CHECK(meta["flowstep_version"].get<std::string>().size() > 0);

  // At 10 fps the mask is resampled with the markers.
  flow::LoadOptions at10;
  at10.fps = 10;
  const flow::Clip slow = flow::load_clip(dir + "/take.npz", at10);
  REQUIRE(slow.unseen.size() == size_t(slow.frames()));
  CHECK(slow.unseen[3][flow::LHand]);  // source frame 6
  CHECK_FALSE(slow.unseen[7][flow::LHand]);
}

TEST_CASE("gaps: CSV export reads back bit for bit, gaps as empty cells", "[gaps][csv]") {
  const std::string dir = testdata::temp_dir();
  flow::Clip clip = walk_with_gaps();
  flow::mark_gaps_from_nan(clip, "take");
  clip.controls = Eigen::MatrixXf::Constant(flow::kControlDim, clip.frames(), 0.0625f);
  flow::write_clip_csv(dir + "/take.csv", clip);
  const flow::Clip back = flow::load_clip(dir + "/take.csv", at_file_rate());
  CHECK(back.fps == 20.0f);
  REQUIRE(back.frames() == clip.frames());
  CHECK(back.unseen == clip.unseen);
  CHECK(back.markers == clip.markers);  // the seen values exactly, the placeholders made the same way
  CHECK(back.controls == clip.controls);

  // At 30 fps (times printed as 0.033333...) the rate comes back whole.
  flow::Clip fast = walk(1.0f, 30.0f);
  flow::write_clip_csv(dir + "/fast.csv", fast);
  const flow::Clip fast_back = flow::load_clip(dir + "/fast.csv", at_file_rate());
  CHECK(fast_back.fps == 30.0f);
  CHECK(fast_back.frames() == fast.frames());
  CHECK_FALSE(fast_back.has_gaps());
}

TEST_CASE("csv: columns in any order, other tools' columns skipped, old headers read", "[csv]") {
  std::string text = "time,note,forward,sideways,turn";
  for (int m = flow::kMarkers - 1; m >= 0; --m)
    for (const char* axis : {"_x", "_y", "_z"}) text += "," + std::string(flow::kMarkerNames[m]) + axis;
  text += "\r\n# a comment\r\n";
  for (int t = 0; t < 3; ++t) {
    text += std::to_string(0.05 * t) + ",x,0.1,0,0";
    for (int r = 0; r < flow::kPoseDim; ++r) text += "," + std::to_string(r + 100 * t);
    text += "\r\n";
  }
  const flow::CsvClip csv = flow::parse_clip_csv(text, "other.csv");
  CHECK(csv.frames == 3);
  REQUIRE(csv.marker_names.size() == flow::kMarkers);
  CHECK(csv.marker_names.front() == "RHandIndex");
  CHECK(csv.controls.size() == 9);
  CHECK(csv.time[2] == Approx(0.1));
  CHECK(csv.markers[63 + 4] == 104.0f);

  const std::string dir = testdata::temp_dir();
  write_text(dir + "/other.csv", text);
  const flow::Clip clip = flow::load_clip(dir + "/other.csv", at_file_rate());
  CHECK(clip.fps == 20.0f);
  CHECK(flow::marker_at(clip.markers, 1, flow::RHandIndex) == Eigen::Vector3f(100, 101, 102));
  CHECK(clip.markers(3 * flow::Hip, 0) == 60.0f);  // Hip is the last triple: columns 60..62
}

TEST_CASE("csv: bad input is refused with the file, line and column", "[csv]") {
  std::string header = "frame,time_s";
  for (std::string_view name : flow::kMarkerNames)
    for (const char* axis : {"_x_m", "_y_m", "_z_m"}) header += "," + std::string(name) + axis;
  auto row = [](double time, const std::string& hip_x, bool empty_time = false) {
    std::string r = "0," + (empty_time ? std::string() : std::to_string(time)) + "," + hip_x;
    for (int k = 1; k < flow::kPoseDim; ++k) r += ",0.5";
    return r;
  };
  const std::string good = header + "\n" + row(0, "1") + "\n";
  CHECK(flow::parse_clip_csv(good, "a.csv").frames == 1);
  CHECK_THROWS_WITH(flow::parse_clip_csv(good + row(0.05, "abc") + "\n", "a.csv"),
                    "a.csv:3: column 'Hip_x_m': 'abc' is not a number");
  CHECK_THROWS_WITH(flow::parse_clip_csv(good + row(0.05, "inf") + "\n", "a.csv"),
                    "a.csv:3: column 'Hip_x_m': infinite value");
  // Past a float (it was "infinite value"), and past any coordinate: out of range, saying the bound.
  CHECK_THROWS_WITH(flow::parse_clip_csv(good + row(0.05, "1e39") + "\n", "a.csv"),
                    "a.csv:3: column 'Hip_x_m': value 1e+39 is out of range (at most 1e+06 in size)");
  CHECK_THROWS_WITH(flow::parse_clip_csv(good + "0,0.05,1,2\n", "a.csv"), "a.csv:3: expected 65 cells, got 4");
  CHECK_THROWS_WITH(flow::parse_clip_csv(good + row(0.05, "1", true) + "\n", "a.csv"),
                    "a.csv:3: column 'time_s': empty cell");
  CHECK_THROWS_WITH(flow::parse_clip_csv("", "a.csv"), "a.csv: empty file (no header line)");
  CHECK_THROWS_WITH(flow::parse_clip_csv(header + "\n", "a.csv"), "a.csv: no rows after the header");
  CHECK_THROWS_WITH(flow::parse_clip_csv("frame,time\n0,0\n", "a.csv"), Catch::Contains("a.csv:1: no marker columns"));
  CHECK_THROWS_WITH(flow::parse_clip_csv("time,Hip_x,Hip_z,Hip_y\n0,0,0,0\n", "a.csv"),
                    "a.csv:1: column 'Hip_x' is not followed by Hip_y and Hip_z");
  CHECK_THROWS_WITH(flow::parse_clip_csv("time,Hip_x,Hip_y,Hip_z,forward\n0,0,0,0,1\n", "a.csv"),
                    "a.csv:1: controls need all of forward, sideways, turn");

  // A CSV whose markers are not flowstep's, or whose rows are not evenly timed, is refused on load.
  const std::string dir = testdata::temp_dir();
  write_text(dir + "/few.csv", "time,A_x,A_y,A_z\n0,1,2,3\n0.05,1,2,3\n");
  CHECK_THROWS_WITH(flow::load_clip(dir + "/few.csv"), Catch::Contains("few.csv:1: no columns for marker Hip"));
  write_text(dir + "/uneven.csv", good + row(0.05, "1") + "\n" + row(0.2, "1") + "\n");
  CHECK_THROWS_WITH(flow::load_clip(dir + "/uneven.csv"), Catch::Contains("uneven.csv: data row 2 (time 0.05"));
  write_text(dir + "/one.csv", good);
  CHECK_THROWS_WITH(flow::load_clip(dir + "/one.csv"), Catch::Contains("one.csv: one row"));
}
