// viewer_model.h — characters animated by a flow model: the streaming generator (flow/model/generator.h)
// behind the viewer's CharacterSource, and the models the viewer opens.
//
// A model source runs one sequence (B = 1). Each tick it takes the driven control, the mask and the
// temperature; the pose it generates (body frame) is placed at the driven root, which is exactly
// the root the generator integrates from the same controls, so the desired trajectory and the
// model's body can be compared on the ground. A diverged generator reports `diverged` and holds.
//
// Without a trained file, development models (flow/model/development_model.h) have random weights
// on a body-shaped normalization (the synthetic walker's mean pose, a small deviation): they glide
// the mean pose along the root with a tremor, and are always labelled "random weights".
#pragma once
#include "app/viewer/viewer_character.h"
#include "flow/model/flow_model.h"

#include <memory>
#include <string>
#include <vector>

namespace app {

CharacterSource make_model_source(std::shared_ptr<const flow::FlowModel> model, std::string name);
CharacterSource make_model_source(const std::string& path);  // load_model; throws flow::Error

// flow::make_development_model at the shipped sizes (default_hyperparameters).
CharacterSource make_development_source(flow::Variant variant);  // named "<variant> (random weights)"

// A model the viewer can put in a slot: the bundled ones and any given on the command line.
struct ModelChoice {
  std::string name;  // "STMG", "MG", "SMG" or the file name
  std::string path;  // "" for a development model
  flow::Variant variant = flow::Variant::STMG;
};

// assets/models/{stmg,mg,smg}.safetensors that exist, in that order, then every other model file there by
// name (stmg-robust, stmg-shared, ...), named by its file.
std::vector<ModelChoice> bundled_models();

// The model each of the two slots opens on, by view: `paper` for compare mode (the paper's STMG
// against MG, the comparison it makes: the list's first two), `robust` for one driven character and
// Reconstruct (the files named stmg-robust and mg-robust where the list has them, else as `paper`).
struct DefaultChoices {
  int paper[2] = {-1, -1};
  int robust[2] = {-1, -1};
};
DefaultChoices default_choices(const std::vector<ModelChoice>& models);

CharacterSource make_source(const ModelChoice& choice);  // throws flow::Error

}  // namespace app
