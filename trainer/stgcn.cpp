#include "trainer/stgcn.h"

#include "flow/motion/skeleton.h"

namespace flow::train {

StgcnBlockImpl::StgcnBlockImpl(int64_t in_channels_, int64_t channels_, int64_t kernel_)
    : in_channels(in_channels_), channels(channels_), kernel(kernel_) {
  gcn = register_module("gcn", GConv(in_channels, channels));
  const auto temporal = torch::nn::Conv1dOptions(channels, channels, kernel).padding(kernel / 2);
  tcn = register_module("tcn", torch::nn::Conv1d(temporal));
  if (in_channels != channels) res = register_module("res", torch::nn::Linear(in_channels, channels));
}

torch::Tensor StgcnBlockImpl::forward(const torch::Tensor& x) {
  const int64_t rows = x.size(0), steps = x.size(1), nodes = x.size(2);
  auto u =
      torch::relu(gcn->forward(x.reshape({rows * steps, nodes, in_channels}))).view({rows, steps, nodes, channels});
  torch::Tensor v;
  if (kernel == 1) {  // frame by frame: each node's channels through one matrix (a 1x1 conv is slower)
    v = torch::nn::functional::linear(u, tcn->weight.squeeze(2), tcn->bias);
  } else {  // time as the convolution axis, one sequence per (row, node)
    auto ut = u.permute({0, 2, 3, 1}).reshape({rows * nodes, channels, steps});
    v = tcn->forward(ut).view({rows, nodes, channels, steps}).permute({0, 3, 1, 2});
  }
  auto r = res ? res->forward(x) : x;
  return torch::relu(v + r);
}

StgcnImpl::StgcnImpl(int64_t history_, int64_t channels_, int64_t count, int64_t kernel)
    : history(history_), channels(channels_) {
  for (int64_t l = 0; l < count; ++l)
    blocks.push_back(register_module(std::to_string(l), StgcnBlock(l == 0 ? 3 : channels, channels, kernel)));
  readout = register_module("readout", torch::nn::Conv1d(torch::nn::Conv1dOptions(channels, channels, history)));
}

torch::Tensor StgcnImpl::forward(const torch::Tensor& h) {
  const int64_t rows = h.size(0);
  auto x = h.view({rows, history, kMarkers, 3});  // X[c, n, τ] = H[3n + c, τ]
  for (auto& block : blocks) x = block->forward(x);
  auto xt = x.permute({0, 2, 3, 1}).reshape({rows * kMarkers, channels, history});
  return readout->forward(xt).view({rows, kMarkers * channels});
}

}  // namespace flow::train
