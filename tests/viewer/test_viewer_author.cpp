// test_viewer_author.cpp — authoring in the viewer, by script: a path walked into a take, a span
// regenerated, undo and redo, a trim and a splice, the session saved beside its takes and loaded back;
// a malformed author line is refused with its file and line. Uses the shipped stmg-robust model.
#include "flow/exchange/session.h"
#include "flow/exchange/take.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;

std::string model_file() {
  const std::string path = std::string(FLOWSTEP_SOURCE_DIR) + "/assets/models/stmg-robust.safetensors";
  return fs::exists(path) ? path : "";
}

int run_script(const std::string& name, const std::string& text, const std::string& log) {
  const std::string script = testdata::temp_dir() + "/" + name;
  std::ofstream(script) << text;
  const std::string command =
      std::string(FLOWSTEP_EXE) + " view --model " + model_file() + " --script " + script + " > " + log + " 2>&1";
  return WEXITSTATUS(std::system(command.c_str()));
}

std::string slurp(const std::string& file) {
  std::ifstream in(file);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST_CASE("viewer author: walk a path, regenerate, undo, trim, splice, save and load a session", "[viewer]") {
  if (model_file().empty()) {
    WARN("skipped: assets/models/stmg-robust.safetensors not found");
    return;
  }
  const std::string dir = testdata::temp_dir() + "/author_session";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string log = testdata::temp_dir() + "/author.log";
  const int status = run_script("author.script",
                                "0 author waypoint 0 0 1.2\n"
                                "0 author waypoint 4 0 1.2\n"
                                "0 author waypoint 4 3 1.2\n"
                                "0.1 author walk\n"
                                "0.2 author select 2 3.5\n"
                                "0.3 author regenerate 7\n"
                                "0.4 author undo\n"
                                "0.5 author redo\n"
                                "0.6 author select 1 3\n"
                                "0.7 author trim\n"
                                "0.8 author take 0\n"
                                "0.9 author splice 2 0.5\n"
                                "1.0 author save " +
                                    dir + "/session.json\n1.1 quit\n",
                                log);
  INFO(slurp(log));
  REQUIRE(status == 0);
  const flow::Session session = flow::load_session(dir + "/session.json");
  REQUIRE(session.takes.size() == 4);
  CHECK(session.takes[1].edit == "regenerate");
  CHECK(session.takes[1].parent == 0);
  CHECK(session.takes[3].edit == "splice");
  CHECK(session.selected_take == 3);
  CHECK(session.history == std::vector<int>{0, 1, 2, 3});
  CHECK(session.paths.size() == 1);
  CHECK(session.takes[0].model_hash.rfind("fnv1a64:", 0) == 0);
  const flow::Take walk = flow::load_take(dir + "/take-0.npz"), regen = flow::load_take(dir + "/take-1.npz");
  const flow::Take trimmed = flow::load_take(dir + "/take-2.npz"), spliced = flow::load_take(dir + "/take-3.npz");
  REQUIRE(regen.clip.frames() == walk.clip.frames());
  CHECK(regen.clip.markers.leftCols(40) == walk.clip.markers.leftCols(40));
  CHECK(regen.clip.markers.rightCols(walk.clip.frames() - 70) == walk.clip.markers.rightCols(walk.clip.frames() - 70));
  CHECK(trimmed.clip.frames() == 40);
  CHECK(trimmed.clip.markers == regen.clip.markers.middleCols(20, 40));  // trimmed from the redone take
  CHECK(spliced.clip.frames() == walk.clip.frames() + 10 + 40);
  CHECK(spliced.clip.markers.leftCols(walk.clip.frames()) == walk.clip.markers);
  CHECK(regen.provenance.edits.size() == 1);

  // Loaded back: take 1 selected and saved again elsewhere, every take written beside the new file.
  const std::string other = dir + "/again";
  fs::create_directories(other);
  const int again = run_script("author_load.script",
                               "0 author load " + dir + "/session.json\n0.1 author take 1\n0.2 author save " + other +
                                   "/session.json\n0.3 quit\n",
                               log);
  INFO(slurp(log));
  REQUIRE(again == 0);
  // Saving a new session over that one is refused: its takes are not lost.
  const std::string session_bytes = slurp(dir + "/session.json");
  CHECK(run_script("author_over.script",
                   "0 author waypoint 0 0 1.2\n0 author waypoint 3 0 1.2\n0.1 author walk\n0.2 author save " + dir +
                       "/session.json\n0.3 quit\n",
                   log) != 0);
  CHECK(slurp(log).find("exists (another session)") != std::string::npos);
  CHECK(slurp(dir + "/session.json") == session_bytes);
  const flow::Session reloaded = flow::load_session(other + "/session.json");
  CHECK(reloaded.takes.size() == 4);
  CHECK(reloaded.selected_take == 1);
  CHECK(flow::load_take(other + "/take-3.npz").clip.markers == spliced.clip.markers);
}

TEST_CASE("viewer author: a malformed author line is refused with its file and line", "[viewer]") {
  if (model_file().empty()) return;
  const std::string log = testdata::temp_dir() + "/author_bad.log";
  CHECK(run_script("author_bad.script", "0 author waypoint 0 zero 1\n1 quit\n", log) != 0);
  const std::string text = slurp(log);
  CHECK(text.find("author_bad.script:1") != std::string::npos);
  CHECK(text.find("expected a number") != std::string::npos);
  CHECK(run_script("author_bad2.script", "0 author fly\n1 quit\n", log) != 0);
  CHECK(slurp(log).find("unknown author action 'fly'") != std::string::npos);
  // An edit that cannot be done (no take yet) stops the script with the reason.
  CHECK(run_script("author_bad3.script", "0 author trim\n1 quit\n", log) != 0);
  CHECK(slurp(log).find("no take selected") != std::string::npos);
}

TEST_CASE("viewer author: a click on the floor places a waypoint where the pixel looks", "[viewer]") {
  if (model_file().empty()) return;
  const std::string dir = testdata::temp_dir() + "/author_click";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string log = testdata::temp_dir() + "/author_click.log";
  // Two clicks on the floor of the first view (framebuffer pixels), one on the sky, then the walk.
  const int status = run_script("author_click.script",
                                "0 compare off\n0 author waypoint 0 0 1.2\n0.5 author click 800 250\n"
                                "0.6 author click 900 300\n0.7 author walk\n0.8 author save " +
                                    dir + "/session.json\n0.9 author click 800 5\n1 quit\n",
                                log);
  const std::string text = slurp(log);
  INFO(text);
  CHECK(status != 0);  // the last click is on the sky
  CHECK(text.find("no floor under pixel (800, 5)") != std::string::npos);
  const flow::Session session = flow::load_session(dir + "/session.json");
  REQUIRE(session.paths.size() == 1);
  const auto& w = session.paths[0].waypoints;
  REQUIRE(w.size() == 3);
  // On the floor near the character, and apart.
  for (size_t i = 1; i < 3; ++i) CHECK(std::hypot(w[i].x, w[i].z) < 20);
  CHECK(std::hypot(w[1].x - w[2].x, w[1].z - w[2].z) > 0.3);
}
