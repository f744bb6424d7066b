// test_viewer.cpp — the viewer end to end, run by script under a (virtual) X display.
// Built into flowstep_viewer_tests; scripts/test.sh runs ctest under xvfb-run.
// Until trained models exist, the model tests use random-weight models that speak in body-shaped
// poses (flow/model/development_model.h), saved to a temporary folder: with them the distance walked is the
// controls integrated, so the tests check the control, mask and divergence paths, not motion quality.
#include "flow/exchange/clip_io.h"
#include "flow/io/npz.h"
#include "flow/model/development_model.h"
#include "flow/model/model_file.h"
#include "flow/motion/skeleton.h"
#include "flow/motion/synthetic_walk.h"
#include "tests/test_data.h"

#include <stb/stb_image.h>  // the implementation is Debian's libstb
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <string>

namespace {

std::string write_script(const std::string& name, const std::string& text) {
  const std::string path = testdata::temp_dir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

int run_view(const std::string& arguments, const std::string& log = "/dev/null") {
  const std::string command = std::string(FLOWSTEP_EXE) + " view " + arguments + " > " + log + " 2>&1";
  return WEXITSTATUS(std::system(command.c_str()));
}

struct Png {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
  const unsigned char* at(int x, int y) const { return rgb.data() + 3 * (static_cast<size_t>(y) * width + x); }
};

Png load_png(const std::string& path) {
  Png png;
  int channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &png.width, &png.height, &channels, 3);
  REQUIRE(data != nullptr);
  png.rgb.assign(data, data + static_cast<size_t>(png.width) * png.height * 3);
  stbi_image_free(data);
  return png;
}

std::vector<float> floats(const flow::NpzArchive& npz, const std::string& name) {
  return flow::npy_to_floats(flow::npz_get(npz, name, "take"), name);
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A walking-normalized model of random weights, saved once per variant and test run. Its pose
// deviation is shrunk to 2.5 mm: random flows make standardized poses of up to ~16, which with the
// walk's deviations would break short bones (and the divergence guard) within a few frames.
std::string model_file(flow::Variant variant) {
  const std::string path = testdata::temp_dir() + "/" + flow::variant_name(variant) + ".safetensors";
  if (std::ifstream(path)) return path;
  flow::FlowModel model = flow::make_development_model(variant, 5, flow::small_hyperparameters());
  model.norm.pose_std.setConstant(0.0025f);
  flow::save_model(path, model);
  return path;
}

// A model made to blow up: every ActNorm, inverted, scales by e^6, so the first pose it generates is
// orders of magnitude too large and the generator's divergence guard trips.
std::string exploding_model_file() {
  const std::string path = testdata::temp_dir() + "/exploding.safetensors";
  flow::FlowModel model = flow::make_development_model(flow::Variant::MG, 9, flow::small_hyperparameters());
  for (flow::FlowStep& step : model.flow_steps) step.actnorm.logs.setConstant(-6.0f);
  flow::prepare(model);
  flow::save_model(path, model);
  return path;
}

// Pixels of character A (orange) or B (blue) in columns [x0, x1) of the 3D area of a 1280x720 shot
// (x in [336, 1280), y in [0, 484): app/viewer/panel_sidebar.cpp), below the HUD boxes at its top.
int character_pixels(const Png& png, int x0, int x1, bool orange) {
  int n = 0;
  for (int y = 110; y < 484; ++y)
    for (int x = x0; x < x1; ++x) {
      const int r = png.at(x, y)[0], g = png.at(x, y)[1], b = png.at(x, y)[2];
      n += orange ? (r > 120 && r - b > 70 && g < 0.8 * r) : (b > 120 && b - r > 60);
    }
  return n;
}
constexpr int kMiddle = 336 + (1280 - 336) / 2;

}  // namespace

TEST_CASE("viewer renders a frame that is not blank", "[viewer]") {
  const std::string png_path = testdata::temp_dir() + "/frame.png";
  REQUIRE(run_view("--size 640x480 --frames 8 --screenshot " + png_path) == 0);
  const Png png = load_png(png_path);
  CHECK(png.width == 640);
  CHECK(png.height == 480);
  std::set<int> colours;
  for (int y = 0; y < png.height; y += 3)
    for (int x = 0; x < png.width; x += 3) {
      const unsigned char* p = png.at(x, y);
      colours.insert((p[0] >> 3) << 10 | (p[1] >> 3) << 5 | (p[2] >> 3));
    }
  CHECK(colours.size() > 100);  // a blank or one-colour frame has a handful
}

TEST_CASE("a 5 s scripted drive forward moves the root forward", "[viewer]") {
  const std::string take = testdata::temp_dir() + "/forward.npz";
  const std::string script = write_script("forward.txt", "0 hold forward 1 5\n5 quit\n");
  REQUIRE(run_view("--size 640x480 --msaa 0 --script " + script + " --record " + take) == 0);
  const flow::NpzArchive npz = flow::read_npz(take);
  const std::vector<float> markers = floats(npz, "markers");
  const int frames = static_cast<int>(markers.size() / flow::kPoseDim);
  CHECK(frames >= 95);
  CHECK(frames <= 101);
  const float* first = &markers[flow::Hip * 3];
  const float* last = &markers[(frames - 1) * flow::kPoseDim + flow::Hip * 3];
  // Heading 0 faces +z (flow/motion/features.h): forward is +z, sideways is x.
  CHECK(last[2] - first[2] > 4.0f);
  CHECK(last[2] - first[2] < 9.0f);
  CHECK(std::fabs(last[0] - first[0]) < 0.3f);
}

TEST_CASE("knocking out the left arm by script shows in the recorded mask", "[viewer]") {
  const std::string take = testdata::temp_dir() + "/left_arm.npz";
  const std::string script = write_script("left_arm.txt", "0 hold forward 1 2\n1 missing left_arm\n2 quit\n");
  REQUIRE(run_view("--size 640x480 --msaa 0 --script " + script + " --record " + take) == 0);
  const flow::NpzArchive npz = flow::read_npz(take);
  const flow::NpyArray& missing = flow::npz_get(npz, "missing", take);
  REQUIRE(missing.shape.size() == 2);
  REQUIRE(missing.shape[1] == flow::kMarkers);
  const int frames = static_cast<int>(missing.shape[0]);
  REQUIRE(frames >= 30);
  auto is_missing = [&](int frame, int marker) { return missing.bytes[frame * flow::kMarkers + marker] != 0; };
  for (int j = 0; j < flow::kMarkers; ++j) CHECK_FALSE(is_missing(5, j));
  const std::set<int> left_arm = {flow::LShoulder, flow::LElbow, flow::LHand, flow::LHandIndex};
  for (int j = 0; j < flow::kMarkers; ++j) CHECK(is_missing(frames - 1, j) == (left_arm.count(j) == 1));
}

TEST_CASE("compare mode shows two characters side by side", "[viewer]") {
  const std::string png_path = testdata::temp_dir() + "/compare.png";
  const std::string script =
      write_script("compare.txt", "0 compare on\n0 hold forward 1 2\n1.5 screenshot " + png_path + "\n1.6 quit\n");
  REQUIRE(run_view("--size 1280x720 --msaa 0 --script " + script) == 0);
  const Png png = load_png(png_path);
  // Character A is orange, B blue (app/viewer/viewer_scene.cpp).
  CHECK(character_pixels(png, 336, kMiddle, true) > 300);
  CHECK(character_pixels(png, kMiddle, 1280, false) > 300);
  CHECK(character_pixels(png, 336, kMiddle, false) < 50);
  CHECK(character_pixels(png, kMiddle, 1280, true) < 50);
}

TEST_CASE("a malformed script is refused with its file and line", "[viewer]") {
  const std::string script = write_script("bad.txt", "0 hold forward 1 2\n1 jump high\n");
  const std::string log = testdata::temp_dir() + "/bad.log";
  CHECK(run_view("--script " + script, log) == 1);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(text.find("bad.txt:2: unknown action 'jump'") != std::string::npos);
}

TEST_CASE("a script time that is not a finite number is refused, not waited for forever", "[viewer]") {
  // nan_time.txt: "nan pause on" then "0.5 quit"; the NaN time was accepted and the quit never ran.
  const std::string log = testdata::temp_dir() + "/nan.log";
  CHECK(run_view("--script " + std::string(FLOWSTEP_SOURCE_DIR) + "/tests/fixtures/hostile/nan_time.txt", log) == 1);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(text.find("nan_time.txt:1: expected a finite time in seconds, at least 0, got 'nan'") != std::string::npos);
  for (const char* time : {"inf", "-inf", "1e400", "NaN"}) {
    INFO(time);
    const std::string script = write_script("time.txt", std::string(time) + " quit\n");
    CHECK(run_view("--script " + script) == 1);
  }
}

// ---------------------------------------------------------------- with models

TEST_CASE("a model driven forward for 5 s by script walks its root 4-9 m forward", "[viewer][model]") {
  const std::string take = testdata::temp_dir() + "/model_forward.npz";
  const std::string script = write_script("model_forward.txt", "0 hold forward 1 5\n5 quit\n");
  REQUIRE(run_view("--size 640x480 --msaa 0 --model " + model_file(flow::Variant::STMG) + " --script " + script +
                   " --record " + take) == 0);
  const flow::NpzArchive npz = flow::read_npz(take);
  const std::vector<float> markers = floats(npz, "markers");
  const std::vector<float> log_likelihood = floats(npz, "log_likelihood");
  const int frames = static_cast<int>(markers.size() / flow::kPoseDim);
  CHECK(frames >= 95);
  CHECK(frames <= 101);
  // A model, not playback: every frame has a likelihood.
  REQUIRE(static_cast<int>(log_likelihood.size()) == frames);
  for (float ll : log_likelihood) CHECK(std::isfinite(ll));
  const float* first = &markers[flow::Hip * 3];
  const float* last = &markers[(frames - 1) * flow::kPoseDim + flow::Hip * 3];
  CHECK(last[2] - first[2] > 4.0f);
  CHECK(last[2] - first[2] < 9.0f);
  CHECK(std::fabs(last[0] - first[0]) < 0.5f);
}

TEST_CASE("knocking out the left arm of a model shows in its recorded history mask", "[viewer][model]") {
  const std::string take = testdata::temp_dir() + "/model_left_arm.npz";
  const std::string script = write_script("model_left_arm.txt", "0 hold forward 1 2\n1 missing left-arm\n2 quit\n");
  REQUIRE(run_view("--size 640x480 --msaa 0 --model " + model_file(flow::Variant::MG) + " --script " + script +
                   " --record " + take) == 0);
  const flow::NpzArchive npz = flow::read_npz(take);
  const flow::NpyArray& missing = flow::npz_get(npz, "missing", take);
  REQUIRE(missing.shape.size() == 2);
  const int frames = static_cast<int>(missing.shape[0]);
  REQUIRE(frames >= 38);
  auto is_missing = [&](int frame, int marker) { return missing.bytes[frame * flow::kMarkers + marker] != 0; };
  const std::set<int> left_arm = {flow::LShoulder, flow::LElbow, flow::LHand, flow::LHandIndex};
  int masked_frames = 0;
  for (int f = 0; f < frames; ++f) {
    bool all = true, only = true;
    for (int j = 0; j < flow::kMarkers; ++j) {
      all = all && (!left_arm.count(j) || is_missing(f, j));
      only = only && (left_arm.count(j) || !is_missing(f, j));
    }
    CHECK(only);
    masked_frames += all;
    if (f < 15) CHECK_FALSE(is_missing(f, flow::LHand));  // before the script's t = 1 s
  }
  CHECK(masked_frames >= 18);  // from t = 1 s to the end
  CHECK(masked_frames <= 22);
}

// Live foot locking (flow/motion/foot_lock.h): on for one driven character until chosen, switched by
// script, and labelled in what is recorded.
TEST_CASE("one driven model locks its feet unless the script turns it off, and the take says which",
          "[viewer][model]") {
  auto recorded_feet = [](const std::string& name, const std::string& actions) {
    const std::string take = testdata::temp_dir() + "/" + name + ".npz";
    REQUIRE(run_view("--size 640x480 --msaa 0 --model " + model_file(flow::Variant::MG) + " --script " +
                     write_script(name + ".txt", actions) + " --record " + take) == 0);
    const flow::NpzArchive npz = flow::read_npz(take);
    const auto& bytes = npz.at("metadata").bytes;
    return nlohmann::json::parse(std::string(bytes.begin(), bytes.end()))["feet"].get<std::string>();
  };
  CHECK(recorded_feet("lock_default", "0 hold forward 1 1\n1 quit\n") == "locked");
  CHECK(recorded_feet("lock_off", "0 lockfeet off\n0 hold forward 1 1\n1 quit\n") == "raw");
  const std::string log = testdata::temp_dir() + "/lock_bad.log";
  CHECK(run_view("--script " + write_script("lock_bad.txt", "0 lockfeet maybe\n"), log) == 1);
  CHECK(read_text(log).find("lock_bad.txt:1:") != std::string::npos);
}

TEST_CASE("one driven model's root follows its feet unless the script turns it off, and the take says which",
          "[viewer][model][root_follow]") {
  auto recorded = [](const std::string& name, const std::string& actions) {
    const std::string take = testdata::temp_dir() + "/" + name + ".npz";
    REQUIRE(run_view("--size 640x480 --msaa 0 --model " + model_file(flow::Variant::MG) + " --script " +
                     write_script(name + ".txt", actions) + " --record " + take) == 0);
    const flow::NpzArchive npz = flow::read_npz(take);
    const auto& bytes = npz.at("metadata").bytes;
    return nlohmann::json::parse(std::string(bytes.begin(), bytes.end()))["root"].get<std::string>();
  };
  CHECK(recorded("root_default", "0 hold forward 1 1\n1 quit\n") == "follows the feet");
  CHECK(recorded("root_off", "0 rootmotion off\n0 hold forward 1 1\n1 quit\n") == "integrates the controls");
  CHECK(recorded("root_compare", "0 compare on\n0 hold forward 1 1\n1 quit\n") == "integrates the controls");
  const std::string log = testdata::temp_dir() + "/root_bad.log";
  CHECK(run_view("--script " + write_script("root_bad.txt", "0 rootmotion maybe\n"), log) == 1);
  CHECK(read_text(log).find("root_bad.txt:1:") != std::string::npos);
}

// Until the user picks, the left slot follows the view (app/viewer/viewer.cpp, follow_default_models):
// compare mode opens on the paper's STMG, one character on the robust STMG where it is shipped.
TEST_CASE("compare mode opens on the paper's STMG and one character on the robust one", "[viewer][model]") {
  const std::string models = std::string(FLOWSTEP_SOURCE_DIR) + "/assets/models/";
  if (!std::ifstream(models + "stmg.safetensors")) return;  // no bundled models: nothing to choose between
  const bool robust = static_cast<bool>(std::ifstream(models + "stmg-robust.safetensors"));
  auto recorded_model = [](const std::string& name, const std::string& actions) {
    const std::string take = testdata::temp_dir() + "/" + name + ".npz";
    REQUIRE(run_view("--size 640x480 --msaa 0 --script " + write_script(name + ".txt", actions) + " --record " +
                     take) == 0);
    const flow::NpzArchive npz = flow::read_npz(take);
    const auto& bytes = npz.at("metadata").bytes;
    return nlohmann::json::parse(std::string(bytes.begin(), bytes.end()))["model"].get<std::string>();
  };
  CHECK(recorded_model("defaults_compare", "0.3 quit\n") == "STMG");
  CHECK(recorded_model("defaults_single", "0 compare off\n0.3 quit\n") == (robust ? "STMG (stmg-robust)" : "STMG"));
  CHECK(recorded_model("defaults_back", "0 compare off\n0.1 compare on\n0.3 quit\n") == "STMG");
}

TEST_CASE("compare mode shows two models side by side", "[viewer][model]") {
  const std::string png_path = testdata::temp_dir() + "/model_compare.png";
  const std::string script =
      write_script("model_compare.txt", "0 hold forward 1 2\n1.5 screenshot " + png_path + "\n1.6 quit\n");
  const std::string log = testdata::temp_dir() + "/model_compare.log";
  REQUIRE(run_view("--size 1280x720 --msaa 0 --model " + model_file(flow::Variant::STMG) + " --compare " +
                       model_file(flow::Variant::MG) + " --script " + script,
                   log) == 0);
  const Png png = load_png(png_path);
  CHECK(character_pixels(png, 336, kMiddle, true) > 300);
  CHECK(character_pixels(png, kMiddle, 1280, false) > 300);
  CHECK(character_pixels(png, 336, kMiddle, false) < 50);
  CHECK(character_pixels(png, kMiddle, 1280, true) < 50);
}

TEST_CASE("a model that diverges freezes with a warning while the app runs on", "[viewer][model]") {
  const std::string take = testdata::temp_dir() + "/diverged.npz";
  const std::string png_path = testdata::temp_dir() + "/diverged.png";
  const std::string log = testdata::temp_dir() + "/diverged.log";
  const std::string script =
      write_script("diverged.txt", "0 hold forward 1 3\n2.5 screenshot " + png_path + "\n3 quit\n");
  // A sound model on the left (the recorded one), the exploding one on the right.
  REQUIRE(run_view("--size 1280x720 --msaa 0 --model " + model_file(flow::Variant::MG) + " --compare " +
                       exploding_model_file() + " --script " + script + " --record " + take,
                   log) == 0);
  CHECK(read_text(log).find("diverged") != std::string::npos);
  const flow::NpzArchive npz = flow::read_npz(take);
  CHECK(flow::npz_get(npz, "missing", take).shape[0] >= 58);  // the left one kept walking for 3 s
  // The warning box (dark red) over the right view; the left character still drawn.
  const Png png = load_png(png_path);
  int warning = 0;
  for (int y = 100; y < 300; ++y)
    for (int x = kMiddle; x < 1280; ++x) {
      const unsigned char* p = png.at(x, y);
      warning += p[0] > 90 && p[0] < 140 && p[1] < 40 && p[2] < 40;
    }
  CHECK(warning > 2000);
  CHECK(character_pixels(png, 336, kMiddle, true) > 300);
}

TEST_CASE("reconstruct mode fills knocked-out markers of a clip", "[viewer][model]") {
  const std::string clip = testdata::temp_dir() + "/walk.npz";
  flow::WalkOptions o;
  o.seconds = 4.0f;
  flow::save_clip_npz(clip, flow::synthetic_walk(o).clip);
  const std::string png_path = testdata::temp_dir() + "/reconstruct.png";
  const std::string script =
      write_script("reconstruct.txt", "0 mode reconstruct\n1 screenshot " + png_path + "\n1.1 quit\n");
  REQUIRE(run_view("--size 1280x720 --msaa 0 --model " + model_file(flow::Variant::STMG) + " --clip " + clip +
                   " --missing left-arm --script " + script) == 0);
  const Png png = load_png(png_path);
  int green = 0;                   // the reconstructed colour (app/viewer/viewer_scene.cpp)
  for (int y = 140; y < 420; ++y)  // below the HUD text, above the timeline
    for (int x = 336; x < 1280; ++x) {
      const unsigned char* p = png.at(x, y);
      green += p[1] > 140 && p[1] - p[0] > 40 && p[1] - p[2] > 30;
    }
  CHECK(green > 150);
}

namespace {

// Pixels that differ between two screenshots of the same run, the HUD boxes (measured times) aside.
int differing_pixels(const std::string& partial, const std::string& full) {
  const Png a = load_png(partial), b = load_png(full);
  REQUIRE(a.width == b.width);
  REQUIRE(a.height == b.height);
  int differing = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      if (x >= 336 && y < 110) continue;
      for (int c = 0; c < 3; ++c) differing += std::abs(a.at(x, y)[c] - b.at(x, y)[c]) > 1;
    }
  return differing;
}

}  // namespace

