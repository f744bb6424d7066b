// model_file.cpp — load, save and randomly initialize models (see model_file.h).
//
// Contents:  metadata · tensors · load · save · random models
#include "flow/model/model_file.h"

#include "flow/core/error.h"
#include "flow/core/version.h"
#include "flow/io/limits.h"
#include "flow/model/model_budget.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

namespace flow {
namespace {

using json = nlohmann::json;

constexpr const char* kFormat = "flowstep-model";
constexpr const char* kFormatVersion = "2";  // written and read

// ---------------------------------------------------------------- metadata
const std::string& metadata_value(const SafeTensors& file, const std::string& where, const std::string& key) {
  const auto it = file.metadata.find(key);
  if (it == file.metadata.end()) throw file_error(where, 0, "metadata has no '" + key + "'");
  return it->second;
}

json parse_metadata_json(const SafeTensors& file, const std::string& where, const std::string& key) {
  try {
    return json::parse(metadata_value(file, where, key));
  } catch (const json::exception& e) {
    throw file_error(where, 0, "metadata '" + key + "' is not valid JSON: " + library_text(e.what()));
  }
}

Hyperparameters read_hyperparameters(const SafeTensors& file, const std::string& where, Variant variant) {
  const json j = parse_metadata_json(file, where, "hyperparameters");
  try {
    return parse_hyperparameters(variant, j);
  } catch (const Error& e) {
    throw file_error(where, 0, e.what());
  }
}

json skeleton_json(const FlowModel& model) {
  json markers = json::array(), parents = json::array(), lengths = json::array();
  for (int j = 0; j < kMarkers; ++j) {
    markers.push_back(std::string(kMarkerNames[j]));
    parents.push_back(kParents[j]);
  }
  for (int b = 0; b < kBones; ++b) lengths.push_back(model.bone_lengths[b]);
  return {{"markers", markers}, {"parents", parents}, {"bone_lengths", lengths}};
}

void parse_skeleton(const SafeTensors& file, const std::string& where, FlowModel& model) {
  const json j = parse_metadata_json(file, where, "skeleton");
  const auto fail = [&](const std::string& what) { return file_error(where, 0, "metadata 'skeleton': " + what); };
  if (!j.is_object()) throw fail("not a JSON object");
  for (const char* key : {"markers", "parents", "bone_lengths"})
    if (!j.contains(key) || !j[key].is_array()) throw fail(std::string("'") + key + "' is missing or not an array");
  if (j["markers"].size() != kMarkers || j["parents"].size() != kMarkers || j["bone_lengths"].size() != kBones)
    throw fail("expected 21 markers, 21 parents and 20 bone lengths");
  for (int m = 0; m < kMarkers; ++m) {
    if (j["markers"][m] != std::string(kMarkerNames[m]) || j["parents"][m] != kParents[m])
      throw fail("marker " + std::to_string(m) + " is not " + std::string(kMarkerNames[m]) + " with parent " +
                 std::to_string(kParents[m]) + " (a different skeleton)");
  }
  model.bone_lengths.resize(kBones);
  for (int b = 0; b < kBones; ++b) {
    const json& v = j["bone_lengths"][b];
    if (!v.is_number() || !(v.get<double>() > 0) || !std::isfinite(v.get<double>()))
      throw fail("bone length " + std::to_string(b) + " is not a positive number");
    model.bone_lengths[b] = v.get<float>();
  }
}

float parse_fps(const SafeTensors& file, const std::string& where) {
  const std::string& text = metadata_value(file, where, "fps");
  try {
    size_t used = 0;
    const float fps = std::stof(text, &used);
    if (used == text.size() && fps >= limits::kMinFps && fps <= limits::kMaxFps) return fps;
  } catch (const std::exception&) {}
  throw file_error(where, 0, "metadata 'fps' = " + quote_input(text) + " is not a frame rate in [1, 1000]");
}

// ---------------------------------------------------------------- tensors
std::string shape_text(const std::vector<int64_t>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

// The float values of a tensor that must exist with exactly this shape and finite values.
std::vector<float> read_tensor(const SafeTensors& file, const std::string& where, const std::string& name,
                               const std::vector<int64_t>& shape) {
  const auto it = file.tensors.find(name);
  if (it == file.tensors.end()) throw file_error(where, 0, "missing tensor '" + name + "'");
  const Tensor& tensor = it->second;
  if (tensor.shape != shape)
    throw file_error(where, 0,
                     "tensor '" + name + "' has shape " + shape_text(tensor.shape) + ", expected " + shape_text(shape));
  if (tensor.dtype != DType::F32 && tensor.dtype != DType::F16 && tensor.dtype != DType::BF16 &&
      tensor.dtype != DType::F64)
    throw file_error(
        where, 0, "tensor '" + name + "' has dtype " + dtype_name(tensor.dtype) + ", expected a floating-point type");
  std::vector<float> values = tensor_to_floats(tensor, where + ": tensor '" + name + "'");
  for (float v : values)
    if (!std::isfinite(v)) throw file_error(where, 0, "tensor '" + name + "' contains NaN or infinity");
  return values;
}

void read_into(const SafeTensors& file, const std::string& where, const std::string& name, std::vector<int64_t> shape,
               float* data) {
  const std::vector<float> values = read_tensor(file, where, name, shape);
  std::copy(values.begin(), values.end(), data);
}

void read_positive(const SafeTensors& file, const std::string& where, const std::string& name, Eigen::VectorXf& v) {
  read_into(file, where, name, {int64_t(v.size())}, v.data());
  if ((v.array() <= 0).any()) throw file_error(where, 0, "tensor '" + name + "' must be positive");
}

// An int8 weight matrix: integers q of the view's shape and a positive row scale beside them
// ('<name>.scale', float32 [rows]) that lands in the layer; the values are q * scale of the row.
std::vector<float> read_int8_tensor(const SafeTensors& file, const std::string& where, const ParameterView& p,
                                    std::set<std::string>& expected) {
  const Tensor& tensor = file.tensors.at(p.name);
  if (!p.scale) throw file_error(where, 0, "tensor '" + p.name + "' is I8, but only LSTM weight matrices may be int8");
  if (*p.format != WeightFormat::I8)
    throw file_error(where, 0,
                     "tensor '" + p.name +
                         "' is I8 but its layer's other weight matrix is not "
                         "(a layer is int8 as a whole)");
  if (tensor.shape != p.shape)
    throw file_error(
        where, 0,
        "tensor '" + p.name + "' has shape " + shape_text(tensor.shape) + ", expected " + shape_text(p.shape));
  const std::string scale_name = p.name + ".scale";
  const int64_t rows = p.shape[0], per_row = p.size() / rows;
  read_into(file, where, scale_name, {rows}, p.scale);
  for (int64_t r = 0; r < rows; ++r)
    if (!(p.scale[r] > 0)) throw file_error(where, 0, "tensor '" + scale_name + "' must be positive");
  expected.insert(scale_name);
  std::vector<float> values = tensor_to_floats(tensor, where + ": tensor '" + p.name + "'");
  for (size_t i = 0; i < values.size(); ++i) values[i] *= p.scale[int64_t(i) / per_row];
  return values;
}

}  // namespace

// ---------------------------------------------------------------- load
FlowModel model_from_safetensors(const SafeTensors& file, const std::string& where) {
  if (metadata_value(file, where, "format") != kFormat)
    throw file_error(
        where, 0,
        "not a flowstep model (metadata 'format' is " + quote_input(metadata_value(file, where, "format")) + ")");
  const std::string& version = metadata_value(file, where, "format_version");
  if (version == "1")  // its hyperparameters implied the history encoder by the variant
    throw file_error(where, 0,
                     std::string("format_version 1 was last read by flowstep ") + kLastVersionWithRemovedFeatures +
                         "; this build reads 2");
  if (version != kFormatVersion)
    throw file_error(where, 0, "unsupported format_version '" + version + "' (this build reads 2)");
  const std::string& variant_text = metadata_value(file, where, "variant");
  const std::optional<Variant> variant = parse_variant(variant_text);
  if (!variant)
    throw file_error(where, 0, "unknown variant " + quote_input(variant_text) + " (expected MG, SMG or STMG)");

  FlowModel model;
  const Hyperparameters hyper = read_hyperparameters(file, where, *variant);
  check_model_budget(file, where, *variant, hyper);  // before make_flow_model sizes anything
  try {
    model = make_flow_model(*variant, hyper);
  } catch (const Error& e) {
    throw file_error(where, 0, e.what());
  }

  // A layer keeps the format its weight matrices share in the file (flow_model.h set_weight_format):
  // F16 when all are F16, int8 when all are I8, else F32 with the stored values.
  std::set<std::string> expected;
  const Parameters parameters = list_parameters(model);
  std::map<WeightFormat*, std::set<DType>> stored;
  for (const ParameterView& p : parameters) {
    const auto it = file.tensors.find(p.name);
    if (p.format && it != file.tensors.end()) stored[p.format].insert(it->second.dtype);
  }
  for (const auto& [format, dtypes] : stored)
    *format = dtypes == std::set{DType::F16}  ? WeightFormat::F16
              : dtypes == std::set{DType::I8} ? WeightFormat::I8
                                              : WeightFormat::F32;
  for (const ParameterView& p : parameters) {
    const auto it = file.tensors.find(p.name);
    const bool int8 = it != file.tensors.end() && it->second.dtype == DType::I8;
    const std::vector<float> values =
        int8 ? read_int8_tensor(file, where, p, expected) : read_tensor(file, where, p.name, p.shape);
    for_each_element(p, [&](int64_t i, int64_t offset) { p.data[offset] = values[size_t(i)]; });
    expected.insert(p.name);
  }

  read_into(file, where, "norm.pose_mean", {kPoseDim}, model.norm.pose_mean.data());
  read_into(file, where, "norm.control_mean", {kControlDim}, model.norm.control_mean.data());
  read_positive(file, where, "norm.pose_std", model.norm.pose_std);
  read_positive(file, where, "norm.control_std", model.norm.control_std);
  const auto seed = file.tensors.find("seed.poses");
  const int64_t frames = seed != file.tensors.end() && seed->second.shape.size() == 2 ? seed->second.shape[0] : 0;
  if (frames < model.history())
    throw file_error(where, 0,
                     "tensor 'seed.poses' must be [S, 63] with S >= history (" + std::to_string(model.history()) + ")");
  model.seed_poses.resize(kPoseDim, frames);  // column-major 63 x S is C-order [S, 63]
  model.seed_controls.resize(kControlDim, frames);
  read_into(file, where, "seed.poses", {frames, kPoseDim}, model.seed_poses.data());
  read_into(file, where, "seed.controls", {frames, kControlDim}, model.seed_controls.data());
  expected.insert(
      {"norm.pose_mean", "norm.pose_std", "norm.control_mean", "norm.control_std", "seed.poses", "seed.controls"});
  for (const auto& entry : file.tensors)
    if (!expected.count(entry.first))
      throw file_error(where, 0,
                       "unexpected tensor " + quote_input(entry.first) + " (not part of a " +
                           variant_name(model.variant) + " model with these hyperparameters)");

  model.fps = parse_fps(file, where);
  parse_skeleton(file, where, model);
  const auto training = file.metadata.find("training");
  if (training != file.metadata.end()) model.training = training->second;
  const auto license = file.metadata.find("license");
  if (license != file.metadata.end()) model.license = license->second;

  try {
    prepare(model);
  } catch (const Error& e) {
    throw file_error(where, 0, e.what());
  }
  return model;
}

FlowModel load_model(const std::string& path) { return model_from_safetensors(read_safetensors(path), path); }

// ---------------------------------------------------------------- save
SafeTensors model_to_safetensors(const FlowModel& model) {
  SafeTensors file;
  file.metadata = {{"format", kFormat},
                   {"format_version", kFormatVersion},
                   {"variant", variant_name(model.variant)},
                   {"hyperparameters", hyperparameters_json(model.variant, model.hyper).dump()},
                   {"fps", json(model.fps).dump()},
                   {"skeleton", skeleton_json(model).dump()},
                   {"training", model.training},
                   {"license", model.license}};
  // The views are only read here.
  for (const ParameterView& p : list_parameters(const_cast<FlowModel&>(model))) {
    std::vector<float> values(size_t(p.size()));
    for_each_element(p, [&](int64_t i, int64_t offset) { values[size_t(i)] = p.data[offset]; });
    const WeightFormat format = p.format ? *p.format : WeightFormat::F32;
    if (format == WeightFormat::I8) {  // the integers, and their row scales beside them
      const int64_t rows = p.shape[0], per_row = p.size() / rows;
      for (size_t i = 0; i < values.size(); ++i) values[i] = int8_level(values[i], p.scale[int64_t(i) / per_row]);
      file.tensors[p.name + ".scale"] = tensor_from_floats({rows}, p.scale, DType::F32);
    }
    const DType dtype = format == WeightFormat::I8 ? DType::I8 : format == WeightFormat::F16 ? DType::F16 : DType::F32;
    file.tensors[p.name] = tensor_from_floats(p.shape, values.data(), dtype);
  }
  const auto add = [&](const std::string& name, std::vector<int64_t> shape, const float* data) {
    file.tensors[name] = tensor_from_floats(std::move(shape), data, DType::F32);  // small; keep exact
  };
  add("norm.pose_mean", {kPoseDim}, model.norm.pose_mean.data());
  add("norm.pose_std", {kPoseDim}, model.norm.pose_std.data());
  add("norm.control_mean", {kControlDim}, model.norm.control_mean.data());
  add("norm.control_std", {kControlDim}, model.norm.control_std.data());
  add("seed.poses", {model.seed_poses.cols(), kPoseDim}, model.seed_poses.data());
  add("seed.controls", {model.seed_controls.cols(), kControlDim}, model.seed_controls.data());
  return file;
}

void save_model(const std::string& path, const FlowModel& model) {
  if (model.seed_poses.cols() < model.history() || model.seed_controls.cols() != model.seed_poses.cols())
    throw file_error(path, 0, "the model has no seed of at least T_h poses and controls to save");
  write_safetensors(path, model_to_safetensors(model));
}

// ---------------------------------------------------------------- random models
namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The standard deviation of a random weight: like torch's default initializations, scaled down where
// a step must stay near-identity so that random models are well-conditioned in both directions.
float random_scale(const ParameterView& p, const FlowModel& model) {
  const std::string& n = p.name;
  if (ends_with(n, "actnorm.bias") || ends_with(n, "actnorm.logs") || ends_with(n, "log_s")) return 0.1f;
  if (ends_with(n, "invconv.L") || ends_with(n, "invconv.U")) return 0.3f / std::sqrt(float(model.channels));
  if (n.find(".lstm.") != std::string::npos) return 1.0f / std::sqrt(float(model.hyper.hidden));
  if (ends_with(n, "cond.out.weight")) return 0.5f / std::sqrt(float(model.hyper.hidden));
  if (ends_with(n, "predictor.out.weight")) return 0.2f / std::sqrt(float(p.shape[1]));  // near the identity
  if (ends_with(n, "bias")) return 0.1f;
  if (ends_with(n, "importance")) return 0.1f;  // around 1, added below
  // Convolutions and projections: 1/sqrt(fan in); fan in = the product of all but the first axis.
  int64_t fan_in = 1;
  for (size_t a = 1; a < p.shape.size(); ++a) fan_in *= p.shape[a];
  if (p.shape.size() == 3 && ends_with(n, "gcn.weight")) fan_in = p.shape[0] * p.shape[2];  // [P, out, in]
  return 1.0f / std::sqrt(float(fan_in));
}

}  // namespace

FlowModel make_random_model(Variant variant, const Hyperparameters& hyper, uint64_t seed) {
  FlowModel model = make_flow_model(variant, hyper);
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);

