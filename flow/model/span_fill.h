// span_fill.h — a span of motion generated between kept frames: after a history, into a target frame.
//
// The edits' one generator (take_edit.h): regenerating a span of a take, the transition of a splice.
//   - the history (frames before the span, body frame, with their controls and the root of the first)
//     seeds the generator: its first T_h frames are the seed and the rest are run through the flow
//     teacher-forced (as reconstruct.h does), so that the recurrent state has seen the motion as well
//     as the window; the span then starts as the model continues those frames: no pop at its start;
//   - the span's frames are generated under the given controls, feet locked live (foot_lock.h) as
//     they are generated, so a generated stance stays planted;
//   - into the target (the kept frame after the span, if any): `candidates` sequences are sampled at
//     once (one batch) and the one whose next frame, generated under the target's control, lies
//     closest to the target pose is kept (the gait phase that arrives in step); the rest of the
//     difference is eased in over the span's last blend_s seconds in the body frame (a smoothstep of
//     the offset, whose rate is zero at both ends, so the join has no kink either).
// The roots are the integrated controls: the span ends where those controls take it, which for a
// regenerated span under the take's own controls is the take's own root after the span.
#pragma once
#include "flow/model/flow_model.h"
#include "flow/motion/features.h"

#include <cstdint>
#include <vector>

namespace flow {

struct SpanFillOptions {
  float temperature = 0.8f;
  uint64_t seed = 0;     // candidate i draws from a seed mixed from (seed, i)
  int candidates = 8;    // sampled together; the best arrival is kept
  float blend_s = 0.6f;  // the last part of the span that eases into the target (at most the span)
  bool lock_feet = true;
};

struct SpanFillRequest {
  Eigen::MatrixXf history_poses;            // kPoseDim x T_h, body frame, the frames before the span
  Eigen::MatrixXf history_controls;         // kControlDim x T_h
  RootState history_start;                  // the root of the first history frame
  Eigen::MatrixXf controls;                 // kControlDim x n, the span's frames (n >= 1)
  bool has_target = false;                  // a kept frame follows the span
  Eigen::VectorXf target_pose;              // kPoseDim, its body-frame pose
  Eigen::Vector3f target_control{0, 0, 0};  // its control (from the span's last frame)
};

struct SpanFill {
  Eigen::MatrixXf world;         // kPoseDim x n, world markers of the span's frames
  std::vector<RootState> roots;  // n, the root of each
  RootState after;               // the root the target's control leads to from the last
  int candidate = -1;            // the candidate kept
  double arrival_error_m = 0;    // its mean marker distance to the target before the blend (0: no target)
};

// Throws flow::Error for wrong shapes, non-finite input, or every candidate diverging.
SpanFill fill_span(const FlowModel& model, const SpanFillRequest& request, const SpanFillOptions& options);

}  // namespace flow
