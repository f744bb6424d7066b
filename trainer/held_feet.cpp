#include "trainer/held_feet.h"

#include "flow/core/error.h"
#include "flow/motion/skeleton.h"

namespace flow::train {

double hold_planted_feet(Batch& batch, const Normalization& norm, double tolerance_m) {
  if (!batch.context.anchor.defined() || !batch.previous.defined())
    throw Error("hold_planted_feet needs an augmented batch (its anchor and previous frames)");
  torch::NoGradGuard no_grad;
  const int64_t rows = batch.x.size(0);
  Context clean = batch.context;
  clean.anchor = batch.previous;  // the data's frame t−1, without the augmentation's error
  // Both carried into frame t's body frame, standardized; 0 where the anchor misses the marker.
  const auto truth = carried_pose_shift(clean, norm, Shift::Full).view({rows, kMarkers, 3});
  const auto held = carried_pose_shift(batch.context, norm, Shift::Full).view({rows, kMarkers, 3});
  const auto std = norm.pose_std.view({1, kMarkers, 3});
  const auto x = batch.x.view({rows, kMarkers, 3});

  // How planted each foot marker is: 1 standing still, falling linearly to 0 at `tolerance_m` a frame,
  // so that a lifting foot's target does not jump by the whole error (a hard threshold, measured
  // first, skated as much).
  auto held_weight = torch::zeros({rows, kMarkers}, x.options());
  const auto moved_m = ((x - truth) * std).norm(2, 2);  // (M, 21)
  const auto observed = observed_markers(batch.context.newest(), norm).to(x.dtype());
  for (int64_t foot : {int64_t{LHeel}, int64_t{LToe}, int64_t{RHeel}, int64_t{RToe}})
    held_weight.select(1, foot).copy_((1 - moved_m.select(1, foot) / tolerance_m).clamp_min(0) * observed.select(1, foot));
  held_weight = held_weight * batch.weight.view({rows, 1});
  batch.x = (x + held_weight.unsqueeze(2) * (held - truth)).reshape({rows, kPoseDim});
  return held_weight.sum().item<double>();
}

}  // namespace flow::train
