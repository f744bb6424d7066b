// gconv.h — ST-GCN's spatial graph convolution (docs/model.md, "Graph convolution"):
// Y = Σ_p W_p · X · (A_p ⊙ M_p) + bias, over the skeleton's spatial partition (flow/motion/graph.h).
// Batched over any number of rows R (frames, or frames × history steps) in one call.
#pragma once
#include <torch/torch.h>

namespace flow::train {

// The skeleton's spatial partition as a (P, N, N) float tensor (Hip centre, one hop).
torch::Tensor skeleton_partition();

struct GConvImpl : torch::nn::Module {
  GConvImpl(int64_t in_channels, int64_t out_channels);

  // x (R, N, C_in) -> (R, N, C_out).
  torch::Tensor forward(const torch::Tensor& x);

  int64_t in_channels, out_channels;
  torch::Tensor weight;      // [P, C_out, C_in]
  torch::Tensor bias;        // [C_out]
  torch::Tensor importance;  // [P, N, N], learnable edge importance, starts at ones
  torch::Tensor adjacency;   // [P, N, N] buffer: the fixed partition (not part of the model file)
};
TORCH_MODULE(GConv);

}  // namespace flow::train
