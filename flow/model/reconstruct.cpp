// reconstruct.cpp — conditioned generation over a clip (see reconstruct.h).
#include "flow/model/reconstruct.h"

#include "flow/core/error.h"
#include "flow/model/generator.h"
#include "flow/motion/augment.h"
#include "flow/motion/features.h"
#include "flow/motion/graph.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace flow {
namespace {

// One clip in running order (reversed or not).
struct Track {
  Features forward;                 // the clip's features
  Features run;                     // what the generator runs over
  std::vector<MarkerMask> missing;  // per frame of `run`
  Eigen::MatrixXf filled;           // kPoseDim x T body-frame composites, running order
  Eigen::VectorXf log_likelihood;   // running order
  int diverged_at = -1;             // running-order frame
};

void copy_state(const FlowState& from, FlowState& to) {  // same shapes: no allocation
  for (size_t k = 0; k < from.lstm.size(); ++k) {
    to.lstm[k].h = from.lstm[k].h;
    to.lstm[k].c = from.lstm[k].c;
  }
}

// The observed markers of frame t of `track` over column b of `pose`, the holes anchored to them.
void keep_observed(const Track& track, int t, bool anchor, Eigen::Ref<Eigen::VectorXf> pose) {
  const MarkerMask& missing = track.missing[size_t(t)];
  if (anchor) anchor_holes(missing, track.run.poses.col(t), pose);
  for (int j = 0; j < kMarkers; ++j)
    if (!missing[size_t(j)]) pose.segment<3>(3 * j) = track.run.poses.col(t).segment<3>(3 * j);
}

Track make_track(const FlowModel& model, const Clip& clip, const std::vector<MarkerMask>& missing, FillMode mode) {
  const int frames = clip.frames();
  if (clip.markers.rows() != kPoseDim || frames <= model.history())
    throw Error("reconstruct: a clip of " + std::to_string(frames) + " frames; the model needs more than " +
                std::to_string(model.history()) + " (its history)");
  if (std::abs(clip.fps - model.fps) > 1e-3f * model.fps)
    throw Error("reconstruct: the clip is at " + std::to_string(clip.fps) + " fps, the model at " +
                std::to_string(model.fps));
  if (int(missing.size()) != frames)
    throw Error("reconstruct: " + std::to_string(missing.size()) + " masks for " + std::to_string(frames) + " frames");
  Track track;
  track.forward = to_features(clip);
  track.run = mode == FillMode::Reverse ? time_reverse(track.forward) : track.forward;
  track.missing = missing;
  if (mode == FillMode::Reverse) std::reverse(track.missing.begin(), track.missing.end());
  track.filled = track.run.poses;
  track.log_likelihood = Eigen::VectorXf::Constant(frames, std::numeric_limits<float>::quiet_NaN());
  return track;
}

// Seed frames: masked markers at the body-frame origin, which is what the model was trained on.
Eigen::MatrixXf masked_seed(const Track& track, int history) {
  Eigen::MatrixXf seed = track.run.poses.leftCols(history);
  for (int t = 0; t < history; ++t)
    for (int j = 0; j < kMarkers; ++j)
      if (track.missing[size_t(t)][size_t(j)]) seed.col(t).segment<3>(3 * j).setZero();
  return seed;
}

Reconstruction finish(const Clip& clip, Track& track, const ReconstructOptions& options, int history) {
  const FillMode mode = options.mode;
  const int frames = clip.frames();
  for (int t = 0; t < history; ++t) {  // the seed's holes, held from the first generated frame
    Eigen::VectorXf held = track.filled.col(history);
    if (options.anchor) anchor_holes(track.missing[size_t(t)], track.run.poses.col(t), held);  // and carried along
    for (int j = 0; j < kMarkers; ++j)
      if (track.missing[size_t(t)][size_t(j)]) track.filled.col(t).segment<3>(3 * j) = held.segment<3>(3 * j);
  }
  if (mode == FillMode::Reverse) {
    track.filled = track.filled.rowwise().reverse().eval();
    track.log_likelihood = track.log_likelihood.reverse().eval();
    std::reverse(track.missing.begin(), track.missing.end());
  }
  Features filled = track.forward;
  filled.poses = track.filled;
  const Clip world = to_world(filled);

  Reconstruction out;
  out.clip = clip;
  out.clip.controls = track.forward.controls;
  for (int t = 0; t < frames; ++t)
    for (int j = 0; j < kMarkers; ++j)
      if (track.missing[size_t(t)][size_t(j)])
        out.clip.markers.block<3, 1>(3 * j, t) = world.markers.block<3, 1>(3 * j, t);
  bool gaps_left = false;  // the input's gaps (Clip::unseen) that were filled are data now
  for (size_t t = 0; t < out.clip.unseen.size(); ++t)
    for (int j = 0; j < kMarkers; ++j)
      gaps_left |= (out.clip.unseen[t][j] = out.clip.unseen[t][j] && !track.missing[t][j]);
  if (!gaps_left) out.clip.unseen.clear();
  out.log_likelihood = track.log_likelihood;
  if (track.diverged_at >= 0)
    out.diverged_at = mode == FillMode::Reverse ? frames - 1 - track.diverged_at : track.diverged_at;
  return out;
}

// One pass over the clips in options.mode (the whole of the paper's fill).
std::vector<Reconstruction> fill_pass(const FlowModel& model, const std::vector<Clip>& clips,
                                      const std::vector<std::vector<MarkerMask>>& missing,
                                      const ReconstructOptions& options) {
  const int batch = int(clips.size()), history = model.history();
  std::vector<Reconstruction> out;
  if (batch == 0) return out;

  std::vector<Track> tracks;
  int longest = 0;
  for (int b = 0; b < batch; ++b) {
    tracks.push_back(make_track(model, clips[size_t(b)], missing[size_t(b)], options.mode));
    longest = std::max(longest, clips[size_t(b)].frames());
  }
  GeneratorOptions generator_options;
  generator_options.temperature = options.temperature;
  Generator gen = make_generator(model, batch, generator_options);
  for (int b = 0; b < batch; ++b) {
    const Track& track = tracks[size_t(b)];
    start(gen, b, masked_seed(track, history), track.run.controls.leftCols(history), track.run.start,
          options.seed + uint64_t(b));
  }

  FlowState before = make_flow_state(model, batch);
  Eigen::MatrixXf controls = Eigen::MatrixXf::Zero(kControlDim, batch);
  for (int t = history; t < longest; ++t) {
    for (int b = 0; b < batch; ++b) {  // a clip that has ended stands still until the longest ends
      const Track& track = tracks[size_t(b)];
      if (t < track.run.frames())
        controls.col(b) = track.run.controls.col(t);
      else
        controls.col(b).setZero();
    }
    copy_state(gen.state, before);
    sample_frame(gen, controls);
    for (int b = 0; b < batch; ++b)
      if (t < tracks[size_t(b)].run.frames()) keep_observed(tracks[size_t(b)], t, options.anchor, gen.pose.col(b));
    // Condition the recurrent state on the composite: rerun the frame forward from the same state.
    copy_state(before, gen.state);
    gen.x = ((gen.pose.array().colwise() - model.norm.pose_mean.array()).colwise() / model.norm.pose_std.array());
    forward(model, gen.x, gen.history, gen.controls, gen.state, gen.work, gen.z, gen.log_likelihood);
    commit_frame(gen);
    for (int b = 0; b < batch; ++b) {
      Track& track = tracks[size_t(b)];
      if (t >= track.run.frames()) continue;
      track.filled.col(t) = gen.pose.col(b);
      track.log_likelihood[t] = gen.log_likelihood[b];
      if (gen.diverged(b) && track.diverged_at < 0) track.diverged_at = t;
    }
  }
  for (int b = 0; b < batch; ++b) out.push_back(finish(clips[size_t(b)], tracks[size_t(b)], options, history));
  return out;
}

// Anchored: the first T_h frames in running order (the clip's last T_h in reverse) seeded the pass
// and had no context of their own. A short pass the other way fills them again: over their span of
// 3 T_h frames, seeded by the T_h frames farthest from them, which the main pass has filled.
void refill_seed_frames(const FlowModel& model, std::vector<Reconstruction>& out,
                        const std::vector<std::vector<MarkerMask>>& missing, const ReconstructOptions& options) {
  const int h = model.history(), span = 3 * h;
  const bool reverse = options.mode == FillMode::Reverse;
  std::vector<Clip> pieces;
  std::vector<std::vector<MarkerMask>> masks;
  std::vector<size_t> owners;
  for (size_t b = 0; b < out.size(); ++b) {
    const int frames = out[b].clip.frames();
    if (frames <= span || out[b].diverged_at >= 0) continue;  // too short, or nothing good to seed from
    const int begin = reverse ? frames - span : 0;
    pieces.push_back(clip_span(out[b].clip, begin, begin + span));
    std::vector<MarkerMask> mask(missing[b].begin() + begin, missing[b].begin() + begin + span);
    const int seed_first = reverse ? 0 : span - h;  // the other way's seed: filled, so complete
    std::fill(mask.begin() + seed_first, mask.begin() + seed_first + h, MarkerMask{});
    masks.push_back(std::move(mask));
    owners.push_back(b);
  }
  if (pieces.empty()) return;
  ReconstructOptions other = options;
  other.mode = reverse ? FillMode::Forward : FillMode::Reverse;
  const std::vector<Reconstruction> refilled = fill_pass(model, pieces, masks, other);
  for (size_t i = 0; i < owners.size(); ++i) {
    if (refilled[i].diverged_at >= 0) continue;  // keep the held holes
    Reconstruction& r = out[owners[i]];
    const int frames = r.clip.frames(), begin = reverse ? frames - span : 0;
    for (int t = reverse ? frames - h : 0; t < (reverse ? frames : h); ++t)
      for (int j = 0; j < kMarkers; ++j)
        if (missing[owners[i]][size_t(t)][size_t(j)])
          r.clip.markers.block<3, 1>(3 * j, t) = refilled[i].clip.markers.block<3, 1>(3 * j, t - begin);
  }
}

}  // namespace

