#include "trainer/export.h"

#include "flow/core/error.h"
#include "flow/model/model_file.h"
#include "flow/motion/skeleton.h"

#include <sstream>

namespace flow::train {
namespace {

Tensor to_file_tensor(const torch::Tensor& t) {
  auto values = t.detach().to(torch::kCPU, torch::kFloat32).contiguous();
  return tensor_from_floats(values.sizes().vec(), values.data_ptr<float>());
}

nlohmann::json skeleton_json(const torch::Tensor& bone_lengths) {
  nlohmann::json names = nlohmann::json::array(), parents = nlohmann::json::array(), bones = nlohmann::json::array();
  for (int j = 0; j < kMarkers; ++j) {
    names.push_back(std::string(kMarkerNames[j]));
    parents.push_back(kParents[j]);
  }
  auto lengths = bone_lengths.to(torch::kFloat64).contiguous();
  for (int b = 0; b < kBones; ++b) bones.push_back(lengths[b].item<double>());
  return {{"markers", names}, {"parents", parents}, {"bone_lengths", bones}};
}

std::string number_string(double v) {
  std::ostringstream out;
  out << v;  // "20", not "20.000000"
  return out.str();
}

}  // namespace

SafeTensors model_file(FlowNetImpl& model, const Checkpoint& c, const std::string& export_command) {
  SafeTensors file;
  for (const auto& p : model.named_parameters()) file.tensors[p.key()] = to_file_tensor(p.value());
  for (const auto& b : model.named_buffers()) {
    // The graph partition is a fixed function of the skeleton (flow/motion/graph.h), not a weight.
    if (b.key().size() >= 9 && b.key().compare(b.key().size() - 9, 9, "adjacency") == 0) continue;
    file.tensors[b.key()] = to_file_tensor(b.value());
  }
  for (const auto& [name, tensor] : c.tensors)
    if (name != "bone_lengths") file.tensors[name] = to_file_tensor(tensor);

  const nlohmann::json& info = c.info;
  const nlohmann::json data = info.value("data", nlohmann::json::object());
  const std::string license = data.contains("license") && data["license"].is_string()
                                  ? data["license"].get<std::string>()
                                  : "CC BY-NC 4.0 (Bandai Namco Research Motiondataset-2)";
  nlohmann::json training = {{"data_source", data.value("data_dir", std::string("unknown"))},
                             {"dataset", "Bandai-Namco-Research-Motiondataset-2"},
                             {"license", license},
                             {"train_steps", info.value("step", int64_t{0})},
                             {"final_nll", info.value("train_nll", nlohmann::json())},
                             {"validation_nll", info.value("val_nll", nlohmann::json())},
                             {"validation_planted_cm", info.value("val_planted_cm", nlohmann::json())},
                             {"wall_time_s", info.value("elapsed_s", 0.0)},
                             {"frames_per_s", info.value("frames_per_s", 0.0)},
                             {"seed_clip", info.value("seed_clip", std::string())},
                             {"options", info.value("options", nlohmann::json::object())},
                             {"command", info.value("command", std::string())}};
  if (info.contains("init")) training["init"] = info["init"];  // trained further from an earlier model
  if (info.contains("control_range")) training["control_range"] = info["control_range"];  // control_range.h
  if (data.contains("citation")) training["citation"] = data["citation"];
  if (data.contains("split_file")) training["split_file"] = data["split_file"];
  if (!export_command.empty()) training["export_command"] = export_command;

  file.metadata = {{"format", "flowstep-model"},
                   {"format_version", "2"},
                   {"variant", info.at("variant").get<std::string>()},
                   {"hyperparameters", info.at("hyperparameters").dump()},
                   {"fps", number_string(info.value("fps", 20.0))},
                   {"skeleton", skeleton_json(c.tensors.at("bone_lengths")).dump()},
                   {"training", training.dump()},
                   {"license", license}};
  return file;
}

void export_model(const std::string& checkpoint_path, const std::string& output_path, WeightFormat weights,
                  const std::string& export_command) {
  const Checkpoint c = read_checkpoint(checkpoint_path);
  FlowNet model(checkpoint_config(c));
  load_weights(checkpoint_path, *model);
  SafeTensors file = model_file(*model, c, export_command);
  if (weights != WeightFormat::F32) {  // through the engine's own model: it decides which layers narrow
    FlowModel engine = model_from_safetensors(file, checkpoint_path);
    set_weight_format(engine, weights);
    file = model_to_safetensors(engine);
  }
  write_safetensors(output_path, file);
}

}  // namespace flow::train
