// test_eval.cpp — `flowstep eval` end to end on 2 test clips, cross-checked against `flowstep metrics`;
// and the SVG writer.
#include "flow/core/stats.h"
#include "flow/eval/svg_plot.h"
#include "flow/exchange/clip_io.h"
#include "flow/model/model_file.h"
#include "flow/motion/features.h"
#include "flow/motion/metrics.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

// Runs a command, returns its stdout; `status` gets the exit code.
std::string run(const std::string& command, int& status) {
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  REQUIRE(pipe);
  char buffer[4096];
  for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
  const int raw = ::pclose(pipe);
  status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return out;
}

// Tags nest and close: a small well-formedness check (no DTDs or CDATA in our SVGs).
bool xml_balanced(const std::string& text) {
  std::vector<std::string> open;
  for (size_t i = text.find('<'); i != std::string::npos; i = text.find('<', i + 1)) {
    const size_t end = text.find('>', i);
    if (end == std::string::npos) return false;
    const std::string tag = text.substr(i + 1, end - i - 1);
    if (tag.empty() || tag[0] == '?' || tag[0] == '!') continue;
    if (tag.back() == '/') continue;
    const std::string name = tag.substr(tag[0] == '/' ? 1 : 0, tag.find_first_of(" \t\n") - (tag[0] == '/' ? 1 : 0));
    if (tag[0] != '/') {
      open.push_back(name);
    } else {
      if (open.empty() || open.back() != name) return false;
      open.pop_back();
    }
  }
  return open.empty();
}

// Shipped models if there are any, else small random ones of each variant.
struct TestModels {
  std::string dir;
  std::string options;  // extra `flowstep eval` options they need
};

TestModels models_for_test(const std::string& dir) {
  const fs::path shipped = fs::path(FLOWSTEP_SOURCE_DIR) / "assets" / "models";
  bool have_shipped = true;
  for (const char* name : {"mg", "smg", "stmg"})
    have_shipped = have_shipped && fs::exists(shipped / (std::string(name) + ".safetensors"));
  fs::create_directories(dir);
  if (have_shipped) {  // the paper's three (assets/models may hold others: the report then has more rows)
    for (const char* name : {"mg", "smg", "stmg"}) {
      const std::string file = std::string(name) + ".safetensors";
      fs::remove(fs::path(dir) / file);
      fs::create_symlink(shipped / file, fs::path(dir) / file);
    }
    return {dir, ""};
  }
  flow::Hyperparameters small;
  small.flow_steps = 2;
  small.hidden = 16;
  small.history = 10;
  small.sgcn_layers = 1;
  small.sgcn_channels = 4;
  small.stgcn_layers = 1;
  small.stgcn_channels = 4;
  // Random weights around a real walk's statistics (a training clip), so generation runs a while
  // before the divergence guard stops it, rather than failing on its first frame.
  const flow::Clip walk = flow::load_clip(testdata::bandai_clip("dataset-2_walk_normal_001"));
  const flow::Features f = flow::to_features(walk);
  uint64_t seed = 7;
  for (flow::Variant v : {flow::Variant::MG, flow::Variant::SMG, flow::Variant::STMG}) {
    flow::FlowModel model = flow::make_random_model(v, small, seed++);
    flow::RowStats pose = flow::floored_stats(f.poses, 1e-3f), control = flow::floored_stats(f.controls, 1e-3f);
    model.norm.pose_mean = pose.mean;
    model.norm.pose_std = pose.std;
    model.norm.control_mean = control.mean;
    model.norm.control_std = control.std;
    model.bone_lengths = flow::mean_bone_lengths(walk);
    flow::save_model(dir + "/" + flow::variant_name(v) + ".safetensors", model);
  }
  return {dir, " --temperature 0.1"};  // random flows at τ = 1 leave the skeleton on their first frame
}

const json& row_by_id(const json& tables, const std::string& id) {
  for (const json& row : tables["rows"])
    if (row["id"] == id) return row;
  FAIL("no row " << id);
  throw;
}

}  // namespace

TEST_CASE("svg plot: axes, broken lines, marks, escaped labels", "[eval]") {
  flow::LinePlot plot;
  plot.title = "f <v_tol> & more";
  plot.series.push_back({"a", {0, 1, 2, 3}, {1, 2, std::nan(""), 4}, "#123456", "", 1.5, {{1, 2}}});
  plot.series.push_back({"b", {0, 1}, {3, 3}, flow::plot_color(1), "4,2", 1.0, {}});
  const std::string svg = flow::render_svg(plot);
  CHECK(xml_balanced(svg));
  CHECK(svg.find("f &lt;v_tol&gt; &amp; more") != std::string::npos);
  size_t polylines = 0;
  for (size_t i = svg.find("<polyline"); i != std::string::npos; i = svg.find("<polyline", i + 1)) ++polylines;
  CHECK(polylines == 3);  // the NaN splits series a in two
  CHECK(svg.find("<circle") != std::string::npos);
  CHECK(svg.find("stroke-dasharray=\"4,2\"") != std::string::npos);
}

