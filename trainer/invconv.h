// invconv.h — the invertible 1x1 convolution, LU-parametrized (docs/model.md, step 2):
// W = P · L · (U + diag(sign_s · exp(log_s))), applied to each of G nodes' C channels.
// P and sign_s are buffers (fixed); L, U, log_s are learned. Initialized to a random rotation.
#pragma once
#include <torch/torch.h>

namespace flow::train {

struct InvConvImpl : torch::nn::Module {
  InvConvImpl(int64_t channels, int64_t nodes);

  torch::Tensor weight() const;  // W (C, C)
  // x (M, G*C) node-major -> y (M, G*C).
  torch::Tensor forward(const torch::Tensor& x);
  torch::Tensor inverse(const torch::Tensor& y);
  torch::Tensor logdet() const { return log_s.sum() * static_cast<double>(nodes); }

  int64_t channels, nodes;
  torch::Tensor P, L, U, log_s, sign_s;
};
TORCH_MODULE(InvConv);

}  // namespace flow::train
