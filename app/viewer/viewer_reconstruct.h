// viewer_reconstruct.h — Reconstruct mode's engine side: fill the knocked-out markers of the open
// clip with a model (flow/model/reconstruct.h) on a worker thread, and measure the fill against the truth.
//
// A job is keyed by what it was computed from (model, clip, mask, fill mode); when any of them
// changes, a new job starts and the last result stays on screen until the new one lands. The
// worker gets its own copies (the clip) and a share of the model, so nothing it reads can change.
#pragma once
#include "app/viewer/viewer_character.h"
#include "flow/model/reconstruct.h"

#include <future>
#include <memory>
#include <string>

namespace app {

struct ReconstructKey {
  const flow::FlowModel* model = nullptr;
  const void* clip = nullptr;  // the open clip's storage; reopening a clip changes it
  int frames = 0;
  MarkerMask missing{};
  flow::FillMode mode = flow::FillMode::Reverse;
  bool anchor = true;
  bool operator==(const ReconstructKey& o) const {
    return model == o.model && clip == o.clip && frames == o.frames && missing == o.missing && mode == o.mode &&
           anchor == o.anchor;
  }
};

// What a job gives back.
struct ReconstructResult {
  flow::Reconstruction fill;
  Eigen::VectorXf error_mm;    // per frame: mean distance of the filled markers to the truth, mm
  double mean_error_mm = 0.0;  // over all frames
  double seconds = 0.0;        // how long the job took
};

struct ReconstructState {
  flow::FillMode mode = flow::FillMode::Reverse;  // what the next job uses (the panel sets it)
  bool anchor = true;                             // holes anchored to their observed neighbours

  std::future<ReconstructResult> pending;
  ReconstructKey pending_key;

  bool ready = false;  // `result` holds a finished reconstruction
  ReconstructKey key;  // what `result` (or the failed job, see `error`) was made from
  ReconstructResult result;
  std::string error;  // the last job's flow::Error, shown in the HUD; not retried for the same key
};

// Starts a job when the inputs differ from both the result's and the pending job's, and collects a
// finished job. With `wait`, a started job is waited for (scripted runs stay deterministic).
// Nothing happens without a model, a clip, or a missing marker (knocked out, or a gap of the take:
// a clip with gaps has them filled too, flow/exchange/gaps.h).
void update_reconstruction(ReconstructState& state, const std::shared_ptr<const flow::FlowModel>& model,
                           const flow::Clip& clip, const MarkerMask& missing, bool wait);

bool reconstruction_running(const ReconstructState& state);

}  // namespace app
