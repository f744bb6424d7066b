// contact_loss.h — an auxiliary loss beyond maximum likelihood (beyond the paper): where the data's
// foot is planted, the flow's mode (or, at a temperature, its sample) must keep it there.
//
// The mode is z = 0 inverted through the flow with the window's true history and controls: the pose
// that generation at temperature 0 draws, and the centre of every sample at τ > 0. A heel or toe
// counts as planted in frame t when the data moves it less than `tolerance_m` from where frame
// t−1 put it, carried into frame t's body frame by the controls (carried_pose). The loss is
// the mean squared distance, in cm², between those planted markers of the mode and the data.
// By default a foot the history misses (marker dropout) is never planted: nothing observed says where
// it stood. ContactRule::unobserved judges planted against the data's own previous frame instead (the
// scored frame before it in the window, which the batch holds complete), so the loss also acts where
// only the LSTM's memory of the pose can keep the foot in place; a window's first frame keeps the
// history's rule.
// Maximum likelihood alone leaves the mode's planted heel centimetres off where it stood; the
// likelihood barely feels a centimetre that an animator sees as a slide.
#pragma once
#include "trainer/data.h"
#include "trainer/flow.h"

namespace flow::train {

// What counts as planted, and what is scored there.
struct ContactRule {
  double tolerance_m = 0.01;  // a foot marker moving less than this a frame counts as planted
  double temperature = 0;     // 0: the mode; > 0: a sample, z ~ N(0, τ²) inverted
  bool unobserved = false;    // also a foot the history misses, judged against the data's previous frame
};

struct ContactLoss {
  torch::Tensor loss;  // scalar, cm² (0 when no marker is planted)
  double planted = 0;  // planted foot markers counted, over the real frames of the batch
};

// (M, 4, 3) the heel and toe markers (LHeel, LToe, RHeel, RToe) of standardized poses (M, 63), in metres.
torch::Tensor foot_markers_m(const torch::Tensor& standardized, const Normalization& norm);

// (M, 4) the batch's planted foot markers by `rule` (its tolerance and unobserved), each weighted by its
// frame's weight (0 for padding); no gradient.
torch::Tensor planted_feet(const Batch& batch, const Normalization& norm, const ContactRule& rule);

// One extra inverse pass through `model` (and its backward, once the loss is added to the NLL).
// A temperature > 0 scores a sample in place of the mode: its expected value is
// the mode's squared error plus the sample's variance at those markers, so it narrows the planted
// foot's distribution too (the reparameterized sample carries the gradient).
ContactLoss contact_loss(FlowNetImpl& model, const Batch& batch, const ContactRule& rule);

}  // namespace flow::train
