#include "flow/model/layers/actnorm.h"

namespace flow {

ActNorm make_actnorm(int features) {
  ActNorm layer;
  layer.bias = Eigen::VectorXf::Zero(features);
  layer.logs = Eigen::VectorXf::Zero(features);
  prepare(layer);
  return layer;
}

void prepare(ActNorm& layer) {
  layer.scale = layer.logs.array().exp().matrix();
  layer.logdet = layer.logs.sum();
}

void list_parameters(ActNorm& layer, const std::string& prefix, Parameters& out) {
  const int64_t d = layer.bias.size();
  out.push_back(contiguous_view(prefix + ".bias", {d}, layer.bias.data()));
  out.push_back(contiguous_view(prefix + ".logs", {d}, layer.logs.data()));
}

void forward(const ActNorm& layer, Eigen::Ref<Eigen::MatrixXf> x) {
  x.colwise() += layer.bias;
  x.array().colwise() *= layer.scale.array();
}

void inverse(const ActNorm& layer, Eigen::Ref<Eigen::MatrixXf> y) {
  y.array().colwise() /= layer.scale.array();
  y.colwise() -= layer.bias;
}

}  // namespace flow
