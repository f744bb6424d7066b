// test_clip_io.cpp — load_clip / save_clip_npz for every supported format, and `flowstep import`.
#include "flow/core/error.h"
#include "flow/exchange/clip_io.h"
#include "flow/io/atomic_write.h"
#include "flow/io/npz.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <limits>

namespace {

flow::Clip line_clip(int frames, float fps, float speed_mps) {
  flow::Clip clip;
  clip.fps = fps;
  clip.markers.resize(flow::kPoseDim, frames);
  for (int t = 0; t < frames; ++t)
    for (int j = 0; j < flow::kMarkers; ++j) {
      const bool left = (j >= flow::LHipJoint && j <= flow::LToe) || (j >= flow::LShoulder && j <= flow::LHandIndex);
      const bool right = flow::kMirror[j] != j && !left;
      clip.markers(3 * j, t) = left ? 0.1f : right ? -0.1f : 0.0f;  // facing +z: the left side is +x
      clip.markers(3 * j + 1, t) = 0.05f * j;
      clip.markers(3 * j + 2, t) = speed_mps * t / fps;
    }
  return clip;
}

int run(const std::string& args) { return std::system((std::string(FLOWSTEP_EXE) + " " + args).c_str()); }

}  // namespace

TEST_CASE("clip_io: a saved clip loads back with markers, controls and fps", "[clip_io]") {
  const std::string path = testdata::temp_dir() + "/clip.npz";
  const flow::Clip clip = line_clip(30, 20, 1.2f);
  flow::save_clip_npz(path, clip);
  const flow::NpzArchive archive = flow::read_npz(path);
  CHECK(archive.at("markers").shape == std::vector<int64_t>{30, 21, 3});
  CHECK(archive.at("markers").dtype == "<f4");
  CHECK(archive.at("controls").shape == std::vector<int64_t>{30, 3});
  CHECK(archive.at("fps").shape.empty());

  const flow::Clip back = flow::load_clip(path);
  CHECK(back.fps == 20.0f);
  CHECK(back.markers == clip.markers);
  REQUIRE(back.controls.cols() == 30);
  CHECK(back.controls(0, 10) == Approx(1.2 / 20).margin(1e-4));  // forward metres per frame

  flow::LoadOptions at10;
  at10.fps = 10;
  const flow::Clip slow = flow::load_clip(path, at10);
  CHECK(slow.frames() == 15);
  CHECK(slow.fps == 10.0f);
  CHECK(slow.markers.col(3).isApprox(clip.markers.col(6)));
  CHECK(slow.controls.size() == 0);  // per-frame controls are not resampled
}

TEST_CASE("clip_io: the origin in a clip's metadata loads back, data has none", "[clip_io]") {
  const std::string dir = testdata::temp_dir();
  const flow::Clip clip = line_clip(30, 20, 1.2f);
  flow::save_clip_npz(dir + "/generated.npz", clip, {"assets/models/stmg.safetensors", true});
  flow::save_clip_npz(dir + "/data.npz", clip);
  flow::LoadNotes generated, data;
  flow::load_clip(dir + "/generated.npz", {}, &generated);
  flow::load_clip(dir + "/data.npz", {}, &data);
  CHECK(generated.origin.model == "assets/models/stmg.safetensors");
  CHECK(generated.origin.feet_cleaned);
  CHECK(data.origin.model.empty());
  CHECK_FALSE(data.origin.feet_cleaned);
  CHECK_FALSE(generated.origin.feet_locked);
  CHECK_FALSE(data.origin.feet_locked);
  // Live foot locking, alone and with cleanup, is labelled and read back as such.
  for (bool cleaned : {false, true}) {
    const std::string path = dir + "/locked" + std::to_string(cleaned) + ".npz";
    flow::save_clip_npz(path, clip, {"assets/models/stmg-robust.safetensors", cleaned, true});
    flow::LoadNotes locked;
    flow::load_clip(path, {}, &locked);
    CHECK(locked.origin.feet_locked);
    CHECK(locked.origin.feet_cleaned == cleaned);
  }
}

