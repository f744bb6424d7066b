#include "trainer/contact_loss.h"

#include "flow/motion/skeleton.h"

namespace flow::train {

static torch::Tensor foot_indices(const torch::Device& device) {
  return torch::tensor({int64_t{LHeel}, int64_t{LToe}, int64_t{RHeel}, int64_t{RToe}},
                       torch::TensorOptions().device(device));
}

torch::Tensor foot_markers_m(const torch::Tensor& standardized, const Normalization& norm) {
  const auto feet = foot_indices(standardized.device());
  const auto mean = norm.pose_mean.view({1, kMarkers, 3}), std = norm.pose_std.view({1, kMarkers, 3});
  return (standardized.view({-1, kMarkers, 3}) * std + mean).index_select(1, feet);
}

torch::Tensor planted_feet(const Batch& batch, const Normalization& norm, const ContactRule& rule) {
  torch::NoGradGuard no_grad;
  const int64_t rows = batch.x.size(0), columns = rows / batch.context.frames;
  // Where it was: the clean newest frame (a foot it misses has nothing to hold to), or the data's previous frame.
  Context judged = batch.context;
  if (rule.unobserved && rows > columns)  // rows are time-major: row r's previous frame is row r - columns
    judged.clean_newest = torch::cat({judged.newest().narrow(0, 0, columns), batch.x.narrow(0, 0, rows - columns)}, 0);
  const auto seen = observed_markers(judged.newest(), norm).index_select(1, foot_indices(batch.x.device()));
  const auto carried = foot_markers_m(carried_pose(judged, norm), norm);
  return ((foot_markers_m(batch.x, norm) - carried).norm(2, 2) < rule.tolerance_m)
             .logical_and(seen)
             .to(batch.x.dtype()) *
         batch.weight.view({rows, 1});
}

ContactLoss contact_loss(FlowNetImpl& model, const Batch& batch, const ContactRule& rule) {
  const torch::Tensor planted = planted_feet(batch, model.norm, rule);  // (M, 4)
  const auto z = rule.temperature > 0 ? rule.temperature * torch::randn_like(batch.x) : torch::zeros_like(batch.x);
  const auto drawn = foot_markers_m(model.inverse(z, batch.context), model.norm);
  const auto squared_cm = (drawn - foot_markers_m(batch.x, model.norm)).square().sum(2) * 1e4;  // (M, 4)
  const double count = planted.sum().item<double>();
  return {(squared_cm * planted).sum() / std::max(count, 1.0), count};
}

}  // namespace flow::train
