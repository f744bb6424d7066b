// test_viewer_outputs.cpp — the viewer's outputs checked before the run: a take into a missing
// folder, a screenshot that is not PNG, a video without a folder are refused at start with one line
// naming the file (no window is opened, nothing is lost later); and --screenshot is honoured however
// the run ends, a --record take is written in the format its extension names.
#include "flow/exchange/clip_io.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct ViewRun {
  int status = -1;
  std::string log;
  double seconds = 0;
};

ViewRun view(const std::string& arguments) {
  const std::string log = testdata::temp_dir() + "/view_outputs.log";
  const auto start = std::chrono::steady_clock::now();
  const int raw = std::system((std::string(FLOWSTEP_EXE) + " view " + arguments + " > " + log + " 2>&1").c_str());
  ViewRun r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  r.log = text.str();
  return r;
}

std::string script(const std::string& name, const std::string& text) {
  const std::string path = testdata::temp_dir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST_CASE("the viewer refuses bad outputs at start, before any window", "[viewer][outputs]") {
  const std::string dir = testdata::temp_dir() + "/view_outputs";
  fs::create_directories(dir);
  struct Case {
    std::string arguments, path, why;
  };
  const std::string quit = script("quit.txt", "0.1 quit\n");
  const Case cases[] = {
      {"--record " + dir + "/nodir/take.npz", dir + "/nodir/take.npz", "does not exist"},
      {"--record " + dir + "/take.json", dir + "/take.json", "expected .npz, .csv or .bvh"},
      {"--screenshot " + dir + "/shot.jpg", dir + "/shot.jpg", "expected .png"},
      {"--video " + dir + "/nodir/a.mp4", dir + "/nodir/a.mp4", "does not exist"},
      {"--video " + dir + "/a.gif", dir + "/a.gif", "expected .mp4, .mkv or .mov"},
      {"--script " + script("shot.txt", "0.1 screenshot " + dir + "/nodir/s.png\n0.2 quit\n"), dir + "/nodir/s.png",
       "does not exist"},
      {"--script " + script("rec.txt", "0.1 record " + dir + "/nodir/v.mp4\n0.2 quit\n"), dir + "/nodir/v.mp4",
       "does not exist"},
      {"--script " + quit + " --record " + quit, quit, "is the input"},
  };
  for (const Case& c : cases) {
    const ViewRun r = view("--size 640x480 --msaa 0 " + c.arguments);
    INFO(c.arguments << "\n" << r.log);
    CHECK(r.status == 1);
    CHECK(r.log.find(c.path) != std::string::npos);
    CHECK(r.log.find(c.why) != std::string::npos);
    CHECK(r.log.find("internal error") == std::string::npos);
    CHECK(std::count(r.log.begin(), r.log.end(), '\n') == 1);
  }
  CHECK(std::ifstream(quit).good());  // the script named as the take is still there
  std::ifstream in(quit);
  std::string first;
  std::getline(in, first);
  CHECK(first == "0.1 quit");
}

TEST_CASE("viewer: --screenshot is written however the run ends; --record writes the format it names",
          "[viewer][outputs]") {
  const std::string dir = testdata::temp_dir() + "/view_outputs";
  fs::create_directories(dir);
  const std::string png = dir + "/at_quit.png", csv = dir + "/take.csv";
  fs::remove(png);
  fs::remove(csv);
  // Ended by the script's quit, not by --frames.
  const ViewRun r = view("--size 640x480 --msaa 0 --script " + script("q.txt", "0 hold forward 1 1\n0.5 quit\n") +
                         " --screenshot " + png + " --record " + csv);
  INFO(r.log);
  REQUIRE(r.status == 0);
  CHECK(fs::exists(png));
  CHECK(fs::file_size(png) > 1000);
  REQUIRE(fs::exists(csv));
  flow::LoadOptions keep;
  keep.fps = 0.0f;
  CHECK(flow::load_clip(csv, keep).frames() > 5);
}

TEST_CASE("without a display the viewer says so, not 'internal error'", "[viewer][outputs]") {
  const std::string log = testdata::temp_dir() + "/no_display.log";
  const int raw = std::system(
      ("env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(FLOWSTEP_EXE) + " view --frames 2 > " + log + " 2>&1")
          .c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  INFO(text.str());
  CHECK(WEXITSTATUS(raw) == 1);
  CHECK(text.str().find("no display") != std::string::npos);
  CHECK(text.str().find("internal error") == std::string::npos);
}
