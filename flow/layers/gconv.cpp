#include "flow/layers/gconv.h"

#include "flow/error.h"

#include <algorithm>
#include <cassert>

namespace flow {

GConv make_gconv(int inputs, int outputs, int parts, int nodes) {
  GConv layer;
  layer.inputs = inputs;
  layer.outputs = outputs;
  layer.parts = parts;
  layer.nodes = nodes;
  layer.weight = Eigen::MatrixXf::Zero(outputs, parts * inputs);
  layer.bias = Eigen::VectorXf::Zero(outputs);
  layer.importance = Eigen::VectorXf::Ones(parts * nodes * nodes);
  return layer;
}

void prepare(GConv& layer, const Partition& partition) {
  const int N = layer.nodes;
  if (int(partition.size()) != layer.parts)
    throw Error("gconv: the graph has " + std::to_string(partition.size()) + " partitions, the layer " +
                std::to_string(layer.parts));
  layer.edges.clear();
  for (int p = 0; p < layer.parts; ++p) {
    if (partition[p].rows() != N || partition[p].cols() != N) throw Error("gconv: partition matrix is not N x N");
    for (int to = 0; to < N; ++to)
      for (int from = 0; from < N; ++from)
        if (partition[p](from, to) != 0.0f)
          layer.edges.push_back({p, from, to, partition[p](from, to) * layer.importance[(p * N + from) * N + to]});
  }
  std::stable_sort(layer.edges.begin(), layer.edges.end(),  // write each output column in one go
                   [](const GraphEdge& a, const GraphEdge& b) { return a.to < b.to; });
}

namespace {

// mixed[p C + c, n] = sum over edges (from -> n) of part p of Â_p(from, n) x[c, from], frame by frame.
template <int C>
void aggregate(const GConv& layer, const Eigen::Ref<const Eigen::MatrixXf>& x, Eigen::Ref<Eigen::MatrixXf> mixed,
               Eigen::Index frames) {
  using Channels = Eigen::Matrix<float, C, 1>;
  const Eigen::Index N = layer.nodes, channels = layer.inputs;
  const size_t E = layer.edges.size();
  for (Eigen::Index f = 0; f < frames; ++f)
    for (size_t i = 0; i < E;) {  // edges are sorted by target: sum each target in registers, store once
      const GraphEdge& first = layer.edges[i];
      Channels sum = first.weight * Eigen::Map<const Channels>(x.col(f * N + first.from).data(), channels);
      for (++i; i < E && layer.edges[i].to == first.to && layer.edges[i].part == first.part; ++i)
        sum += layer.edges[i].weight * Eigen::Map<const Channels>(x.col(f * N + layer.edges[i].from).data(), channels);
      Eigen::Map<Channels>(mixed.col(f * N + first.to).data() + first.part * channels, channels) = sum;
    }
}

}  // namespace

void list_parameters(GConv& layer, const std::string& prefix, Parameters& out) {
  const int64_t P = layer.parts, O = layer.outputs, I = layer.inputs, N = layer.nodes;
  // C-order weight (p, o, i) lives at o + O * (p * I + i) of the stacked column-major matrix.
  out.push_back({prefix + ".weight", {P, O, I}, {O * I, 1, O}, layer.weight.data()});
  out.push_back(contiguous_view(prefix + ".bias", {O}, layer.bias.data()));
  out.push_back(contiguous_view(prefix + ".importance", {P, N, N}, layer.importance.data()));
}

void forward(const GConv& layer, const Eigen::Ref<const Eigen::MatrixXf>& x, Eigen::Ref<Eigen::MatrixXf> mixed,
             Eigen::Ref<Eigen::MatrixXf> y) {
  const int N = layer.nodes, C = layer.inputs;
  const Eigen::Index frames = x.cols() / N;
  assert(x.rows() == C && mixed.rows() == layer.parts * C && y.rows() == layer.outputs);
  mixed.setZero();
  switch (C) {  // a compile-time channel count turns each edge into a few straight vector instructions
    case 1: aggregate<1>(layer, x, mixed, frames); break;
    case 2: aggregate<2>(layer, x, mixed, frames); break;
    case 3: aggregate<3>(layer, x, mixed, frames); break;
    case 4: aggregate<4>(layer, x, mixed, frames); break;
    case 8: aggregate<8>(layer, x, mixed, frames); break;
    case 16: aggregate<16>(layer, x, mixed, frames); break;
    default: aggregate<Eigen::Dynamic>(layer, x, mixed, frames); break;
  }
  y.noalias() = layer.weight * mixed;
  y.colwise() += layer.bias;
}

}  // namespace flow
