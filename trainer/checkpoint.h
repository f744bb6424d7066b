// checkpoint.h — the trainer's checkpoint: weights, optimizer state, and everything export needs
// (normalization, seed clip, bone lengths, data source, progress) so that export never needs the
// dataset cache. A libtorch archive, written atomically.
#pragma once
#include "trainer/flow.h"

#include <nlohmann/json.hpp>

#include <map>
#include <string>

namespace flow::train {

struct Checkpoint {
  // {"variant", "hyperparameters", "step", "elapsed_s", "train_nll", "val_nll", "val_planted_cm", "frames_per_s",
  //  "fps", "cache", "data" (the cache's meta_json), "seed_clip", "options", "command"}
  nlohmann::json info;
  // "norm.pose_mean", "norm.pose_std", "norm.control_mean", "norm.control_std",
  // "seed.poses", "seed.controls" (model-file names) and "bone_lengths".
  std::map<std::string, torch::Tensor> tensors;
};

void save_checkpoint(const std::string& path, FlowNetImpl& model, torch::optim::Optimizer* optimizer,
                     const Checkpoint& checkpoint);

// Each throws flow::Error naming the file when it is missing, not a checkpoint, or does not match.
Checkpoint read_checkpoint(const std::string& path);
FlowConfig checkpoint_config(const Checkpoint& checkpoint);
void load_weights(const std::string& path, FlowNetImpl& model);
void load_optimizer(const std::string& path, torch::optim::Optimizer& optimizer);

}  // namespace flow::train
