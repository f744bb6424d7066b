#include "flow/model/layers/lstm.h"

#include <cassert>

namespace flow {

Lstm make_lstm(int inputs, int hidden) {
  Lstm layer;
  layer.inputs = inputs;
  layer.hidden = hidden;
  layer.weight = Eigen::MatrixXf::Zero(4 * hidden, inputs + hidden);
  layer.bias_ih = layer.bias_hh = Eigen::VectorXf::Zero(4 * hidden);
  layer.scales = Eigen::MatrixXf::Ones(4 * hidden, 2);
  prepare(layer);
  return layer;
}

void prepare(Lstm& layer) {
  layer.bias = layer.bias_ih + layer.bias_hh;
  layer.packed = prepare_half(layer.weight, layer.format == WeightFormat::F16);
  layer.packed8 =
      layer.format == WeightFormat::I8 ? pack_int8(layer.weight, {0, layer.inputs}, layer.scales) : Int8Matrix{};
}

void set_format(Lstm& layer, WeightFormat format) {
  layer.format = format;
  if (format == WeightFormat::I8) {
    quantize_rows(layer.weight.leftCols(layer.inputs), layer.scales.col(0));
    quantize_rows(layer.weight.rightCols(layer.hidden), layer.scales.col(1));
  }
  prepare(layer);
}

void list_parameters(Lstm& layer, const std::string& prefix, Parameters& out) {
  const int64_t rows = 4 * layer.hidden, e = layer.inputs, h = layer.hidden;
  assert(layer.scales.rows() == rows && layer.scales.cols() == 2);
  float* scales = layer.scales.data();
  out.push_back({prefix + ".weight_ih_l0", {rows, e}, {1, rows}, layer.weight.data(), &layer.format, scales});
  out.push_back(
      {prefix + ".weight_hh_l0", {rows, h}, {1, rows}, layer.weight.data() + rows * e, &layer.format, scales + rows});
  out.push_back(contiguous_view(prefix + ".bias_ih_l0", {rows}, layer.bias_ih.data()));
  out.push_back(contiguous_view(prefix + ".bias_hh_l0", {rows}, layer.bias_hh.data()));
}

LstmState make_lstm_state(const Lstm& layer, int batch) {
  return {Eigen::MatrixXf::Zero(layer.hidden, batch), Eigen::MatrixXf::Zero(layer.hidden, batch)};
}

void reset(LstmState& state) {
  state.h.setZero();
  state.c.setZero();
}

void multiply(const Lstm& layer, const Eigen::Ref<const Eigen::MatrixXf>& input, Eigen::Ref<Eigen::MatrixXf> gates) {
  if (input.cols() == 1 && !layer.packed8.empty())
    multiply(layer.packed8, input.data(), gates.data());
  else if (input.cols() == 1 && !layer.packed.empty())
    multiply(layer.packed, input.data(), gates.data());
  else
    gates.noalias() = layer.weight * input;
}

void forward(const Lstm& layer, Eigen::Ref<Eigen::MatrixXf> input, Eigen::Ref<Eigen::MatrixXf> gates,
             LstmState& state) {
  const int H = layer.hidden;
  assert(input.rows() == layer.inputs + H && gates.rows() == 4 * H && state.h.cols() == input.cols());
  input.bottomRows(H) = state.h;
  multiply(layer, input, gates);
  gates.colwise() += layer.bias;
  // sigmoid(x) = (1 + tanh(x / 2)) / 2 uses Eigen's vectorized tanh.
  auto sigmoid = [](auto&& a) { return 0.5f * (0.5f * a).tanh() + 0.5f; };
  auto i = gates.topRows(H).array(), f = gates.middleRows(H, H).array();
  auto g = gates.middleRows(2 * H, H).array(), o = gates.bottomRows(H).array();
  state.c.array() = sigmoid(f) * state.c.array() + sigmoid(i) * g.tanh();
  state.h.array() = sigmoid(o) * state.c.array().tanh();
}

}  // namespace flow
