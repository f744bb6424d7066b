#include "flow/model/layers/gconv.h"

#include "flow/core/error.h"

#include <algorithm>
#include <cassert>

namespace flow {

GConv make_gconv(int inputs, int outputs, int parts, int nodes) {
  if (inputs < 1 || inputs > kMaxGraphChannels || outputs < 1 || outputs > kMaxGraphChannels)
    throw Error("gconv: " + std::to_string(inputs) + " -> " + std::to_string(outputs) + " channels is outside [1, " +
                std::to_string(kMaxGraphChannels) + "]");
  if (parts < 1 || parts > kMaxGraphParts)
    throw Error("gconv: " + std::to_string(parts) + " partitions is outside [1, " + std::to_string(kMaxGraphParts) +
                "]");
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
  const int N = layer.nodes, P = layer.parts;
  if (int(partition.size()) != P)
    throw Error("gconv: the graph has " + std::to_string(partition.size()) + " partitions, the layer " +
                std::to_string(P));
  layer.edges.clear();
  for (int p = 0; p < P; ++p) {
    if (partition[p].rows() != N || partition[p].cols() != N) throw Error("gconv: partition matrix is not N x N");
    for (int to = 0; to < N; ++to)
      for (int from = 0; from < N; ++from)
        if (partition[p](from, to) != 0.0f)
          layer.edges.push_back({p, from, to, partition[p](from, to) * layer.importance[(p * N + from) * N + to]});
  }
  std::stable_sort(layer.edges.begin(), layer.edges.end(),
                   [](const GraphEdge& a, const GraphEdge& b) { return a.to != b.to ? a.to < b.to : a.part < b.part; });
  layer.groups.assign(size_t(N * P + 1), 0);
  for (const GraphEdge& e : layer.edges) ++layer.groups[size_t(e.to * P + e.part + 1)];
  for (size_t g = 1; g < layer.groups.size(); ++g) layer.groups[g] += layer.groups[g - 1];
}

void list_parameters(GConv& layer, const std::string& prefix, Parameters& out) {
  const int64_t P = layer.parts, O = layer.outputs, I = layer.inputs, N = layer.nodes;
  // C-order weight (p, o, i) lives at o + O * (p * I + i) of the stacked column-major matrix.
  out.push_back({prefix + ".weight", {P, O, I}, {O * I, 1, O}, layer.weight.data()});
  out.push_back(contiguous_view(prefix + ".bias", {O}, layer.bias.data()));
  out.push_back(contiguous_view(prefix + ".importance", {P, N, N}, layer.importance.data()));
}

namespace {

// One output column at a time: the node aggregation of every part into `mixed` (stack), then
// y = W mixed + bias as C_out-wide multiply-adds. In and Out are the channel counts when known at
// compile time (each vector then stays in registers), Eigen::Dynamic otherwise.
template <int In, int Out>
void gconv_columns(const GConv& layer, const Eigen::Ref<const Eigen::MatrixXf>& x, Eigen::Ref<Eigen::MatrixXf> y,
                   Activation activation) {
  using InVector = Eigen::Matrix<float, In, 1>;
  const int N = layer.nodes, P = layer.parts, C = layer.inputs, O = layer.outputs, K = P * C;
  const Eigen::Index frames = x.cols() / N;
  alignas(64) float mixed[kMaxGraphParts * kMaxGraphChannels];
  SmallVector<Out> sum(O);
  for (Eigen::Index f = 0; f < frames; ++f) {
    const float* frame = x.col(f * N).data();
    const Eigen::Index stride = x.outerStride();
    for (int n = 0; n < N; ++n) {
      for (int p = 0; p < P; ++p) {
        Eigen::Map<InVector> part(mixed + p * C, C);
        const int begin = layer.groups[size_t(n * P + p)], end = layer.groups[size_t(n * P + p + 1)];
        part.setZero();
        for (int e = begin; e < end; ++e)
          part += layer.edges[size_t(e)].weight *
                  Eigen::Map<const InVector>(frame + layer.edges[size_t(e)].from * stride, C);
      }
      sum = layer.bias;
      multiply_add(layer.weight.data(), O, mixed, K, sum);
      if (activation == Activation::Relu) sum = sum.cwiseMax(0.0f);
      column<Out>(y, f * N + n) = sum;
    }
  }
}

template <int In>
void gconv_dispatch_out(const GConv& layer, const Eigen::Ref<const Eigen::MatrixXf>& x, Eigen::Ref<Eigen::MatrixXf> y,
                        Activation activation) {
  switch (layer.outputs) {
    case 8:
      return gconv_columns<In, 8>(layer, x, y, activation);
    case 16:
      return gconv_columns<In, 16>(layer, x, y, activation);
    default:
      return gconv_columns<In, Eigen::Dynamic>(layer, x, y, activation);
  }
}

}  // namespace

void forward(const GConv& layer, const Eigen::Ref<const Eigen::MatrixXf>& x, Eigen::Ref<Eigen::MatrixXf> y,
             Activation activation) {
  assert(x.rows() == layer.inputs && y.rows() == layer.outputs && y.cols() == x.cols());
  assert(x.cols() % layer.nodes == 0 && int(layer.groups.size()) == layer.nodes * layer.parts + 1);
  switch (layer.inputs) {  // the shipped sizes: S-GCN 1|2 -> 16 -> 16, ST-GCN 3 -> 8 -> 8
    case 1:
      return gconv_dispatch_out<1>(layer, x, y, activation);
    case 2:
      return gconv_dispatch_out<2>(layer, x, y, activation);
    case 3:
      return gconv_dispatch_out<3>(layer, x, y, activation);
    case 8:
      return gconv_dispatch_out<8>(layer, x, y, activation);
    case 16:
      return gconv_dispatch_out<16>(layer, x, y, activation);
    default:
      return gconv_dispatch_out<Eigen::Dynamic>(layer, x, y, activation);
  }
}

}  // namespace flow
