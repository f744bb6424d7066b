// test_proportions.cpp — a clip's build against a model's (flow/motion/proportions.h), and the
// commands' rescaling of another skeleton with a note (app/model_fit.h, through `flowstep score`).
#include "flow/exchange/clip_io.h"
#include "flow/model/development_model.h"
#include "flow/model/model_file.h"
#include "flow/motion/metrics.h"
#include "flow/motion/proportions.h"
#include "flow/motion/synthetic_walk.h"
#include "tests/cli_run.h"
#include "tests/test_data.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>

namespace {

// The walk with every bone below the hips 40 % longer: the same motion on longer legs.
flow::Clip long_legged(const flow::Clip& walk) {
  Eigen::VectorXf bones = flow::mean_bone_lengths(walk);
  for (int m : {flow::LKnee, flow::LHeel, flow::RKnee, flow::RHeel}) bones[m - 1] *= 1.4f;
  return flow::rescale_bones(walk, bones);
}

}  // namespace

TEST_CASE("rescale_bones sets every bone to the reference and keeps its direction", "[proportions]") {
  flow::WalkOptions o;
  o.seconds = 2.0f;
  const flow::Clip walk = flow::synthetic_walk(o).clip;
  const Eigen::VectorXf reference = flow::mean_bone_lengths(walk);
  const flow::Clip longer = long_legged(walk);
  const flow::ProportionCheck check = flow::compare_proportions(longer, reference);
  CHECK(check.worst == Approx(0.4).margin(0.01));
  CHECK((check.worst_bone == flow::LKnee - 1 || check.worst_bone == flow::LHeel - 1 ||
         check.worst_bone == flow::RKnee - 1 || check.worst_bone == flow::RHeel - 1));
  const flow::Clip back = flow::rescale_bones(longer, reference);
  for (int t = 0; t < back.frames(); t += 5) {
    const auto lengths = flow::bone_lengths_at(back.markers, t);
    for (int b = 0; b < flow::kBones; ++b) CHECK(lengths[size_t(b)] == Approx(reference[b]).margin(1e-5));
  }
  // Rescaling is idempotent in the target: longer legs taken back give the walk at the reference build.
  CHECK((back.markers - flow::rescale_bones(walk, reference).markers).cwiseAbs().maxCoeff() < 1e-4f);
  CHECK(flow::compare_proportions(walk, reference).worst < 0.05);
}

TEST_CASE("score rescales a clip of another build with a note; --as-is scores it unchanged", "[proportions][cli]") {
  const std::string dir = testdata::temp_dir() + "/proportions";
  std::filesystem::create_directories(dir);
  const std::string model = dir + "/mg.safetensors", clip = dir + "/long_legs.npz";
  flow::save_model(model, flow::make_development_model(flow::Variant::MG, 3, flow::small_hyperparameters()));
  flow::WalkOptions o;
  o.seconds = 3.0f;
  flow::save_clip_npz(clip, long_legged(flow::synthetic_walk(o).clip));
  const testcli::Run rescaled = testcli::flowstep("score --model " + model + " --clip " + clip);
  INFO(rescaled.err);
  REQUIRE(rescaled.status == 0);
  CHECK(rescaled.err.find("another skeleton: rescaled to the model's proportions") != std::string::npos);
  const testcli::Run as_is = testcli::flowstep("score --model " + model + " --clip " + clip + " --as-is");
  REQUIRE(as_is.status == 0);
  CHECK(as_is.err.find("rescaled") == std::string::npos);
  CHECK(nlohmann::json::parse(rescaled.out)["mean"].get<double>() >
        nlohmann::json::parse(as_is.out)["mean"].get<double>());
}

TEST_CASE("a CMU clip scores better rescaled than as it is", "[proportions][cli][data]") {
  const std::string cmu = testdata::cmu_clip("02_01");
  const std::string model = std::string(FLOWSTEP_SOURCE_DIR) + "/assets/models/stmg.safetensors";
  if (!std::filesystem::exists(cmu) || !std::filesystem::exists(model)) {
    WARN("skipped: no ../shared/data/cmu_bvh or shipped model");
    return;
  }
  const testcli::Run rescaled = testcli::flowstep("score --model " + model + " --clip " + cmu);
  const testcli::Run as_is = testcli::flowstep("score --model " + model + " --clip " + cmu + " --as-is");
  REQUIRE(rescaled.status == 0);
  REQUIRE(as_is.status == 0);
  CHECK(rescaled.err.find("another skeleton") != std::string::npos);
  CHECK(nlohmann::json::parse(rescaled.out)["mean"].get<double>() >
        2 * nlohmann::json::parse(as_is.out)["mean"].get<double>());  // both negative: at least halved in size
}
