#include "trainer/gconv.h"

#include "flow/motion/graph.h"

#include <cmath>

namespace flow::train {

torch::Tensor skeleton_partition() {
  const Partition parts = spatial_partition();
  const int64_t p = static_cast<int64_t>(parts.size()), n = kMarkers;
  auto out = torch::empty({p, n, n});
  auto acc = out.accessor<float, 3>();
  for (int64_t k = 0; k < p; ++k)
    for (int64_t v = 0; v < n; ++v)
      for (int64_t w = 0; w < n; ++w) acc[k][v][w] = parts[k](v, w);
  return out;
}

GConvImpl::GConvImpl(int64_t in_channels_, int64_t out_channels_)
    : in_channels(in_channels_), out_channels(out_channels_) {
  auto a = skeleton_partition();
  const int64_t parts = a.size(0), nodes = a.size(1);
  const double bound = 1.0 / std::sqrt(static_cast<double>(in_channels * parts));
  weight = register_parameter("weight", torch::empty({parts, out_channels, in_channels}).uniform_(-bound, bound));
  bias = register_parameter("bias", torch::empty({out_channels}).uniform_(-bound, bound));
  importance = register_parameter("importance", torch::ones({parts, nodes, nodes}));
  adjacency = register_buffer("adjacency", a);
}

// Aggregate over the graph first (cheap: C_in is small at the input), then mix channels:
//   Xa[r, m, p, i] = Σ_n X[r, n, i] Â_p[n, m]         one (R·C_in, N) x (N, P·N) product
//   Y[r, m, o]     = Σ_{p,i} Xa[r, m, p, i] W_p[o, i]   one (R·N, P·C_in) x (P·C_in, C_out) product
torch::Tensor GConvImpl::forward(const torch::Tensor& x) {
  const int64_t rows = x.size(0), nodes = x.size(1), parts = weight.size(0);
  auto a_hat = (adjacency * importance).permute({1, 0, 2}).reshape({nodes, parts * nodes});  // [n, p*N+m]
  auto xt = x.transpose(1, 2).reshape({rows * in_channels, nodes});
  auto xa = xt.matmul(a_hat).view({rows, in_channels, parts, nodes}).permute({0, 3, 2, 1});
  auto w = weight.permute({0, 2, 1}).reshape({parts * in_channels, out_channels});  // [p*C_in+i, o]
  auto y = torch::addmm(bias, xa.reshape({rows * nodes, parts * in_channels}), w);
  return y.view({rows, nodes, out_channels});
}

}  // namespace flow::train
