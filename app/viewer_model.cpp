#include "app/viewer_model.h"

#include "flow/model/development_model.h"
#include "flow/model/generator.h"
#include "flow/motion/metrics.h"
#include "flow/model/model_file.h"

#include <cctype>
#include <filesystem>

namespace app {
namespace {

// One generator and the mask it was last given; shared by the source's two functions.
struct ModelRun {
  std::shared_ptr<const flow::FlowModel> model;
  flow::Generator generator;
  MarkerMask missing{};
  Eigen::Vector3f control = Eigen::Vector3f::Zero();
};

}  // namespace

CharacterSource make_model_source(std::shared_ptr<const flow::FlowModel> model, std::string name) {
  auto run = std::make_shared<ModelRun>();
  run->model = model;
  run->generator = flow::make_generator(*model, 1);
  CharacterSource source;
  source.name = std::move(name);
  source.is_model = true;
  source.model = model;
  source.bone_lengths = model->bone_lengths;
  source.reset = [run](std::uint64_t seed, const MarkerMask& missing) {
    run->missing = missing;
    flow::set_missing(run->generator, 0, missing);
    flow::restart(run->generator, 0, seed);
  };
  source.step = [run](const CharacterInput& in, CharacterFrame& out) {
    flow::Generator& gen = run->generator;
    if (in.missing != run->missing) flow::set_missing(gen, 0, run->missing = in.missing);
    gen.options.temperature = in.temperature;
    run->control = in.control;
    flow::step(gen, run->control);
    flow::place_pose(gen.pose.col(0).data(), in.root, out.markers.data());
    out.missing = in.missing;
    out.diverged = gen.diverged(0);
    out.log_likelihood = gen.log_likelihood[0];
  };
  return source;
}

CharacterSource make_model_source(const std::string& path) {
  auto model = std::make_shared<const flow::FlowModel>(flow::load_model(path));
  // "MG", or "MG (walk_v2)" when the file is not simply named after its variant.
  std::string name = flow::variant_name(model->variant), stem = std::filesystem::path(path).stem().string();
  std::string lower = name;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (stem != lower) name += " (" + stem + ")";
  return make_model_source(model, name);
}

CharacterSource make_development_source(flow::Variant variant) {
  const std::uint64_t seed = 7 + static_cast<std::uint64_t>(variant);
  auto model = std::make_shared<const flow::FlowModel>(flow::make_development_model(variant, seed, flow::default_hyperparameters(variant)));
  return make_model_source(model, std::string(flow::variant_name(variant)) + " (random weights)");
}

std::vector<ModelChoice> bundled_models() {
  std::vector<ModelChoice> out;
  for (flow::Variant v : {flow::Variant::STMG, flow::Variant::MG, flow::Variant::SMG}) {
    std::string stem = flow::variant_name(v);
    for (char& c : stem) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const std::string path = std::string(FLOWSTEP_ASSET_DIR) + "/models/" + stem + ".safetensors";
    if (std::filesystem::exists(path)) out.push_back({flow::variant_name(v), path, v});
  }
  return out;
}

CharacterSource make_source(const ModelChoice& choice) {
  return choice.path.empty() ? make_development_source(choice.variant) : make_model_source(choice.path);
}

}  // namespace app
