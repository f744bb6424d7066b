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

// One dense product: the partition and the channel weights folded into a single (N·C_in, N·C_out)
// matrix, W[n·C_in + i, m·C_out + o] = Σ_p Â_p[n, m] W_p[o, i], so that
//   Y[r, m·C_out + o] = Σ_{n,i} X[r, n·C_in + i] W[n·C_in + i, m·C_out + o] + bias[o].
// It does ~3× the multiply-adds of aggregating and mixing separately (most of W is zero), but it is
// one well-shaped GEMM on X as stored, with no permuted copies of the (R, N, P, C) intermediate:
// forward + backward over a training batch of STMG's history runs ~4× faster (bench_torch_train).
torch::Tensor GConvImpl::forward(const torch::Tensor& x) {
  const int64_t rows = x.size(0), nodes = x.size(1);
  const auto a_hat = adjacency * importance;  // [p, n, m]
  const auto dense = torch::einsum("pnm,poi->nimo", {a_hat, weight}).reshape({nodes * in_channels, nodes * out_channels});
  const auto y = torch::addmm(bias.repeat({nodes}), x.reshape({rows, nodes * in_channels}), dense);
  return y.view({rows, nodes, out_channels});
}

}  // namespace flow::train