  for (const ParameterView& p : list_parameters(model)) {
    if (ends_with(p.name, "invconv.P")) {  // a random permutation: P(perm[c], c) = 1
      std::vector<int> perm(size_t(p.shape[0]));
      for (size_t c = 0; c < perm.size(); ++c) perm[c] = int(c);
      std::shuffle(perm.begin(), perm.end(), rng);
      for_each_element(p, [&](int64_t i, int64_t offset) {
        p.data[offset] = perm[size_t(i % p.shape[1])] == i / p.shape[1] ? 1.0f : 0.0f;
      });
    } else if (ends_with(p.name, "sign_s")) {
      for_each_element(p, [&](int64_t, int64_t offset) { p.data[offset] = rng() % 2 ? 1.0f : -1.0f; });
    } else {
      const float scale = random_scale(p, model), offset0 = ends_with(p.name, "importance") ? 1.0f : 0.0f;
      for_each_element(p, [&](int64_t, int64_t offset) { p.data[offset] = offset0 + scale * normal(rng); });
    }
  }

  const auto randomize = [&](Eigen::Ref<Eigen::MatrixXf> m, float mean, float scale) {
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = mean + scale * normal(rng);
  };
  std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
  const auto positive = [&](Eigen::VectorXf& v, float lo, float hi) {
    for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = lo + (hi - lo) * uniform(rng);
  };
  randomize(model.norm.pose_mean, 0.0f, 0.3f);
  randomize(model.norm.control_mean, 0.0f, 0.01f);
  positive(model.norm.pose_std, 0.05f, 0.25f);
  positive(model.norm.control_std, 0.01f, 0.03f);
  positive(model.bone_lengths, 0.1f, 0.4f);
  const int frames = hyper.history + 20;  // raw poses: mean + std * N(0, 1)
  model.seed_poses.resize(kPoseDim, frames);
  model.seed_controls.resize(kControlDim, frames);
  randomize(model.seed_poses, 0.0f, 1.0f);
  model.seed_poses =
      (model.seed_poses.array().colwise() * model.norm.pose_std.array()).colwise() + model.norm.pose_mean.array();
  randomize(model.seed_controls, 0.0f, 0.02f);
  model.training = R"({"data": "none: random weights", "train_steps": 0})";
  model.license = "CC0-1.0 (random weights)";
  prepare(model);
  return model;
}

}  // namespace flow
