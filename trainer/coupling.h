// coupling.h — the affine coupling of docs/model.md (step 3), as free functions: the conditioning
// network (cond.h) is the only learned part, so the coupling itself holds no parameters.
#pragma once
#include <torch/torch.h>

namespace flow::train {

// Which channels of each node condition (the first c1) and which are transformed (the other c2).
struct CouplingLayout {
  int64_t nodes = 1, channels = 63, c1 = 31;
  int64_t c2() const { return channels - c1; }
};

// The split of step `step` (flow/model/contract.h coupling_c1).
CouplingLayout coupling_layout(int64_t nodes, int64_t channels, int step);

// x (M, G*C) node-major -> {x_b1 (M, G*c1), x_b2 (M, G*c2)}, both node-major; merge is the inverse.
std::pair<torch::Tensor, torch::Tensor> split_channels(const torch::Tensor& x, const CouplingLayout& layout);
torch::Tensor merge_channels(const torch::Tensor& b1, const torch::Tensor& b2, const CouplingLayout& layout);

// From the conditioning output h (M, 2*G*c2): s = sigmoid(raw_s + 2) + 1e-6 and b.
struct AffineParams {
  torch::Tensor s, b;
};
AffineParams affine_params(const torch::Tensor& h, const CouplingLayout& layout);

inline torch::Tensor couple(const torch::Tensor& x_b2, const AffineParams& p) { return (x_b2 + p.b) * p.s; }
inline torch::Tensor uncouple(const torch::Tensor& y_b2, const AffineParams& p) { return y_b2 / p.s - p.b; }
inline torch::Tensor coupling_logdet(const AffineParams& p) { return p.s.log().sum(-1); }  // (M)

}  // namespace flow::train