TEST_CASE("the UI layer's partial frames show what drawing everything shows", "[viewer]") {
  // The benchmark drives both characters and scrolls every plot; 150 frames of it, screenshots of
  // the last, once with the docked panels drawn again only where they changed, once drawn in full.
  const std::string partial = testdata::temp_dir() + "/partial.png", full = testdata::temp_dir() + "/full.png";
  const std::string log = testdata::temp_dir() + "/partial.log";
  REQUIRE(run_view("--size 1280x720 --benchmark --frames 150 --screenshot " + partial, log) == 0);
  REQUIRE(run_view("--size 1280x720 --benchmark --frames 150 --no-ui-cache --screenshot " + full) == 0);
  const std::string report = read_text(log);
  const auto at = report.find("panels redrawn: ");
  if (at == std::string::npos) {
    WARN("no partial presentation on this display (GLX_MESA_copy_sub_buffer under llvmpipe): not tested");
    return;
  }
  CHECK(std::stod(report.substr(at + 16)) < 30.0);  // percent of the panels' pixels drawn per frame
  CHECK(differing_pixels(partial, full) == 0);
}

TEST_CASE("the UI layer's partial frames stay right when only a plot's lines change", "[viewer][model]") {
  // README's compare shot: once no heel has touched down for 10 s, the contact bars stop changing
  // and the damage covers the heel-speed lines only; the bars' clearing callback, redrawn with an
  // empty clip, used to wipe those lines (a blank heel plot).
  const std::string partial = testdata::temp_dir() + "/lines_partial.png";
  const std::string full = testdata::temp_dir() + "/lines_full.png";
  const std::string body = "0 hold forward 1 12\n3 hold turn 0.5 3\n6 missing legs\n11 screenshot ";
  REQUIRE(run_view("--size 1280x720 --script " + write_script("lines_partial.txt", body + partial + "\n11.1 quit\n")) ==
          0);
  REQUIRE(run_view("--size 1280x720 --no-ui-cache --script " +
                   write_script("lines_full.txt", body + full + "\n11.1 quit\n")) == 0);
  CHECK(differing_pixels(partial, full) == 0);
}

