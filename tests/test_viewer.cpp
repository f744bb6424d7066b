// test_viewer.cpp — the viewer end to end, run by script under a (virtual) X display.
// Built into flowstep_viewer_tests; scripts/test.sh runs ctest under xvfb-run.
#include "flow/npz.h"
#include "flow/skeleton.h"
#include "test_data.h"

#include <catch2/catch.hpp>
#include <stb/stb_image.h>  // the implementation is Debian's libstb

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
  // Heading 0 faces +z (flow/features.h): forward is +z, sideways is x.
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
  // At 1280x720 the 3D area is x in [336, 1280), y in [0, 484) (app/panel_sidebar.cpp); skip the
  // HUD boxes at its top. Character A is orange, B blue (app/viewer_scene.cpp).
  auto count = [&](int x0, int x1, bool orange) {
    int n = 0;
    for (int y = 110; y < 484; ++y)
      for (int x = x0; x < x1; ++x) {
        const int r = png.at(x, y)[0], g = png.at(x, y)[1], b = png.at(x, y)[2];
        n += orange ? (r > 120 && r - b > 70 && g < 0.8 * r) : (b > 120 && b - r > 60);
      }
    return n;
  };
  const int middle = 336 + (1280 - 336) / 2;
  CHECK(count(336, middle, true) > 300);
  CHECK(count(middle, 1280, false) > 300);
  CHECK(count(336, middle, false) < 50);
  CHECK(count(middle, 1280, true) < 50);
}

TEST_CASE("a malformed script is refused with its file and line", "[viewer]") {
  const std::string script = write_script("bad.txt", "0 hold forward 1 2\n1 jump high\n");
  const std::string log = testdata::temp_dir() + "/bad.log";
  CHECK(run_view("--script " + script, log) == 1);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(text.find("bad.txt:2: unknown action 'jump'") != std::string::npos);
}
