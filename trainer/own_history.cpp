#include "trainer/own_history.h"

#include "flow/core/error.h"
#include "flow/motion/skeleton.h"

namespace flow::train {

torch::Tensor own_history(FlowNetImpl& model, const Batch& batch, const torch::Tensor& masked_pose,
                          double temperature) {
  const Context& ctx = batch.context;
  if (!ctx.anchor.defined()) throw Error("own_history needs an augmented batch (its anchor)");
  torch::NoGradGuard no_grad;
  const int64_t rows = batch.x.size(0), frames = ctx.frames, windows = rows / frames, th = ctx.history.size(1);
  auto sampled = model.inverse(temperature * torch::randn_like(batch.x), ctx);
  // The window's missing markers: those its anchor misses (it has no frame dropout and no noise).
  const auto masked = masked_pose.to(sampled.device()).view({1, kPoseDim}).expand_as(sampled);
  const auto missing = observed_markers(ctx.anchor, model.norm).logical_not();
  sampled = torch::where(missing.unsqueeze(2).expand({rows, kMarkers, 3}).reshape({rows, kPoseDim}), masked, sampled);

  // Rows are time-major (t·B + b). Frame t's history slot T_h − j is the window's scored frame t − j.
  auto history = ctx.history.clone();
  for (int64_t j = 1; j <= std::min(th, frames - 1); ++j)
    history.narrow(0, j * windows, (frames - j) * windows)
        .select(1, th - j)
        .copy_(sampled.narrow(0, 0, (frames - j) * windows));
  return history;
}

}  // namespace flow::train
