// protocol.h — the paper's reconstruction protocol, as its own rows: a past whose markers are
// missing (the T_h history frames), the future generated forward from it (the evaluation's
// generation row for that configuration, seed 0: the markers stay missing from every pose entering
// the history), then that sequence and its controls reversed and the model run over it
// (reconstruct.h, reverse) to fill the missing past. Scored on the filled past only: the mean
// distance of its filled markers to the truth (mm) and its bone-length RMSE and σ against the
// clip's own lengths. The reverse pass reads the first future_frames generated frames (2 s), all
// the context a reversed LSTM carries into the past.
//
// Contents:  results · running
#pragma once
#include "flow/eval/evaluation.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace flow {

// ---------------------------------------------------------------- results
struct ProtocolResult {
  int model = 0, config = 0;                                // into Evaluation::models, Evaluation::configs (never 0)
  double fill_error_mm = 0, bone_rmse = 0, bone_sigma = 0;  // metres for the bones
  int clips = 0, diverged = 0;
};

struct ProtocolStudy {
  int past_frames = 0, future_frames = 0;
  std::vector<ProtocolResult> results;  // model-major
  double run_seconds = 0;
};

// ---------------------------------------------------------------- running
// After run_evaluation (it reads the generation rows' kept futures, ClipScore::future). Throws
// flow::Error when they were not kept.
ProtocolStudy run_protocol(const Evaluation& eval);

// The report's table and tables.json's "protocol".
std::string protocol_markdown(const Evaluation& eval, const ProtocolStudy& study);
nlohmann::json protocol_json(const Evaluation& eval, const ProtocolStudy& study);

}  // namespace flow
