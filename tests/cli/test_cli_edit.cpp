// test_cli_edit.cpp — `flowstep generate --path` and `flowstep edit ...` run as a user would, on the
// shipped stmg-robust model: the take walks its path, the edits keep what they must keep, write their
// provenance, and refuse bad requests on one line without touching any file.
#include "flow/exchange/clip_io.h"
#include "flow/exchange/take.h"
#include "flow/io/npz.h"
#include "tests/cli_run.h"
#include "tests/generated_walk.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

namespace {

namespace fs = std::filesystem;
using testcli::flowstep;
using testcli::one_line_error;
using testcli::Run;

struct Files {
  std::string dir, model, path, walk;
};

// A path and the take that walks it, made once.
const Files& files() {
  static const Files f = [] {
    Files out;
    out.dir = testdata::temp_dir() + "/cli_edit";
    fs::create_directories(out.dir);
    out.model = testgen::shipped_model("stmg-robust");
    out.path = out.dir + "/path.json";
    out.walk = out.dir + "/walk.npz";
    std::ofstream(out.path) << R"({"waypoints": [{"x": 0, "z": 0, "speed": 1.3}, {"x": 4, "z": 0, "speed": 1.3},
                                                {"x": 6, "z": 3, "speed": 1.3}, {"x": 6, "z": 6}]})";
    if (!out.model.empty())
      flowstep("generate --model " + out.model + " --path " + out.path + " --seed 3 -o " + out.walk);
    return out;
  }();
  return f;
}

std::string bytes_of(const std::string& file) { return testcli::slurp(file); }

}  // namespace

TEST_CASE("cli generate --path: the take walks the path and says how closely", "[cli][edit]") {
  const Files& f = files();
  if (f.model.empty()) return;
  REQUIRE(fs::exists(f.walk));
  const flow::Take take = flow::load_take(f.walk);
  CHECK(take.clip.frames() > 100);
  CHECK(take.provenance.made_by == "generate --path");
  CHECK(take.provenance.seed == 3);
  CHECK(take.provenance.model_hash.rfind("fnv1a64:", 0) == 0);
  CHECK(take.provenance.path["waypoints"].size() == 4);
  // The last frame's hip is near the last waypoint.
  const int last = take.clip.frames() - 1;
  CHECK(std::hypot(take.clip.markers(0, last) - 6.0, take.clip.markers(2, last) - 6.0) < 0.25);

  const Run bad = flowstep("generate --model " + f.model + " --path " + f.dir + "/missing.json -o " + f.dir + "/x.npz");
  CHECK(one_line_error(bad));
  CHECK(bad.err.find("missing.json") != std::string::npos);
  std::ofstream(f.dir + "/fast.json") << R"({"waypoints": [{"x": 0, "z": 0, "speed": 12}, {"x": 4, "z": 0}]})";
  const Run fast = flowstep("generate --model " + f.model + " --path " + f.dir + "/fast.json -o " + f.dir + "/x.npz");
  CHECK(one_line_error(fast));
  CHECK(fast.err.find("fast.json: waypoint 0: speed 12") != std::string::npos);
  const Run mixed =
      flowstep("generate --model " + f.model + " --path " + f.path + " --missing left-arm -o " + f.dir + "/x.npz");
  CHECK(one_line_error(mixed));
  CHECK(mixed.err.find("do not apply") != std::string::npos);
  CHECK(!fs::exists(f.dir + "/x.npz"));
}

