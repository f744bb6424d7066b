#include "trainer/coupling.h"

#include "flow/model/contract.h"

namespace flow::train {

CouplingLayout coupling_layout(int64_t nodes, int64_t channels, int step) {
  return {nodes, channels, coupling_c1(int(channels), step)};
}

std::pair<torch::Tensor, torch::Tensor> split_channels(const torch::Tensor& x, const CouplingLayout& layout) {
  auto rows = x.size(0);
  auto nodes = x.view({rows, layout.nodes, layout.channels});
  auto b1 = nodes.narrow(2, 0, layout.c1).reshape({rows, layout.nodes * layout.c1});
  auto b2 = nodes.narrow(2, layout.c1, layout.c2()).reshape({rows, layout.nodes * layout.c2()});
  return {b1, b2};
}

torch::Tensor merge_channels(const torch::Tensor& b1, const torch::Tensor& b2, const CouplingLayout& layout) {
  auto rows = b1.size(0);
  auto merged = torch::cat({b1.view({rows, layout.nodes, layout.c1}), b2.view({rows, layout.nodes, layout.c2()})}, 2);
  return merged.view({rows, layout.nodes * layout.channels});
}

AffineParams affine_params(const torch::Tensor& h, const CouplingLayout& layout) {
  auto n = layout.nodes * layout.c2();
  return {torch::sigmoid(h.narrow(1, 0, n) + 2.0) + 1e-6, h.narrow(1, n, n)};
}

}  // namespace flow::train
