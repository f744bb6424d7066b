#include "app/viewer/viewer_reconstruct.h"

#include "flow/core/error.h"

#include <chrono>

namespace app {
namespace {

bool any_missing(const MarkerMask& mask) {
  for (bool m : mask)
    if (m) return true;
  return false;
}

ReconstructResult run_job(const flow::FlowModel& model, const flow::Clip& truth, const MarkerMask& missing,
                          const flow::ReconstructOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const int frames = truth.frames();
  ReconstructResult r;
  // The knocked-out markers everywhere, and a take's own gaps (markers it did not see) where they are.
  std::vector<MarkerMask> per_frame = flow::missing_on_frames(missing, frames, 0, frames);
  for (size_t t = 0; t < truth.unseen.size(); ++t)
    for (int j = 0; j < flow::kMarkers; ++j) per_frame[t][j] = per_frame[t][j] || truth.unseen[t][j];
  r.fill = flow::reconstruct(model, truth, per_frame, options);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // Per frame, the mean distance between the filled and the true positions of the knocked-out
  // markers (a gap has no truth to measure against).
  r.error_mm = Eigen::VectorXf::Zero(frames);
  for (int t = 0; t < frames; ++t) {
    float sum = 0.0f;
    int count = 0;
    for (int j = 0; j < flow::kMarkers; ++j)
      if (missing[j] && !(truth.has_gaps() && truth.unseen[t][j]))
        sum += (flow::marker_at(r.fill.clip.markers, t, j) - flow::marker_at(truth.markers, t, j)).norm(), ++count;
    r.error_mm[t] = count > 0 ? 1000.0f * sum / static_cast<float>(count) : 0.0f;
  }
  r.mean_error_mm = frames > 0 ? r.error_mm.mean() : 0.0;
  return r;
}

}  // namespace

bool reconstruction_running(const ReconstructState& state) { return state.pending.valid(); }

void update_reconstruction(ReconstructState& r, const std::shared_ptr<const flow::FlowModel>& model,
                           const flow::Clip& clip, const MarkerMask& missing, bool wait) {
  const ReconstructKey wanted{model.get(), clip.markers.data(), clip.frames(), missing, r.mode, r.anchor};
  // One job at a time: a change made while one runs is picked up when it lands.
  if (!r.pending.valid() && !(r.key == wanted) && model && clip.frames() > 0 &&
      (any_missing(missing) || clip.has_gaps())) {
    r.pending_key = wanted;
    flow::ReconstructOptions options;
    options.mode = r.mode;
    options.anchor = r.anchor;
    r.pending = std::async(std::launch::async, [model, truth = clip, missing, options] {
      return run_job(*model, truth, missing, options);
    });
  }
  if (!r.pending.valid()) return;
  if (!wait && r.pending.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
  r.key = r.pending_key;
  try {
    r.result = r.pending.get();
    r.ready = true;
    r.error.clear();
  } catch (const flow::Error& e) {
    r.error = e.what();
    r.ready = false;
  }
  r.pending = {};
}

}  // namespace app