TEST_CASE("clip_io: (T, 63) markers and the Edinburgh (N, T, 66) format", "[clip_io]") {
  const std::string dir = testdata::temp_dir();
  const flow::Clip clip = line_clip(12, 30, 1.0f);
  flow::NpzArchive flat;
  flat["markers"] = flow::npy_from_floats({12, 63}, clip.markers.data());
  const float fps = 30;
  flat["fps"] = flow::npy_from_floats({}, &fps);
  flow::write_npz(dir + "/flat.npz", flat);
  flow::LoadOptions keep;
  keep.fps = 0;
  CHECK(flow::load_clip(dir + "/flat.npz", keep).markers == clip.markers);

  // Two clips of 61 frames at 60 fps; clip 1 walks 0.02 m per frame along local x, turning by 0.
  const int frames = 61;
  std::vector<float> clips(2 * frames * 66, 0.0f);
  for (int t = 0; t < frames; ++t) {
    float* row = &clips[(frames + t) * 66];
    for (int j = 0; j < 21; ++j) row[3 * j + 1] = 0.05f * j;
    row[63] = 0.02f;
  }
  flow::NpzArchive edinburgh;
  edinburgh["clips"] = flow::npy_from_floats({2, frames, 66}, clips.data());
  flow::write_npz(dir + "/edinburgh.npz", edinburgh);
  flow::LoadOptions second;
  second.clip_index = 1;
  const flow::Clip walk = flow::load_clip(dir + "/edinburgh.npz", second);
  REQUIRE(walk.frames() == 21);  // 1 s at 60 fps resampled to 20 fps
  CHECK(walk.fps == 20.0f);
  CHECK(flow::marker_at(walk.markers, 20, flow::Head).isApprox(Eigen::Vector3f(1.2f, 0.6f, 0), 1e-5f));
  second.clip_index = 2;
  CHECK_THROWS_WITH(flow::load_clip(dir + "/edinburgh.npz", second), Catch::Contains("clip index 2 out of range"));
}

TEST_CASE("clip_io: bad clips are rejected with the file named", "[clip_io]") {
  const std::string dir = testdata::temp_dir();
  const float fps = 20;
  std::vector<float> m(5 * 60, 0.0f);
  flow::NpzArchive bad_shape;
  bad_shape["markers"] = flow::npy_from_floats({5, 60}, m.data());
  bad_shape["fps"] = flow::npy_from_floats({}, &fps);
  flow::write_npz(dir + "/shape.npz", bad_shape);
  CHECK_THROWS_WITH(flow::load_clip(dir + "/shape.npz"), Catch::Contains("shape.npz: 'markers' must be (T, 21, 3)"));

  flow::NpzArchive no_fps;
  no_fps["markers"] = flow::npy_from_floats({1, 63}, m.data());
  flow::write_npz(dir + "/nofps.npz", no_fps);
  CHECK_THROWS_WITH(flow::load_clip(dir + "/nofps.npz"), Catch::Contains("nofps.npz: missing array 'fps'"));

  flow::NpzArchive bad_controls = no_fps;
  bad_controls["fps"] = flow::npy_from_floats({}, &fps);
  bad_controls["controls"] = flow::npy_from_floats({2, 3}, m.data());
  flow::write_npz(dir + "/controls.npz", bad_controls);
  CHECK_THROWS_WITH(flow::load_clip(dir + "/controls.npz"), Catch::Contains("'controls' must be (1, 3)"));

  m[4] = std::nanf("");
  flow::NpzArchive nan = no_fps;
  nan["markers"] = flow::npy_from_floats({1, 63}, m.data());
  nan["fps"] = flow::npy_from_floats({}, &fps);
  flow::write_npz(dir + "/nan.npz", nan);
  // NaN is a gap (test_gaps.cpp), but a marker with no seen frame at all cannot be filled.
  CHECK_THROWS_WITH(flow::load_clip(dir + "/nan.npz"), Catch::Contains("nan.npz: marker LHipJoint is never seen"));
  m[4] = std::numeric_limits<float>::infinity();
  nan["markers"] = flow::npy_from_floats({1, 63}, m.data());
  flow::write_npz(dir + "/inf.npz", nan);
  CHECK_THROWS_WITH(flow::load_clip(dir + "/inf.npz"),
                    Catch::Contains("inf.npz: markers[0, 1, 1] (LHipJoint on frame 0) is infinite"));

  flow::NpzArchive other;
  other["weights"] = flow::npy_from_floats({1}, &fps);
  flow::write_npz(dir + "/other.npz", other);
  CHECK_THROWS_WITH(flow::load_clip(dir + "/other.npz"), Catch::Contains("neither 'markers'"));
  CHECK_THROWS_WITH(flow::load_clip(dir + "/walk.fbx"),
                    Catch::Contains("unsupported file type '.fbx' (expected .bvh, .npz or .csv)"));
  CHECK_THROWS_WITH(flow::load_clip(std::string(FLOWSTEP_SOURCE_DIR) + "/tests/fixtures/two_bones.bvh"),
                    Catch::Contains("two_bones.bvh: unrecognized skeleton"));
  CHECK_THROWS_AS(flow::save_clip_npz(dir + "/empty.npz", flow::Clip{}), flow::Error);
}

