// cmd_convert.cpp — `flowstep convert MODEL --weights f32|f16|int8 -o OUT`: a model file with its
// LSTM and output matrices in another format (flow_model.h set_weight_format), without libtorch.
// Narrowing rounds the weights (int8: per-row scales); widening keeps the stored values exactly.
// The output's `training` record gains a "converted" entry naming the source and the format.
#include "app/commands.h"
#include "flow/core/error.h"
#include "flow/io/output_path.h"
#include "flow/model/model_file.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>

namespace app {
namespace {

struct ConvertOptions {
  std::string model, output, weights = "int8";
};

void run_convert(const ConvertOptions& o) {
  const std::optional<flow::WeightFormat> format = flow::parse_weight_format(o.weights);
  if (!format) throw flow::Error("--weights must be f32, f16 or int8, not '" + o.weights + "'");
  flow::check_output(o.output, {{".safetensors"}, {o.model}, false, "-o"});
  flow::FlowModel model = flow::load_model(o.model);
  const flow::WeightFormat from = flow::weight_format(model);
  flow::set_weight_format(model, *format);

  nlohmann::json training = nlohmann::json::parse(model.training, nullptr, false);
  if (!training.is_object()) training = nlohmann::json::object();
  training["converted"] = {{"from", std::filesystem::path(o.model).filename().string()},
                           {"from_weights", flow::weight_format_name(from)},
                           {"weights", flow::weight_format_name(*format)}};
  model.training = training.dump();
  flow::save_model(o.output, model);
  std::printf("wrote %s (%s weights, %.2f MB read per generated frame)\n", o.output.c_str(),
              flow::weight_format_name(*format), double(flow::frame_weight_bytes(model)) / 1e6);
}

}  // namespace

void add_convert_command(CLI::App& root) {
  auto o = std::make_shared<ConvertOptions>();
  CLI::App* cmd = root.add_subcommand("convert", "Write a model with its LSTM and output weights as f32, f16 or int8");
  cmd->add_option("model", o->model, "Model (.safetensors)")->required();
  cmd->add_option("-o,--output", o->output, "Model file to write")->required();
  cmd->add_option("--weights", o->weights,
                  "f32; f16 (half the bytes per frame); int8 (LSTM int8 with row scales, output f16)")
      ->capture_default_str();
  cmd->callback([o] { run_convert(*o); });
}

}  // namespace app
