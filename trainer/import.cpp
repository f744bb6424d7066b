#include "trainer/import.h"

#include "flow/core/error.h"
#include "flow/model/model_file.h"

namespace flow::train {
namespace {

std::string shape_text(const std::vector<int64_t>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

torch::Tensor to_torch(const Tensor& t, const std::string& where, const std::string& name) {
  std::vector<float> values = tensor_to_floats(t, where + ": tensor '" + name + "'");
  return torch::from_blob(values.data(), t.shape, torch::kFloat32).clone();
}

// Overwrites `target` (a parameter or buffer of the net) with the file's tensor of that name.
void copy_tensor(const SafeTensors& file, const std::string& where, const std::string& name, torch::Tensor& target) {
  const auto it = file.tensors.find(name);
  if (it == file.tensors.end()) throw file_error(where, 0, "missing tensor '" + name + "'");
  if (it->second.shape != target.sizes().vec())
    throw file_error(where, 0,
                     "tensor '" + name + "' has shape " + shape_text(it->second.shape) + ", expected " +
                         shape_text(target.sizes().vec()));
  target.copy_(to_torch(it->second, where, name));
}

// The checkpoint's info from the file's metadata: the keys export.cpp reads, mapped back from the
// `training` record (absent or unparsable records leave the defaults export falls back to).
nlohmann::json checkpoint_info(const FlowModel& engine) {
  nlohmann::json info = {{"variant", variant_name(engine.variant)},
                         {"hyperparameters", hyperparameters_json(engine.variant, engine.hyper)},
                         {"fps", engine.fps}};
  const nlohmann::json training = nlohmann::json::parse(engine.training, nullptr, false);
  if (!training.is_object()) return info;
  const std::pair<const char*, const char*> renamed[] = {{"steps", "step"},  // files before 0.9.0
                                                         {"train_steps", "step"},
                                                         {"final_nll", "train_nll"},
                                                         {"validation_nll", "val_nll"},
                                                         {"validation_planted_cm", "val_planted_cm"},
                                                         {"wall_time_s", "elapsed_s"},
                                                         {"frames_per_s", "frames_per_s"},
                                                         {"seed_clip", "seed_clip"},
                                                         {"options", "options"},
                                                         {"command", "command"}};
  for (const auto& [from, to] : renamed)
    if (training.contains(from)) info[to] = training[from];
  nlohmann::json data = nlohmann::json::object();
  if (training.contains("data_source")) data["data_dir"] = training["data_source"];
  if (!engine.license.empty()) data["license"] = engine.license;
  for (const char* key : {"citation", "split_file"})
    if (training.contains(key)) data[key] = training[key];
  info["data"] = data;
  return info;
}

}  // namespace

ImportedModel import_model(const SafeTensors& narrow_file, const std::string& where) {
  FlowModel engine = model_from_safetensors(narrow_file, where);
  // float16 and int8 matrices (q times the row scale beside them) as the engine widens them: the
  // net gets the float32 values the engine's batches multiply.
  set_weight_format(engine, WeightFormat::F32);
  const SafeTensors file = model_to_safetensors(engine);
  ImportedModel imported;
  try {
    imported.net = FlowNet(FlowConfig{engine.variant, engine.hyper});
  } catch (const Error& e) {
    throw file_error(where, 0, e.what());
  }
  torch::NoGradGuard no_grad;
  for (auto& p : imported.net->named_parameters()) copy_tensor(file, where, p.key(), p.value());
  for (auto& b : imported.net->named_buffers()) {
    // The graph partition is a fixed function of the skeleton, rebuilt by the net, not in the file.
    if (b.key().size() >= 9 && b.key().compare(b.key().size() - 9, 9, "adjacency") == 0) continue;
    copy_tensor(file, where, b.key(), b.value());
  }

  Checkpoint& c = imported.checkpoint;
  c.info = checkpoint_info(engine);
  for (const char* name :
       {"norm.pose_mean", "norm.pose_std", "norm.control_mean", "norm.control_std", "seed.poses", "seed.controls"})
    c.tensors[name] = to_torch(file.tensors.at(name), where, name);
  imported.net->set_normalization({c.tensors.at("norm.pose_mean"), c.tensors.at("norm.pose_std"),
                                   c.tensors.at("norm.control_mean"), c.tensors.at("norm.control_std")});
  c.tensors["bone_lengths"] =
      torch::from_blob(const_cast<float*>(engine.bone_lengths.data()), {engine.bone_lengths.size()}, torch::kFloat32)
          .clone();
  return imported;
}

ImportedModel import_model(const std::string& path) { return import_model(read_safetensors(path), path); }

FlowNet add_predictor(const FlowNet& net, int width) {
  FlowConfig config = net->config;
  if (config.hyper.predictor > 0) throw Error("the model already has a pose predictor");
  config.hyper.predictor = width;
  FlowNet out(config);
  torch::NoGradGuard no_grad;
  auto params = net->named_parameters(), buffers = net->named_buffers();
  for (auto& p : out->named_parameters())
    if (params.contains(p.key())) p.value().copy_(params[p.key()]);  // all but predictor.*
  for (auto& b : out->named_buffers()) b.value().copy_(buffers[b.key()]);
  out->set_normalization(net->norm);
  return out;
}

}  // namespace flow::train
