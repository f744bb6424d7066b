#include "app/viewer/viewer_model.h"

#include "flow/model/development_model.h"
#include "flow/model/generator.h"
#include "flow/model/model_file.h"
#include "flow/motion/metrics.h"

#include <algorithm>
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
  flow::FootLock lock;  // live foot locking, when asked for (reset whenever it is off)
};

}  // namespace

CharacterSource make_model_source(std::shared_ptr<const flow::FlowModel> model, std::string name) {
  auto run = std::make_shared<ModelRun>();
  run->model = model;
  run->generator = flow::make_generator(*model, 1);
  run->lock = flow::make_foot_lock(model->fps);
  CharacterSource source;
  source.name = std::move(name);
  source.is_model = true;
  source.model = model;
  source.bone_lengths = model->bone_lengths;
  source.reset = [run](std::uint64_t seed, const MarkerMask& missing) {
    run->missing = missing;
    flow::set_missing(run->generator, 0, missing);
    flow::restart(run->generator, 0, seed);
    flow::reset(run->lock);
  };
  source.tick = [run](const CharacterInput& in, CharacterFrame& out) {
    flow::Generator& gen = run->generator;
    if (in.missing != run->missing) flow::set_missing(gen, 0, run->missing = in.missing);
    gen.options.temperature = in.temperature;
    run->control = in.control;
    if (in.root_motion != gen.options.follow_feet) flow::set_follow_feet(gen, in.root_motion);
    // Shown at the driven root, or with root motion at the character's own (within reach of it);
    // locked there, before the pose joins the history.
    flow::sample_frame(gen, run->control);
    const flow::RootState shown = in.root_motion ? flow::next_root(gen, 0) : in.root;
    if (in.lock_feet)
      flow::lock_sampled_feet(gen, 0, run->lock, shown);
    else
      flow::reset(run->lock);
    flow::commit_frame(gen);
    // The drive is the simulated root (root_follow.h); without root motion the generator's root is it.
    if (in.root_motion)
      gen.follow[0].simulated = in.root;
    else
      gen.root[0] = in.root;
    flow::place_pose(gen.pose.col(0).data(), shown, out.markers.data());
    out.feet_locked = in.lock_feet;
    out.root_followed = in.root_motion;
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
  auto model = std::make_shared<const flow::FlowModel>(
      flow::make_development_model(variant, seed, flow::default_hyperparameters(variant)));
  return make_model_source(model, std::string(flow::variant_name(variant)) + " (random weights)");
}

std::vector<ModelChoice> bundled_models() {
  std::vector<ModelChoice> out;
  const std::filesystem::path dir = std::filesystem::path(FLOWSTEP_ASSET_DIR) / "models";
  std::vector<std::string> stems;  // the paper's three first (compare mode opens on the first two), then the rest
  for (flow::Variant v : {flow::Variant::STMG, flow::Variant::MG, flow::Variant::SMG}) {
    std::string stem = flow::variant_name(v);
    for (char& c : stem) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const std::filesystem::path path = dir / (stem + ".safetensors");
    if (std::filesystem::exists(path)) out.push_back({flow::variant_name(v), path.string(), v});
    stems.push_back(stem);
  }
  std::vector<std::filesystem::path> others;
  if (std::filesystem::is_directory(dir))
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      const std::filesystem::path& path = entry.path();
      if (path.extension() == ".safetensors" &&
          std::find(stems.begin(), stems.end(), path.stem().string()) == stems.end())
        others.push_back(path);
    }
  std::sort(others.begin(), others.end());
  for (const auto& path : others) out.push_back({path.stem().string(), path.string()});
  return out;
}

DefaultChoices default_choices(const std::vector<ModelChoice>& models) {
  DefaultChoices d;
  const int count = static_cast<int>(models.size());
  for (int s = 0; s < 2; ++s) d.paper[s] = d.robust[s] = s < count ? s : -1;
  const char* robust_stems[2] = {"stmg-robust", "mg-robust"};
  for (int i = 0; i < count; ++i)
    for (int s = 0; s < 2; ++s)
      if (!models[i].path.empty() && std::filesystem::path(models[i].path).stem() == robust_stems[s]) d.robust[s] = i;
  return d;
}

CharacterSource make_source(const ModelChoice& choice) {
  return choice.path.empty() ? make_development_source(choice.variant) : make_model_source(choice.path);
}

}  // namespace app
