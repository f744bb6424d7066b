#include "trainer/rollout_loss.h"

#include "trainer/contact_loss.h"

#include "flow/core/error.h"
#include "flow/motion/skeleton.h"

#include <algorithm>

namespace flow::train {

RolloutLoss rollout_contact_loss(FlowNetImpl& model, const Batch& batch, const torch::Tensor& masked_pose,
                                 const RolloutRule& rule) {
  const Context& ctx = batch.context;
  if (!model.norm.pose_std.defined()) throw Error("the rollout loss needs the model's normalization");
  const Normalization& norm = model.norm;
  const int64_t columns = batch.x.size(0) / ctx.frames, th = ctx.history.size(1);
  const int64_t frames = std::clamp<int64_t>(rule.frames, 1, ctx.frames);
  auto rows_of = [&](const torch::Tensor& t, int64_t frame) { return t.narrow(0, frame * columns, columns); };

  // Commanded windows: their mean control over the rollout's frames, held over the whole control context.
  torch::Tensor commanded, command;
  if (rule.commanded > 0) {
    torch::NoGradGuard no_grad;
    commanded = (torch::rand({columns, 1}, batch.x.options()) < rule.commanded);
    const int64_t slots = ctx.controls.size(1) / 3;
    command = ctx.controls.narrow(0, 0, frames * columns).view({frames, columns, slots, 3});
    command = command.mean(std::vector<int64_t>{0, 2}).repeat({1, slots});  // (B, 3·(T_h+1))
  }
  const auto controls_at = [&](int64_t frame) {
    const auto own = rows_of(ctx.controls, frame);
    return commanded.defined() ? torch::where(commanded, command, own) : own;
  };
  // `pose` carried into `frame`'s body frame by its controls, in metres, every marker (none is missing).
  const auto carried_feet = [&](const torch::Tensor& pose, int64_t frame) {
    Context c{rows_of(ctx.history, frame), controls_at(frame), 1, {}, pose};
    return foot_markers_m(carried_pose(c, norm), norm);
  };

  // The window's missing markers (those its first clean newest frame misses; the same in every frame).
  const auto first_newest = rows_of(ctx.newest(), 0);
  torch::Tensor missing;
  {
    torch::NoGradGuard no_grad;
    missing = observed_markers(first_newest, norm).logical_not();
    missing = missing.unsqueeze(2).expand({columns, kMarkers, 3}).reshape({columns, kPoseDim});
  }
  const auto masked = masked_pose.to(batch.x.device()).view({1, kPoseDim}).expand({columns, kPoseDim});
  const auto as_seen = [&](const torch::Tensor& pose) { return torch::where(missing, masked, pose); };

  // Planted by the data's own previous frame (the contact loss's unobserved rule): frame r's rows.
  const torch::Tensor planted = planted_feet(batch, norm, {rule.tolerance_m, 0, true});

  LstmStates states(model.flow_steps.size());
  std::vector<torch::Tensor> generated;  // frame r: (B, 63), with its gradient
  torch::Tensor sum = torch::zeros({}, batch.x.options()), count = torch::zeros({}, batch.x.options());
  for (int64_t r = 0; r < frames; ++r) {
    // Frame r's history: the data's (augmented) frames before the window, then the generated ones.
    const int64_t own = std::min(r, th);
    auto history = rows_of(ctx.history, r);
    if (own > 0) {
      std::vector<torch::Tensor> recent;
      for (int64_t j = own; j >= 1; --j) recent.push_back(as_seen(generated[r - j]));
      history = torch::cat({history.narrow(1, 0, th - own), torch::stack(recent, 1)}, 1);
    }
    const auto newest = r == 0 ? first_newest : as_seen(generated[r - 1]);
    const Context c{history, controls_at(r), 1, {}, newest};
    const auto z = rule.temperature > 0 ? rule.temperature * torch::randn_like(newest) : torch::zeros_like(newest);
    generated.push_back(model.inverse(z, c, &states));
    if (r == 0) continue;  // its previous frame is the history's, not the model's

    const auto moved = foot_markers_m(generated[r], norm) - carried_feet(generated[r - 1], r);  // (B, 4, 3)
    auto held = rows_of(planted, r);
    if (commanded.defined()) {
      torch::NoGradGuard no_grad;
      const auto still = (moved.norm(2, 2) < rule.commanded_tolerance_m).to(held.dtype()) *
                         rows_of(batch.weight, r).view({columns, 1});
      held = torch::where(commanded, still, held);
    }
    sum = sum + (moved.square().sum(2) * 1e4 * held).sum();
    count = count + held.sum();
  }
  const double planted_count = count.item<double>();
  return {sum / std::max(planted_count, 1.0), planted_count, torch::cat(generated, 0)};
}

}  // namespace flow::train
