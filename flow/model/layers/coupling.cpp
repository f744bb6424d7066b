#include "flow/model/layers/coupling.h"

#include "flow/model/contract.h"

#include <cassert>

namespace flow {
namespace {

constexpr float kScaleEpsilon = 1e-6f;

using ChannelView = Eigen::Map<Eigen::MatrixXf>;  // C x N: one column's nodes
using ConstChannelView = Eigen::Map<const Eigen::MatrixXf>;

// The scale s = sigmoid(raw + 2) + eps, written into `scale` (c2 x N); returns Σ log s.
float coupling_scale(const ConstChannelView& raw, Eigen::Ref<Eigen::MatrixXf> scale) {
  scale.array() = 0.5f * (0.5f * (raw.array() + 2.0f)).tanh() + (0.5f + kScaleEpsilon);
  return scale.array().log().sum();
}

}  // namespace

Coupling make_coupling(int nodes, int channels, int step) {
  Coupling layer;
  layer.nodes = nodes;
  layer.channels = channels;
  layer.c1 = coupling_c1(channels, step);
  layer.c2 = channels - layer.c1;
  return layer;
}

void pass_through_part(const Coupling& layer, const Eigen::Ref<const Eigen::MatrixXf>& x,
                       Eigen::Ref<Eigen::MatrixXf> b1) {
  const int N = layer.nodes, C = layer.channels;
  for (Eigen::Index j = 0; j < x.cols(); ++j)
    ChannelView(b1.col(j).data(), layer.c1, N) = ConstChannelView(x.col(j).data(), C, N).topRows(layer.c1);
}

void forward(const Coupling& layer, const Eigen::Ref<const Eigen::MatrixXf>& h, Eigen::Ref<Eigen::MatrixXf> x,
             Eigen::Ref<Eigen::VectorXf> logdet) {
  const int N = layer.nodes, C = layer.channels, c2 = layer.c2;
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, 0, 64, 32> scale(c2, N);  // on the stack
  assert(c2 <= 64 && N <= 32);
  for (Eigen::Index j = 0; j < x.cols(); ++j) {
    const ConstChannelView raw(h.col(j).data(), c2, N), bias(h.col(j).data() + N * c2, c2, N);
    logdet[j] += coupling_scale(raw, scale);
    auto x2 = ChannelView(x.col(j).data(), C, N).bottomRows(c2);
    x2.array() = (x2.array() + bias.array()) * scale.array();
  }
}

void inverse(const Coupling& layer, const Eigen::Ref<const Eigen::MatrixXf>& h, Eigen::Ref<Eigen::MatrixXf> y,
             Eigen::Ref<Eigen::VectorXf> logdet) {
  const int N = layer.nodes, C = layer.channels, c2 = layer.c2;
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, 0, 64, 32> scale(c2, N);
  assert(c2 <= 64 && N <= 32);
  for (Eigen::Index j = 0; j < y.cols(); ++j) {
    const ConstChannelView raw(h.col(j).data(), c2, N), bias(h.col(j).data() + N * c2, c2, N);
    logdet[j] += coupling_scale(raw, scale);
    auto y2 = ChannelView(y.col(j).data(), C, N).bottomRows(c2);
    y2.array() = y2.array() / scale.array() - bias.array();
  }
}

}  // namespace flow
