// test_cli_root_motion.cpp — `flowstep generate`'s root motion: on by default (the viewer's
// one-character default), labelled in the metadata, deterministic per seed, and off on request.
#include "flow/exchange/clip_io.h"
#include "flow/io/npz.h"
#include "tests/cli_run.h"
#include "tests/generated_walk.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>

namespace {

nlohmann::json metadata_of(const std::string& path) {
  const flow::NpzArchive archive = flow::read_npz(path);
  const auto& bytes = archive.at("metadata").bytes;
  return nlohmann::json::parse(std::string(bytes.begin(), bytes.end()));
}

}  // namespace

TEST_CASE("cli generate: the root follows the feet by default, labelled; off integrates the command",
          "[cli][generate][root_follow]") {
  const std::string model = testgen::shipped_model("stmg-robust");
  REQUIRE_FALSE(model.empty());  // shipped in the repository
  const std::string dir = testdata::temp_dir() + "/cli_root_motion";
  std::filesystem::create_directories(dir);
  const std::string common = " --model " + model + " --constant 1.4,0,0 --frames 120 --temperature 0.8 --seed 3";
  REQUIRE(testcli::flowstep("generate" + common + " -o " + dir + "/a.npz").status == 0);
  REQUIRE(testcli::flowstep("generate" + common + " -o " + dir + "/b.npz").status == 0);
  REQUIRE(testcli::flowstep("generate" + common + " --root-motion off -o " + dir + "/raw.npz").status == 0);
  CHECK(metadata_of(dir + "/a.npz").at("root") == "follows the feet");
  CHECK(metadata_of(dir + "/raw.npz").at("root") == "integrates the controls");

  const flow::Clip a = flow::load_clip(dir + "/a.npz"), b = flow::load_clip(dir + "/b.npz");
  const flow::Clip raw = flow::load_clip(dir + "/raw.npz");
  CHECK(a.markers == b.markers);  // deterministic per seed
  CHECK(a.markers != raw.markers);
  // Integrated, the hips end exactly where the command puts the root; following the feet, within the
  // clamp of it (the hips ride on the root either way).
  const float commanded = 1.4f * 120 / a.fps;
  CHECK(std::abs(raw.markers(3 * flow::Hip + 2, 119) - commanded) < 0.3f);
  CHECK(std::abs(a.markers(3 * flow::Hip + 2, 119) - commanded) < 0.3f + 0.15f);

  const testcli::Run bad = testcli::flowstep("generate" + common + " --root-motion sideways -o " + dir + "/c.npz");
  CHECK(bad.status != 0);
  CHECK_FALSE(std::filesystem::exists(dir + "/c.npz"));
  std::filesystem::remove_all(dir);
}
