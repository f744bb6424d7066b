// contract.cpp — the model contract (see contract.h).
#include "flow/model/contract.h"

#include "flow/core/error.h"
#include "flow/core/version.h"
#include "flow/motion/skeleton.h"

#include <nlohmann/json.hpp>

#include <string>

namespace flow {

// ---------------------------------------------------------------- variants
const char* variant_name(Variant variant) {
  switch (variant) {
    case Variant::MG:
      return "MG";
    case Variant::SMG:
      return "SMG";
    case Variant::STMG:
      return "STMG";
  }
  return "?";
}

std::optional<Variant> parse_variant(std::string_view name) {
  for (Variant v : {Variant::MG, Variant::SMG, Variant::STMG})
    if (name == variant_name(v)) return v;
  return std::nullopt;
}

const char* encoder_name(HistoryEncoder encoder) {
  switch (encoder) {
    case HistoryEncoder::Raw:
      return "raw";
    case HistoryEncoder::PerStep:
      return "per_step";
    case HistoryEncoder::Shared:
      return "shared";
  }
  return "?";
}

// ---------------------------------------------------------------- hyperparameters
Hyperparameters default_hyperparameters(Variant variant) {
  Hyperparameters hyper;
  if (variant == Variant::MG) hyper.encoder = HistoryEncoder::Raw;
  return hyper;
}

HistoryEncoder history_encoder(Variant variant, const Hyperparameters& hyper) {
  return variant == Variant::MG ? HistoryEncoder::Raw : hyper.encoder;
}

namespace {

// Which block a hyperparameter sizes: only the blocks a model has are range-checked.
enum class Sizes { Flow, PoseGraph, HistoryGraph };
struct Range {
  const char* key;
  int Hyperparameters::*field;
  int lo, hi;
  Sizes sizes;
};
// One table of limits. The engine's ST-GCN slide bookkeeping covers up to 16 blocks and 256 frames.
constexpr Range kRanges[] = {{"K", &Hyperparameters::flow_steps, 1, 64, Sizes::Flow},
                             {"hidden", &Hyperparameters::hidden, 1, 4096, Sizes::Flow},
                             {"history", &Hyperparameters::history, 1, 256, Sizes::Flow},
                             {"sgcn_layers", &Hyperparameters::sgcn_layers, 1, 16, Sizes::PoseGraph},
                             {"sgcn_channels", &Hyperparameters::sgcn_channels, 1, 512, Sizes::PoseGraph},
                             {"stgcn_layers", &Hyperparameters::stgcn_layers, 1, 16, Sizes::HistoryGraph},
                             {"stgcn_channels", &Hyperparameters::stgcn_channels, 1, 512, Sizes::HistoryGraph}};

}  // namespace

void validate(Variant variant, const Hyperparameters& hyper) {
  const bool allowed = variant == Variant::MG    ? true
                       : variant == Variant::SMG ? hyper.encoder != HistoryEncoder::PerStep
                                                 : hyper.encoder != HistoryEncoder::Raw;
  if (!allowed)
    throw Error(std::string("hyperparameter encoder = ") + encoder_name(hyper.encoder) + " is not one " +
                variant_name(variant) + " has (SMG: shared or raw; STMG: shared or per_step)");
  for (const Range& r : kRanges) {
    if (r.sizes == Sizes::PoseGraph && !has_pose_sgcn(variant)) continue;
    if (r.sizes == Sizes::HistoryGraph && history_encoder(variant, hyper) == HistoryEncoder::Raw) continue;
    const int value = hyper.*r.field;
    if (value < r.lo || value > r.hi)
      throw Error(std::string("hyperparameter ") + r.key + " = " + std::to_string(value) + " is outside [" +
                  std::to_string(r.lo) + ", " + std::to_string(r.hi) + "]");
  }
  if (hyper.predictor < 0 || hyper.predictor > 4096)
    throw Error("hyperparameter predictor = " + std::to_string(hyper.predictor) + " is outside [0, 4096]");
}

// ---------------------------------------------------------------- blocks and layout
bool has_pose_sgcn(Variant variant) { return variant != Variant::MG; }
int temporal_kernel(Variant variant) { return variant == Variant::STMG ? 3 : 1; }
int graph_nodes(Variant variant) { return variant == Variant::MG ? 1 : kMarkers; }
int node_channels(Variant variant) { return variant == Variant::MG ? kPoseDim : 3; }
int coupling_c1(int channels, int step) { return step % 2 == 0 ? channels / 2 : channels - channels / 2; }

InputLayout input_layout(Variant variant, const Hyperparameters& hyper, int step) {
  InputLayout layout;
  layout.pass_through = has_pose_sgcn(variant) ? kMarkers * hyper.sgcn_channels
                                               : graph_nodes(variant) * coupling_c1(node_channels(variant), step);
  layout.history = history_encoder(variant, hyper) == HistoryEncoder::Raw ? kPoseDim * hyper.history
                                                                          : kMarkers * hyper.stgcn_channels;
  layout.controls = kControlDim * (hyper.history + 1);
  return layout;
}

int predictor_inputs(int history) { return kPoseDim * history + kControlDim * (history + 1) + kPoseDim; }

// ---------------------------------------------------------------- JSON
nlohmann::json hyperparameters_json(Variant variant, const Hyperparameters& h) {
  nlohmann::json j = {{"K", h.flow_steps},
                      {"hidden", h.hidden},
                      {"history", h.history},
                      {"sgcn_layers", h.sgcn_layers},
                      {"sgcn_channels", h.sgcn_channels},
                      {"stgcn_layers", h.stgcn_layers},
                      {"stgcn_channels", h.stgcn_channels},
                      {"encoder", encoder_name(history_encoder(variant, h))}};
  if (h.predictor > 0) j["predictor"] = h.predictor;  // files without one read as they were written
  return j;
}

Hyperparameters parse_hyperparameters(Variant variant, const nlohmann::json& j) {
  const auto fail = [](const std::string& what) { return Error("hyperparameters: " + what); };
  if (!j.is_object()) throw fail("not a JSON object");
  Hyperparameters hyper;
  for (const Range& r : kRanges) {  // all seven always present; validate() checks those the model uses
    if (!j.contains(r.key) || !j[r.key].is_number_integer())
      throw fail(std::string("'") + r.key + "' is missing or not an integer");
    const int64_t v = j[r.key].get<int64_t>();
    if (v < 0 || v > 1000000) throw fail(std::string("'") + r.key + "' = " + std::to_string(v) + " is out of range");
    hyper.*r.field = int(v);
  }
  std::optional<HistoryEncoder> encoder;
  for (HistoryEncoder c : {HistoryEncoder::Raw, HistoryEncoder::PerStep, HistoryEncoder::Shared})
    if (j.contains("encoder") && j["encoder"] == encoder_name(c)) encoder = c;
  if (!encoder) throw fail("'encoder' is missing or not one of \"raw\", \"per_step\", \"shared\"");
  hyper.encoder = *encoder;
  hyper.encoder = history_encoder(variant, hyper);
  if (j.contains("shift") && j["shift"] != false)  // files of 0.8.0 and before name it, false
    throw fail("'shift' = " + quote_input(j["shift"].dump()) + " is the pose shift, which flowstep " +
               kLastVersionWithRemovedFeatures + " had and this build does not");
  if (j.contains("predictor")) {
    if (!j["predictor"].is_number_integer()) throw fail("'predictor' is not an integer");
    const int64_t v = j["predictor"].get<int64_t>();
    if (v < 0 || v > 1000000) throw fail("'predictor' = " + std::to_string(v) + " is out of range");
    hyper.predictor = int(v);
  }
  validate(variant, hyper);
  return hyper;
}

}  // namespace flow
