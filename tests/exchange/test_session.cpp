// test_session.cpp — authoring sessions: edits add takes and undo/redo walk the history without
// losing one; a session saves atomically and loads back; a damaged session, a missing take and a
// changed model file are each said on one line.
#include "flow/core/error.h"
#include "flow/exchange/session.h"
#include "flow/io/file_hash.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

namespace {

namespace fs = std::filesystem;

flow::SessionTake take_named(const std::string& name, int parent = -1) {
  flow::SessionTake t;
  t.file = name + ".npz";
  t.name = name;
  t.parent = parent;
  return t;
}

std::string error_of(const std::string& json) {
  try {
    flow::parse_session(json, "s.json");
  } catch (const flow::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("session: every edit is a new take; undo and redo walk the history and keep every take", "[session]") {
  flow::Session s;
  CHECK(!flow::can_undo(s));
  flow::add_take(s, take_named("walk"));
  flow::add_take(s, take_named("regen", 0));
  flow::add_take(s, take_named("trim", 1));
  CHECK(s.selected_take == 2);
  flow::undo(s);
  CHECK(s.selected_take == 1);
  flow::undo(s);
  CHECK(s.selected_take == 0);
  CHECK(!flow::can_undo(s));
  flow::redo(s);
  CHECK(s.selected_take == 1);
  // A new edit after an undo drops the redo, but the take that redo would have shown stays in the list.
  flow::add_take(s, take_named("splice", 1));
  CHECK(s.selected_take == 3);
  CHECK(!flow::can_redo(s));
  CHECK(s.takes.size() == 4);
  CHECK(s.history == std::vector<int>{0, 1, 3});
  flow::undo(s);
  CHECK(s.selected_take == 1);
}

TEST_CASE("session: saved and loaded back, takes beside it, models by fingerprint", "[session]") {
  const std::string dir = testdata::temp_dir() + "/session";
  fs::create_directories(dir);
  const std::string model = dir + "/model.safetensors";
  std::ofstream(model) << "weights";
  flow::Session s;
  flow::SessionTake walk = take_named("walk");
  walk.model = model;
  walk.model_hash = flow::file_fingerprint(model);
  walk.edit = "generate --path";
  flow::add_take(s, walk);
  flow::add_take(s, take_named("regen", 0));
  s.paths.push_back(flow::parse_path(R"({"waypoints": [{"x": 0, "z": 0, "speed": 1}, {"x": 2, "z": 1}]})", "p"));
  s.selection_begin_s = 1.5;
  s.selection_end_s = 3.0;
  for (const auto& t : s.takes) std::ofstream(dir + "/" + t.file) << "npz";
  const std::string file = dir + "/session.json";
  flow::save_session(file, s);
  const flow::Session back = flow::load_session(file);
  REQUIRE(back.takes.size() == 2);
  CHECK(back.takes[0].model_hash == walk.model_hash);
  CHECK(back.takes[1].parent == 0);
  CHECK(back.paths.size() == 1);
  CHECK(back.paths[0].waypoints[1].x == 2);
  CHECK(back.selected_take == 1);
  CHECK(back.selection_end_s == 3.0);
  CHECK(back.history == s.history);
  CHECK(flow::model_changes(back, file).empty());

  // The model file changes: the session says so, naming the take and the model.
  std::ofstream(model) << "other weights";
  const std::vector<std::string> changes = flow::model_changes(back, file);
  REQUIRE(changes.size() == 1);
  CHECK(changes[0].find("take 0 (walk)") != std::string::npos);
  CHECK(changes[0].find("changed since the take was made") != std::string::npos);
  fs::remove(model);
  CHECK(flow::model_changes(back, file)[0].find("is missing") != std::string::npos);

  // A take's file missing: loading refuses, naming it.
  fs::remove(dir + "/regen.npz");
  CHECK_THROWS_WITH(flow::load_session(file), Catch::Contains("take 1 (regen)") && Catch::Contains("is missing"));
}

TEST_CASE("session: damaged sessions are refused on one line", "[session]") {
  CHECK(error_of("{").find("s.json: not valid JSON") != std::string::npos);
  CHECK(error_of(R"({"format": "other"})").find("not a flowstep session") != std::string::npos);
  CHECK(error_of(R"({"format": "flowstep-session", "version": 7})").find("version 7") != std::string::npos);
  const std::string head = R"({"format": "flowstep-session", "version": 1, )";
  CHECK(error_of(head + R"("takes": [{"file": "../../etc/passwd"}]})").find("leaves the session's folder") !=
        std::string::npos);
  CHECK(error_of(head + R"("takes": [{"file": "/tmp/a.npz"}]})").find("relative") != std::string::npos);
  CHECK(error_of(head + R"("takes": [{"file": "a.npz", "parent": 0}]})").find("\"parent\" is 0") != std::string::npos);
  CHECK(error_of(head + R"("takes": [], "selected_take": 3})").find("\"selected_take\" is 3") != std::string::npos);
  CHECK(error_of(head + R"("takes": [], "history": [0]})").find("not a take index") != std::string::npos);
  CHECK(error_of(head + R"("paths": [{"waypoints": []}]})").find("s.json: path 0: a path needs at least 2") !=
        std::string::npos);
  CHECK(error_of(head + R"("selection_s": [3, 1]})").find("selection_s") != std::string::npos);
  CHECK(error_of(head + R"("takes": []})").empty());
}
