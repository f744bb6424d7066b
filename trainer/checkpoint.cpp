#include "trainer/checkpoint.h"

#include "flow/core/error.h"
#include "flow/io/atomic_write.h"

namespace flow::train {
namespace {

torch::serialize::InputArchive open_archive(const std::string& path) {
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const c10::Error& e) {
    throw file_error(path, 0, "not a flowstep-train checkpoint (" + std::string(e.what_without_backtrace()) + ")");
  }
  return archive;
}

torch::serialize::InputArchive sub_archive(const std::string& path, torch::serialize::InputArchive& archive,
                                           const std::string& key) {
  torch::serialize::InputArchive sub;
  if (!archive.try_read(key, sub)) throw file_error(path, 0, "checkpoint has no '" + key + "' section");
  return sub;
}

}  // namespace

void save_checkpoint(const std::string& path, FlowNetImpl& model, torch::optim::Optimizer* optimizer,
                     const Checkpoint& checkpoint) {
  torch::serialize::OutputArchive archive, weights, optim, extras;
  model.save(weights);
  archive.write("model", weights);
  if (optimizer) {
    optimizer->save(optim);
    archive.write("optimizer", optim);
  }
  for (const auto& [name, tensor] : checkpoint.tensors) extras.write(name, tensor.detach().cpu());
  archive.write("tensors", extras);
  archive.write("info", c10::IValue(checkpoint.info.dump()));
  const std::string tmp = temporary_path_for(path);
  try {
    archive.save_to(tmp);
  } catch (const c10::Error& e) {
    discard_temporary(tmp);
    throw file_error(path, 0, "cannot write checkpoint (" + std::string(e.what_without_backtrace()) + ")");
  }
  commit_temporary(tmp, path);
}

Checkpoint read_checkpoint(const std::string& path) {
  auto archive = open_archive(path);
  Checkpoint c;
  c10::IValue info;
  if (!archive.try_read("info", info) || !info.isString()) throw file_error(path, 0, "checkpoint has no info");
  try {
    c.info = nlohmann::json::parse(info.toStringRef());
  } catch (const nlohmann::json::exception& e) {
    throw file_error(path, 0, std::string("checkpoint info: ") + e.what());
  }
  auto extras = sub_archive(path, archive, "tensors");
  for (const char* name : {"norm.pose_mean", "norm.pose_std", "norm.control_mean", "norm.control_std", "seed.poses",
                           "seed.controls", "bone_lengths"}) {
    torch::Tensor t;
    if (!extras.try_read(name, t)) throw file_error(path, 0, std::string("checkpoint lacks tensor '") + name + "'");
    c.tensors[name] = t;
  }
  return c;
}

FlowConfig checkpoint_config(const Checkpoint& c) {
  try {
    return config_from_json(variant_from_name(c.info.at("variant").get<std::string>()), c.info.at("hyperparameters"));
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("checkpoint info: ") + e.what());
  }
}

void load_weights(const std::string& path, FlowNetImpl& model) {
  auto archive = open_archive(path);
  auto weights = sub_archive(path, archive, "model");
  try {
    model.load(weights);
  } catch (const c10::Error& e) {
    throw file_error(path, 0, "weights do not match the model (" + std::string(e.what_without_backtrace()) + ")");
  }
}

void load_optimizer(const std::string& path, torch::optim::Optimizer& optimizer) {
  auto archive = open_archive(path);
  auto state = sub_archive(path, archive, "optimizer");
  try {
    optimizer.load(state);
  } catch (const c10::Error& e) {
    throw file_error(path, 0, "optimizer state does not match (" + std::string(e.what_without_backtrace()) + ")");
  }
}

}  // namespace flow::train
