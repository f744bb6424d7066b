// generated_walk.h — motion from the shipped models (assets/models), for tests of what leaves the
// studio: 10 s of walking at 1.3 m/s, turning 20 deg/s after 5 s, from the model's own seed poses.
#pragma once
#include "flow/model/generator.h"
#include "flow/model/model_file.h"

#include <cmath>
#include <filesystem>
#include <string>

namespace testgen {

// assets/models/<name>.safetensors, or "" when it is not there.
inline std::string shipped_model(const std::string& name) {
  const std::string path = std::string(FLOWSTEP_SOURCE_DIR) + "/assets/models/" + name + ".safetensors";
  return std::filesystem::exists(path) ? path : "";
}

inline flow::Clip generated_walk(const std::string& model_path, uint64_t seed, float seconds = 10.0f) {
  const flow::FlowModel model = flow::load_model(model_path);
  flow::GeneratorOptions options;
  options.temperature = 0.8f;
  flow::Generator gen = flow::make_generator(model, 1, options);
  flow::start_from_model_seed(gen, 0, seed);
  flow::Clip clip;
  clip.fps = model.fps;
  const int frames = static_cast<int>(seconds * model.fps);
  clip.markers.resize(flow::kPoseDim, frames);
  for (int t = 0; t < frames; ++t) {
    const float turn = t < frames / 2 ? 0.0f : float(20 * M_PI / 180) / model.fps;
    flow::step(gen, Eigen::Vector3f(1.3f / model.fps, 0.0f, turn));
    clip.markers.col(t) = gen.world.col(0);
  }
  return clip;
}

}  // namespace testgen