TEST_CASE("clip_io: flowstep import --help, bad input, atomic output", "[clip_io][cli]") {
  const std::string dir = testdata::temp_dir();
  CHECK(run("import --help > /dev/null") == 0);
  CHECK(run("import " + dir + "/nothing.bvh -o " + dir + "/x.npz 2> /dev/null") != 0);
  CHECK_FALSE(std::filesystem::exists(dir + "/x.npz"));

  // A failed import leaves an existing output untouched.
  const std::string out = dir + "/kept.npz";
  flow::save_clip_npz(out, line_clip(5, 20, 1.0f));
  const std::string before = flow::read_file(out);
  const std::string bad = dir + "/bad.bvh";
  flow::write_file_atomically(bad, [](std::ostream& o) { o << "HIERARCHY\nROOT a\n{\n"; });
  CHECK(run("import " + bad + " -o " + out + " 2> " + dir + "/err.txt") != 0);
  CHECK(flow::read_file(out) == before);
  const std::string err = flow::read_file(dir + "/err.txt");
  CHECK_THAT(err, Catch::Contains("bad.bvh:4: unexpected end of file"));
  CHECK(std::count(err.begin(), err.end(), '\n') == 1);
  CHECK(run("import " + out + " -o " + dir + "/y.npz --fps -1 2> /dev/null") != 0);
  CHECK(run("import " + out + " -o " + dir + "/y.npz --fps 0 2> /dev/null") == 0);  // 0 keeps the source's rate
  flow::LoadOptions keep;
  keep.fps = 0.0f;
  CHECK(flow::load_clip(dir + "/y.npz", keep).fps == 20.0f);
}

TEST_CASE("clip_io: flowstep import of the real clips", "[clip_io][cli][data]") {
  REQUIRE_SHARED_DATA();
  const std::string dir = testdata::temp_dir();
  struct Expect {
    std::string path;
    int frames;
  };
  for (const Expect& e :
       {Expect{testdata::cmu_clip("02_01"), 57}, Expect{testdata::bandai_clip("dataset-2_walk_normal_001"), 182}}) {
    INFO(e.path);
    const std::string out = dir + "/imported.npz";
    REQUIRE(run("import " + e.path + " -o " + out + " 2> " + dir + "/summary.txt") == 0);
    const flow::Clip clip = flow::load_clip(out);
    CHECK(clip.frames() == e.frames);
    CHECK(clip.fps == 20.0f);
    CHECK(clip.controls.cols() == e.frames);
    const std::string summary = flow::read_file(dir + "/summary.txt");
    INFO(summary);
    const size_t at = summary.find("mean root speed ");
    REQUIRE(at != std::string::npos);
    const double speed = std::stod(summary.substr(at + 16));
    CHECK(speed > 1.0);
    CHECK(speed < 1.6);
  }
}
