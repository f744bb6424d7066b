#include "trainer/contact_loss.h"

#include "flow/motion/skeleton.h"

namespace flow::train {

ContactLoss contact_loss(FlowNetImpl& model, const Batch& batch, const ContactRule& rule) {
  const int64_t rows = batch.x.size(0);
  const Normalization& norm = model.norm;
  const auto mean = norm.pose_mean.view({1, kMarkers, 3}), std = norm.pose_std.view({1, kMarkers, 3});
  const auto metres = [&](const torch::Tensor& standardized) { return standardized.view({rows, kMarkers, 3}) * std + mean; };
  const auto feet = torch::tensor({int64_t{LHeel}, int64_t{LToe}, int64_t{RHeel}, int64_t{RToe}},
                                  torch::TensorOptions().device(batch.x.device()));

  const auto truth = metres(batch.x).index_select(1, feet);  // (M, 4, 3)
  torch::Tensor planted;
  {
    torch::NoGradGuard no_grad;
    // Where it was: the anchor (a foot it misses has nothing to hold to), or the data's previous frame.
    Context judged = batch.context;
    const int64_t columns = rows / batch.context.frames;
    if (rule.unobserved && rows > columns)  // rows are time-major: row r's previous frame is row r - columns
      judged.anchor = torch::cat({judged.newest().narrow(0, 0, columns), batch.x.narrow(0, 0, rows - columns)}, 0);
    const auto observed = observed_markers(judged.newest(), norm).index_select(1, feet);
    const auto carried = metres(carried_pose_shift(judged, norm, Shift::Full)).index_select(1, feet);
    planted = ((truth - carried).norm(2, 2) < rule.tolerance_m).logical_and(observed).to(batch.x.dtype()) *
              batch.weight.view({rows, 1});  // (M, 4)
  }
  const auto z = rule.temperature > 0 ? rule.temperature * torch::randn_like(batch.x) : torch::zeros_like(batch.x);
  const auto drawn = metres(model.inverse(z, batch.context)).index_select(1, feet);
  const auto squared_cm = (drawn - truth).square().sum(2) * 1e4;  // (M, 4)
  const double count = planted.sum().item<double>();
  return {(squared_cm * planted).sum() / std::max(count, 1.0), count};
}

}  // namespace flow::train
