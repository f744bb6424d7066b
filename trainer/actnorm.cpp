#include "trainer/actnorm.h"

namespace flow::train {

ActNormImpl::ActNormImpl(int64_t dim) {
  bias = register_parameter("bias", torch::zeros({dim}));
  logs = register_parameter("logs", torch::zeros({dim}));
}

torch::Tensor ActNormImpl::forward(const torch::Tensor& x) {
  if (needs_init) {
    initialize_from(x);
    needs_init = false;
  }
  return (x + bias) * logs.exp();
}

torch::Tensor ActNormImpl::inverse(const torch::Tensor& y) { return y * (-logs).exp() - bias; }

void ActNormImpl::initialize_from(const torch::Tensor& x) {
  torch::NoGradGuard no_grad;
  auto flat = x.reshape({-1, x.size(-1)});
  auto mean = flat.mean(0);
  auto std = flat.std(0, /*unbiased=*/false);
  bias.copy_(-mean);
  logs.copy_(-(std + 1e-6).log());
}

}  // namespace flow::train
