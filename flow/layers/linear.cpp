#include "flow/layers/linear.h"

namespace flow {

Linear make_linear(int inputs, int outputs) {
  return {Eigen::MatrixXf::Zero(outputs, inputs), Eigen::VectorXf::Zero(outputs)};
}

void list_parameters(Linear& layer, const std::string& prefix, Parameters& out) {
  const int64_t rows = layer.weight.rows(), cols = layer.weight.cols();
  out.push_back({prefix + ".weight", {rows, cols}, {1, rows}, layer.weight.data()});
  out.push_back(contiguous_view(prefix + ".bias", {rows}, layer.bias.data()));
}

void forward(const Linear& layer, const Eigen::Ref<const Eigen::MatrixXf>& x, Eigen::Ref<Eigen::MatrixXf> y) {
  y.noalias() = layer.weight * x;
  y.colwise() += layer.bias;
}

}  // namespace flow