// The skeleton's hop distances (graph.h) pick each hole's nearest observed markers. Anchors are
// observed, so moving one hole changes no other hole's anchors: the holes move in place.
void anchor_holes(const MarkerMask& missing, const Eigen::Ref<const Eigen::VectorXf>& observed,
                  Eigen::Ref<Eigen::VectorXf> pose) {
  static const Eigen::MatrixXi hops = hop_distances();
  for (int hole = 0; hole < kMarkers; ++hole) {
    if (!missing[size_t(hole)]) continue;
    int nearest = kFarHops;
    for (int k = 0; k < kMarkers; ++k)
      if (!missing[size_t(k)]) nearest = std::min(nearest, hops(hole, k));
    if (nearest == kFarHops) continue;  // nothing observed
    Eigen::Vector3f error = Eigen::Vector3f::Zero();
    int anchors = 0;
    for (int k = 0; k < kMarkers; ++k)
      if (!missing[size_t(k)] && hops(hole, k) == nearest)
        error += observed.segment<3>(3 * k) - pose.segment<3>(3 * k), ++anchors;
    pose.segment<3>(3 * hole) += error / float(anchors);
  }
}

const char* fill_mode_name(FillMode mode) { return mode == FillMode::Reverse ? "reverse" : "forward"; }

std::optional<FillMode> parse_fill_mode(std::string_view name) {
  if (name == "reverse") return FillMode::Reverse;
  if (name == "forward") return FillMode::Forward;
  return std::nullopt;
}

std::vector<MarkerMask> missing_on_frames(const MarkerMask& mask, int frames, int first, int last) {
  std::vector<MarkerMask> out(size_t(std::max(frames, 0)), MarkerMask{});
  for (int t = std::max(first, 0); t < std::min(last, frames); ++t) out[size_t(t)] = mask;
  return out;
}

std::vector<Reconstruction> reconstruct(const FlowModel& model, const std::vector<Clip>& clips,
                                        const std::vector<std::vector<MarkerMask>>& missing,
                                        const ReconstructOptions& options) {
  if (clips.size() != missing.size())
    throw Error("reconstruct: " + std::to_string(missing.size()) + " mask lists for " + std::to_string(clips.size()) +
                " clips");
  std::vector<Reconstruction> out = fill_pass(model, clips, missing, options);
  if (options.anchor) refill_seed_frames(model, out, missing, options);
  return out;
}

Reconstruction reconstruct(const FlowModel& model, const Clip& clip, const std::vector<MarkerMask>& missing,
                           const ReconstructOptions& options) {
  return std::move(reconstruct(model, std::vector<Clip>{clip}, {missing}, options).front());
}

}  // namespace flow
