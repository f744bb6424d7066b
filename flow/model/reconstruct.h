// reconstruct.h — filling missing markers with a model, the paper's way.
//
// Given a world clip and, per frame, the markers that are missing, the clip's features are
// generated over frame by frame, conditioned on what is observed: at each frame the model samples a
// full pose, the observed markers are put back from the clip, and that composite joins the history
// (the flow is then run forward over the composite, so its recurrent state too has seen the
// observations, exactly as in training). The generated markers fill the holes; observed markers
// come out bit-for-bit as given. The root trajectory (the controls) is the clip's own.
//   Reverse  (default, the paper's) runs over the time-reversed clip and controls (time_reverse),
//            so a gap at the start of a clip is reached with complete context behind it.
//   Forward  runs in clip order, for comparison.
// The first T_h frames in running order seed the history (their missing markers are zeroed, as the
// model was trained to see); having no context of their own, their holes are held, in the body
// frame, from the first generated frame (anchored: filled again, see below).
// Temperature: 0 by default, i.e. z = 0, the flow's most typical latent. Filling is judged by its
// error against the truth, and sampling adds variance without making the fill more likely; z = 0
// is also deterministic, so a reconstruction is reproducible without a seed.
// Anchoring (beyond the paper; on by default, off for the paper's procedure): the model places a hole
// from the history alone, not knowing where this frame's observed markers are, so its error of the
// whole body shows up as a bone between a hole and its observed neighbour, stretched or crushed (a
// generated heel 3 cm from its observed toe). Anchored, each hole moves by the mean error (observed
// minus generated) of its nearest observed markers along the skeleton: the generated shape around
// the hole is kept and joined to what was seen. Holes with no observed marker are left as generated.
// And the T_h seed frames, which have no context in running order, are filled again by a short pass
// the other way over their 3 T_h frames, seeded by filled frames (kept held where a clip is shorter).
// Clips are batched as columns of one generator (matrix-matrix products); they may differ in length.
#pragma once
#include "flow/model/flow_model.h"
#include "flow/model/marker_set.h"
#include "flow/motion/clip.h"

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

namespace flow {

enum class FillMode { Reverse, Forward };
const char* fill_mode_name(FillMode mode);  // "reverse", "forward"
std::optional<FillMode> parse_fill_mode(std::string_view name);

struct ReconstructOptions {
  FillMode mode = FillMode::Reverse;
  float temperature = 0.0f;  // see above
  uint64_t seed = 0;         // clip i draws from seed + i (only when temperature > 0)
  bool anchor = true;        // see above
};

struct Reconstruction {
  Clip clip;                       // markers: observed as given, missing filled; controls: the clip's
  Eigen::VectorXf log_likelihood;  // per frame, of the composite pose given its context; NaN for seeds
  int diverged_at = -1;            // the clip frame where generation diverged (holes held from there on)
};

// One mask per frame: `mask` on frames [first, last), none elsewhere.
std::vector<MarkerMask> missing_on_frames(const MarkerMask& mask, int frames, int first, int last);

// Throws flow::Error for a clip not longer than T_h, at another frame rate than the model, or with
// a mask count that does not match its frames.
std::vector<Reconstruction> reconstruct(const FlowModel& model, const std::vector<Clip>& clips,
                                        const std::vector<std::vector<MarkerMask>>& missing,
                                        const ReconstructOptions& options = {});
Reconstruction reconstruct(const FlowModel& model, const Clip& clip, const std::vector<MarkerMask>& missing,
                           const ReconstructOptions& options = {});

// Anchoring (above) of one frame: moves each missing marker of `pose` by the mean of observed - pose
// over the observed markers nearest to it along the skeleton. Observed markers are left as they are in
// `pose` (the caller puts the observations back).
void anchor_holes(const MarkerMask& missing, const Eigen::Ref<const Eigen::VectorXf>& observed,
                  Eigen::Ref<Eigen::VectorXf> pose);

}  // namespace flow