TEST_CASE("flowstep eval: bad input is an error naming it", "[eval]") {
  const std::string tmp = testdata::temp_dir() + "/eval-bad";
  fs::create_directories(tmp + "/empty");
  int status = 0;
  const std::string base =
      std::string(FLOWSTEP_EXE) + " eval --data " + tmp + " --split " + tmp + "/none.txt -o " + tmp + "/out";
  run(base + " --models " + tmp + "/empty 2> " + tmp + "/err.txt", status);
  CHECK(status == 1);
  CHECK(slurp(tmp + "/err.txt").find("no *.safetensors models") != std::string::npos);
  run(base + " --models " + tmp + "/empty --seeds 0 2> " + tmp + "/err.txt", status);
  CHECK(status == 1);
  CHECK(slurp(tmp + "/err.txt").find("--seeds") != std::string::npos);
  fs::remove_all(tmp);
}

TEST_CASE("flowstep eval on 2 test clips: report structure, and numbers agree with flowstep metrics", "[eval]") {
  REQUIRE_SHARED_DATA();
  const std::string tmp = testdata::temp_dir() + "/eval";
  fs::create_directories(tmp);
  const TestModels models = models_for_test(tmp + "/models");
  const std::string report = tmp + "/report";
  const std::string exe = FLOWSTEP_EXE, data = testdata::bandai_dir();
  int status = 0;
  run(exe + " eval --models " + quoted(models.dir) + models.options + " --data " + quoted(data) + " --split " +
          quoted(data + "/TEST_SPLIT_proposed.txt") + " -o " + quoted(report) +
          " --clips 2 --seeds 1 --threads 2 --save-clips --compare-temperature 0.8 --compare-locked 2> " +
          quoted(tmp + "/progress.txt"),
      status);
  INFO(slurp(tmp + "/progress.txt"));
  REQUIRE(status == 0);
  CHECK(slurp(tmp + "/progress.txt").find("100%") != std::string::npos);

  // report.md: the tables, every model and configuration, bold bests, the findings.
  const std::string md = slurp(report + "/report.md");
  for (const char* text : {"## Table I",
                           "## Table II",
                           "## Table III",
                           "## Table IV",
                           "| — | GT |",
                           "| complete | MG |",
                           "| legs | MG |",
                           "| random:0.3 | MG |",
                           "| left-arm | MG |",
                           "| STMG |",
                           "**",
                           "## Findings",
                           "## The paper's claims, one by one",
                           "**Claim 3:",
                           "## Table V",
                           "## Real gaps",
                           "literal f_est",
                           "skate × GT",
                           "fig3a_footsteps_complete.svg",
                           "## Walk check",
                           "| STMG | straight (1.3, 0.0, 0°/s) |",
                           "## Temperature",
                           "## Live foot locking",
                           "mean skate (m/s) locked"})
    CHECK(md.find(text) != std::string::npos);

  // tables.json: the keys and every row.
  const json tables = json::parse(slurp(report + "/tables.json"));
  for (const char* key : {"format", "settings", "timing", "models", "clips", "vtol", "rows", "walk_check", "claims",
                          "protocol", "gaps", "other_temperature", "feet_locked"})
    CHECK(tables.contains(key));
  // The locked run: the generation rows at the compared τ; trained models' locked heels skate less.
  const json& locked = tables["feet_locked"];
  CHECK(locked["temperature"].get<double>() == Approx(0.8));
  const auto generation_row = [](const json& run, const std::string& id) {
    for (const json& row : run["rows"])
      if (row["id"] == id) return row;
    FAIL("no row " << id);
    throw;
  };
  const json locked_stmg = generation_row(locked, "generation/STMG/complete");
  const json raw_stmg = generation_row(tables["other_temperature"], "generation/STMG/complete");
  if (models.options.empty())
    CHECK(locked_stmg["foot_skate_mean"]["mean"].get<double>() < raw_stmg["foot_skate_mean"]["mean"].get<double>());
  REQUIRE(tables["claims"].size() == 3);
  for (const json& claim : tables["claims"]) CHECK(claim["checks"].size() > 0);
  CHECK(tables["protocol"]["results"].size() == 3 * 4);  // every model, every incomplete configuration
  for (const json& r : tables["protocol"]["results"]) CHECK(r["fill_error_mm"].is_number());
  // The sweep reaches past the ground truth's plateau, and its 95 % point is not the sweep's end.
  CHECK(tables["vtol"].back().get<double>() == Approx(4.0));
  CHECK(row_by_id(tables, "gt")["summary"]["vtol95"]["mean"].get<double>() < tables["vtol"].back().get<double>() - 0.5);
  CHECK(row_by_id(tables, "gt")["summary"]["foot_skate"]["mean"].is_number());
  CHECK(row_by_id(tables, "gt")["summary"]["skate_ratio"]["mean"].get<double>() == Approx(1.0));
  REQUIRE(tables["walk_check"]["models"].size() == 3);
  for (const json& m : tables["walk_check"]["models"]) CHECK(m["constants"].size() == 2);  // 1 seed, 2 commands
  REQUIRE(tables["clips"].size() == 2);
  REQUIRE(tables["models"].size() == 3);
  // GT; per model 5 generation and 4 x 3 reconstruction rows (reverse, forward, reverse anchored)
  CHECK(tables["rows"].size() == 1 + 3 * 5 + 3 * 12);
  for (const json& row : tables["rows"]) {
    for (const char* key : {"f_est", "vtol95", "mu", "sigma", "bone_rmse", "bone_sigma", "diverged", "log_likelihood",
                            "truth_log_likelihood", "fill_error_mm", "foot_skate", "slide_cm", "skate_ratio",
                            "f_est_literal", "vtol95_literal"})
      CHECK(row["summary"].contains(key));
    CHECK(row["curve_literal"].size() == tables["vtol"].size());
    CHECK(row["curve"].size() == tables["vtol"].size());
    CHECK(row["clips"].size() == 1);
  }
  CHECK(row_by_id(tables, "reconstruction/SMG/random:0.3/forward")["summary"]["fill_error_mm"]["mean"].is_number());
  const json& anchored = row_by_id(tables, "reconstruction/SMG/random:0.3/reverse-anchored");
  CHECK(anchored["anchored"].get<bool>());
  CHECK_FALSE(row_by_id(tables, "reconstruction/SMG/random:0.3/reverse")["anchored"].get<bool>());
  CHECK(anchored["summary"]["fill_error_mm"]["mean"].get<double>() !=
        row_by_id(tables, "reconstruction/SMG/random:0.3/reverse")["summary"]["fill_error_mm"]["mean"].get<double>());

  // curves.csv: one column per row, one line per tolerance.
  std::istringstream csv(slurp(report + "/curves.csv"));
  std::string header, line;
  std::getline(csv, header);
  CHECK(header.rfind("vtol,gt,generation/MG/complete,", 0) == 0);
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  CHECK(lines == int(tables["vtol"].size()));

  for (const char* name :
       {"fig3a_footsteps_complete.svg", "fig3b_footsteps_incomplete.svg", "fig_bone_rmse_over_time.svg"}) {
    const std::string svg = slurp(report + "/" + name);
    INFO(name);
    CHECK(svg.rfind("<?xml", 0) == 0);
    CHECK(svg.find("<svg") != std::string::npos);
    CHECK(svg.find("<polyline") != std::string::npos);
    CHECK(xml_balanced(svg));
  }

  // The saved clips, measured by `flowstep metrics` against the saved ground truth, give the row's numbers.
  for (const char* id : {"gt", "generation/MG/complete", "generation/STMG/legs", "reconstruction/SMG/arms/reverse"}) {
    INFO(id);
    const json& row = row_by_id(tables, id);
    const json& clips = row["clips"][0];
    std::vector<int> summed(tables["vtol"].size(), 0);
    double steps = 0, squared = 0, frames = 0;
    for (size_t k = 0; k < clips.size(); ++k) {
      const json& clip = clips[k];
      const std::string truth = row_by_id(tables, "gt")["clips"][0][k]["file"].get<std::string>();
      const json m = json::parse(
          run(exe + " metrics " + quoted(clip["file"].get<std::string>()) + " --reference " + quoted(truth), status));
      REQUIRE(status == 0);
      CHECK(m["footsteps"]["f_est"] == clip["f_est"]);
      CHECK(m["footsteps"]["vtol95"].get<double>() == Approx(clip["vtol95"].get<double>()).margin(1e-6));
      CHECK(m["bones"]["rmse"].get<double>() == Approx(clip["bone_rmse"].get<double>()).epsilon(1e-5).margin(1e-9));
      CHECK(m["clip"]["frames"] == clip["frames"]);
      steps += m["footsteps"]["f_est"].get<double>();
      squared += std::pow(m["bones"]["rmse"].get<double>(), 2) * m["clip"]["frames"].get<double>();
      frames += m["clip"]["frames"].get<double>();
      for (size_t i = 0; i < summed.size(); ++i) summed[i] += m["footsteps"]["curve"][i][1].get<int>();
    }
    const json& s = row["summary"];
    CHECK(s["f_est"]["mean"].get<double>() == steps);
    CHECK(s["bone_rmse"]["mean"].get<double>() == Approx(std::sqrt(squared / frames)).epsilon(1e-5).margin(1e-9));
    const int peak = *std::max_element(summed.begin(), summed.end());
    size_t at95 = 0;
    while (summed[at95] < 0.95 * peak) ++at95;
    CHECK(s["vtol95"]["mean"].get<double>() == Approx(tables["vtol"][at95].get<double>()).margin(1e-6));
  }
  // Generation ran: not every generated clip was stopped by the divergence guard on its first frame.
  int clips = 0, frozen = 0;
  for (const json& row : tables["rows"])
    if (row["task"] == "generation")
      for (const json& clip : row["clips"][0]) ++clips, frozen += clip["diverged_at"] == tables["settings"]["history"];
  CHECK(frozen < clips);
  // The ground truth measured against itself is rigid: its bone RMSE is (near) zero.
  CHECK(row_by_id(tables, "gt")["summary"]["bone_rmse"]["mean"].get<double>() < 1e-3);
  fs::remove_all(tmp);
}
