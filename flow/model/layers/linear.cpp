#include "flow/model/layers/linear.h"

#include <cassert>

namespace flow {

Linear make_linear(int inputs, int outputs) {
  Linear layer;
  layer.weight = Eigen::MatrixXf::Zero(outputs, inputs);
  layer.bias = Eigen::VectorXf::Zero(outputs);
  return layer;
}

void prepare(Linear& layer) { layer.packed = prepare_half(layer.weight, layer.format == WeightFormat::F16); }

void set_format(Linear& layer, WeightFormat format) {
  assert(format != WeightFormat::I8);
  layer.format = format;
  prepare(layer);
}

void list_parameters(Linear& layer, const std::string& prefix, Parameters& out) {
  const int64_t rows = layer.weight.rows(), cols = layer.weight.cols();
  out.push_back({prefix + ".weight", {rows, cols}, {1, rows}, layer.weight.data(), &layer.format});
  out.push_back(contiguous_view(prefix + ".bias", {rows}, layer.bias.data()));
}

void multiply(const Linear& layer, const Eigen::Ref<const Eigen::MatrixXf>& x, Eigen::Ref<Eigen::MatrixXf> y) {
  if (x.cols() == 1 && !layer.packed.empty())
    multiply(layer.packed, x.data(), y.data());
  else
    y.noalias() = layer.weight * x;
}

void forward(const Linear& layer, const Eigen::Ref<const Eigen::MatrixXf>& x, Eigen::Ref<Eigen::MatrixXf> y) {
  multiply(layer, x, y);
  y.colwise() += layer.bias;
}

}  // namespace flow