namespace {

bool have_program(const std::string& name) {
  return std::system(("command -v " + name + " > /dev/null 2>&1").c_str()) == 0;
}

// ffprobe's frame count and duration (s) of a video's first stream.
std::pair<int, double> probe_video(const std::string& path) {
  const std::string out = path + ".probe";
  const std::string command =
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=nb_read_frames:format=duration -of default=noprint_wrappers=1 '" +
      path + "' > '" + out + "'";
  REQUIRE(std::system(command.c_str()) == 0);
  const std::string text = read_text(out);
  const auto value = [&](const std::string& key) {
    const size_t at = text.find(key + "=");
    REQUIRE(at != std::string::npos);
    return std::stod(text.substr(at + key.size() + 1));
  };
  return {static_cast<int>(value("nb_read_frames")), value("duration")};
}

}  // namespace

TEST_CASE("video from the command line runs at the true rate: N frames make N/60 s", "[viewer][video]") {
  const std::string dir = testdata::temp_dir();
  // Without ffmpeg a video request fails, saying so, and writes nothing.
  const std::string log = dir + "/novideo.log";
  const std::string command = "PATH=/nonexistent " + std::string(FLOWSTEP_EXE) + " view --frames 2 --video " + dir +
                              "/none.mp4 > " + log + " 2>&1";
  CHECK(WEXITSTATUS(std::system(command.c_str())) != 0);
  CHECK(read_text(log).find("ffmpeg is not installed") != std::string::npos);
  CHECK_FALSE(std::ifstream(dir + "/none.mp4"));
  // A PNG sequence is asked for with a folder.
  REQUIRE(run_view("--size 640x360 --msaa 0 --frames 3 --video " + dir + "/frames/") == 0);
  CHECK(std::ifstream(dir + "/frames/frame_00002.png"));
  CHECK_FALSE(std::ifstream(dir + "/frames/frame_00003.png"));

  if (!have_program("ffmpeg") || !have_program("ffprobe")) {
    WARN("skipped the MP4 checks: ffmpeg is not installed (scripts/install-deps.sh installs it)");
    return;
  }
  const std::string whole = dir + "/whole.mp4";
  // What a killed recording left in the writers' temporary scheme is cleared by the next recording.
  const std::string stale = whole + ".tmp-999999.mp4";
  std::ofstream(stale) << "half a video";
  REQUIRE(run_view("--size 640x360 --msaa 0 --frames 45 --video " + whole) == 0);
  CHECK_FALSE(std::ifstream(stale));
  const auto [frames, seconds] = probe_video(whole);
  CHECK(frames == 45);
  CHECK(seconds == Approx(45 / 60.0).margin(0.02));

  // A script starts and stops a recording into a named file: 0.5 s of viewer time.
  const std::string part = dir + "/part.mp4";
  const std::string script = write_script("record.txt", "0.5 record " + part + "\n1.0 record stop\n1.2 quit\n");
  REQUIRE(run_view("--size 640x360 --msaa 0 --script " + script) == 0);
  const auto [part_frames, part_seconds] = probe_video(part);
  CHECK(part_frames == 30);
  CHECK(part_seconds == Approx(0.5).margin(0.02));
  for (const auto& entry : std::filesystem::directory_iterator(dir))  // no temporary left beside it
    CHECK(entry.path().filename().string().rfind("part.mp4.tmp-", 0) == std::string::npos);
}
