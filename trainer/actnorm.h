// actnorm.h — ActNorm `y = (x + bias) * exp(logs)` (docs/model.md, step 1), with Glow's
// data-dependent initialization: the first batch seen leaves the layer with zero mean, unit variance.
#pragma once
#include <torch/torch.h>

namespace flow::train {

struct ActNormImpl : torch::nn::Module {
  explicit ActNormImpl(int64_t dim);

  // x (M, dim) -> y (M, dim); logdet is the same for every row: sum(logs).
  torch::Tensor forward(const torch::Tensor& x);
  torch::Tensor inverse(const torch::Tensor& y);
  torch::Tensor logdet() const { return logs.sum(); }

  // Sets bias and logs from x's per-feature statistics. Called once on a fresh model's first batch
  // (not on resume: the checkpoint already holds the initialized values).
  void initialize_from(const torch::Tensor& x);

  torch::Tensor bias, logs;
  bool needs_init = false;  // forward() initializes from its input once, then clears this
};
TORCH_MODULE(ActNorm);

}  // namespace flow::train