TEST_CASE("cli edit regenerate: frames outside the span are the input's, the provenance says what was done",
          "[cli][edit]") {
  const Files& f = files();
  if (f.model.empty()) return;
  const std::string out = f.dir + "/regen.npz";
  const Run r = flowstep("edit regenerate " + f.walk + " --span 2:3.5 --seed 5 -o " + out);
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.err.find("join at 2.00 s") != std::string::npos);
  const flow::Take in = flow::load_take(f.walk), edited = flow::load_take(out);
  REQUIRE(edited.clip.frames() == in.clip.frames());
  CHECK(edited.clip.markers.leftCols(40) == in.clip.markers.leftCols(40));
  CHECK(edited.clip.markers.rightCols(in.clip.frames() - 70) == in.clip.markers.rightCols(in.clip.frames() - 70));
  CHECK(edited.clip.markers.middleCols(40, 30) != in.clip.markers.middleCols(40, 30));
  CHECK(edited.provenance.made_by == "edit regenerate");
  REQUIRE(edited.provenance.edits.size() == 1);
  CHECK(edited.provenance.edits[0]["frames"] == nlohmann::json({40, 70}));
  CHECK(edited.provenance.edits[0]["seed"] == 5);
  CHECK(edited.provenance.path["waypoints"].size() == 4);  // carried from the take it edited

  // The span's controls changed: recorded with the edit.
  const Run faster =
      flowstep("edit regenerate " + f.walk + " --span 2:3.5 --speed 1.3 --turn 20 -o " + f.dir + "/faster.npz");
  INFO(faster.err);
  REQUIRE(faster.status == 0);
  const flow::Take fast = flow::load_take(f.dir + "/faster.npz");
  CHECK(fast.provenance.edits[0]["speed_scale"] == Approx(1.3));
  CHECK(fast.clip.markers.leftCols(40) == in.clip.markers.leftCols(40));

  // Edit the edit: the history of edits grows.
  const Run again = flowstep("edit trim " + out + " --span 1:4 -o " + f.dir + "/trimmed.npz");
  REQUIRE(again.status == 0);
  const flow::Take trimmed = flow::load_take(f.dir + "/trimmed.npz");
  CHECK(trimmed.clip.frames() == 60);
  CHECK(trimmed.clip.markers == edited.clip.markers.middleCols(20, 60));
  CHECK(trimmed.provenance.edits.size() == 2);
}

TEST_CASE("cli edit splice and delete: the first take kept, the result continues", "[cli][edit]") {
  const Files& f = files();
  if (f.model.empty()) return;
  const std::string out = f.dir + "/splice.npz";
  const Run r = flowstep("edit splice " + f.walk + " " + f.walk + " --transition 0.75 -o " + out);
  INFO(r.err);
  REQUIRE(r.status == 0);
  const flow::Take in = flow::load_take(f.walk), spliced = flow::load_take(out);
  CHECK(spliced.clip.frames() == 2 * in.clip.frames() + 15);
  CHECK(spliced.clip.markers.leftCols(in.clip.frames()) == in.clip.markers);
  const Run d = flowstep("edit delete " + f.walk + " --span 2:4 -o " + f.dir + "/deleted.npz");
  INFO(d.err);
  REQUIRE(d.status == 0);
  CHECK(flow::load_take(f.dir + "/deleted.npz").clip.frames() == in.clip.frames() - 40 + 20);
}

TEST_CASE("cli edit: bad requests are refused on one line and nothing is overwritten", "[cli][edit]") {
  const Files& f = files();
  if (f.model.empty()) return;
  const std::string before = bytes_of(f.walk);
  const Run same = flowstep("edit regenerate " + f.walk + " --span 2:3 -o " + f.walk);
  CHECK(one_line_error(same));
  CHECK(same.err.find("never over its input") != std::string::npos);
  const Run outside = flowstep("edit regenerate " + f.walk + " --span 2:900 -o " + f.dir + "/o.npz");
  CHECK(one_line_error(outside));
  CHECK(outside.err.find("outside the take") != std::string::npos);
  const Run early = flowstep("edit regenerate " + f.walk + " --span 0.1:2 -o " + f.dir + "/o.npz");
  CHECK(one_line_error(early));
  CHECK(early.err.find("must start at least") != std::string::npos);
  const Run span = flowstep("edit trim " + f.walk + " --span two:three -o " + f.dir + "/o.npz");
  CHECK(one_line_error(span));
  // A take at another frame rate: the walk's markers written at 30 fps.
  flow::Take fast = flow::load_take(f.walk);
  fast.clip.fps = 30;
  flow::save_take(f.dir + "/fast.npz", fast);
  const Run rates = flowstep("edit splice " + f.walk + " " + f.dir + "/fast.npz -o " + f.dir + "/o.npz");
  CHECK(one_line_error(rates));
  CHECK(rates.err.find("at 20 fps and") != std::string::npos);
  CHECK(rates.err.find("fast.npz at 30 fps") != std::string::npos);
  // A take that names no model needs --model.
  flow::Take data = flow::load_take(f.walk);
  data.provenance = {};
  data.origin = {};
  flow::save_take(f.dir + "/data.npz", data);
  const Run nomodel = flowstep("edit regenerate " + f.dir + "/data.npz --span 2:3 -o " + f.dir + "/o.npz");
  CHECK(one_line_error(nomodel));
  CHECK(nomodel.err.find("pass --model") != std::string::npos);
  CHECK(!fs::exists(f.dir + "/o.npz"));
  CHECK(bytes_of(f.walk) == before);
}
