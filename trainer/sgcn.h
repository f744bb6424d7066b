// sgcn.h — SGCN (docs/model.md): L_g graph convolutions (c1 -> F_g -> ... -> F_g), each + ReLU,
// over x_b1 seen as 21 nodes × c1 channels. Registered as "0" … "L_g-1" (names "sgcn.{l}.*").
#pragma once
#include "trainer/gconv.h"

namespace flow::train {

struct SgcnImpl : torch::nn::Module {
  SgcnImpl(int64_t in_channels, int64_t channels, int64_t layers);

  // x_b1 (M, N*c1) node-major -> g (M, N*F_g) node-major.
  torch::Tensor forward(const torch::Tensor& x_b1);

  int64_t in_channels, channels;
  std::vector<GConv> layers;
};
TORCH_MODULE(Sgcn);

}  // namespace flow::train
