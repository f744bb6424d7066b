// rollout_loss.h — the contact loss on the model's own rollouts (beyond the paper): from each window's
// start, R frames generated one after another, each from a history that holds the ones before it, as
// the viewer generates; where the data's foot is planted, the generated foot must not move from where
// the model's own previous frame put it.
//
// The teacher-forced contact loss (contact_loss.h) holds the mode to the data from a true history, and
// lowering that error did not slow the free-running slide: a generated walk's planted heel moves
// forward through the whole stance, its strides too short for the body's speed, which only a history
// of the model's own frames shows. Here frame r's history and its newest frame hold the generated
// frames r−1, r−2, … (masked where the window misses markers, as the engine masks them), the LSTM
// state runs on from frame to frame, and every generated frame is a reparameterized sample at
// temperature τ, so the gradient flows back through the whole rollout. Planted is judged on the
// data: a heel or toe the data moves less than the tolerance from its previous frame, carried into
// this frame's body frame by the controls. The loss is the mean squared distance, in cm², between
// those generated markers and the same markers of the previous generated frame, carried the same way.
// It costs R small inverse passes (B rows each) and their backward.
//
// Commanded windows (a fraction of them) are the viewer's case: the window's mean control held
// constant over its whole control context, as a held key or stick gives it. A rollout under a
// constant command slides twice as fast as one under the data's own controls, and faster the faster
// it walks. The data's feet belong to the data's controls, so there planted is judged on the rollout:
// a generated foot that moves less than the commanded tolerance from its carried previous frame.
#pragma once
#include "trainer/data.h"
#include "trainer/flow.h"

namespace flow::train {

struct RolloutRule {
  int64_t frames = 8;                   // R: frames generated from each window's start (at most the window's)
  double temperature = 0.8;             // of every generated frame's sample (0: the mode)
  double tolerance_m = 0.01;            // the data's foot marker moving less than this a frame counts as planted
  double commanded = 0;                 // fraction of windows rolled out under their mean control, constant
  double commanded_tolerance_m = 0.02;  // there a generated foot moving less than this a frame is planted
};

struct RolloutLoss {
  torch::Tensor loss;    // scalar, cm² (0 when no marker is planted)
  double planted = 0;    // planted foot markers counted, over the generated real frames
  torch::Tensor frames;  // (R·B, 63) the generated frames, time-major, for inspection (tests)
};

// `masked_pose`: a missing marker's standardized value (TrainingData::masked_pose). The window's
// missing markers are those its first newest frame misses (Context::newest); the model needs its
// normalization set (the carry uses it).
RolloutLoss rollout_contact_loss(FlowNetImpl& model, const Batch& batch, const torch::Tensor& masked_pose,
                                 const RolloutRule& rule);

}  // namespace flow::train
