#include "flow/model/layers/invconv.h"

#include "flow/core/error.h"

#include <Eigen/LU>

#include <cmath>

namespace flow {

InvConv make_invconv(int channels) {
  InvConv layer;
  layer.P = Eigen::MatrixXf::Identity(channels, channels);
  layer.L = Eigen::MatrixXf::Zero(channels, channels);
  layer.U = Eigen::MatrixXf::Zero(channels, channels);
  layer.log_s = Eigen::VectorXf::Zero(channels);
  layer.sign_s = Eigen::VectorXf::Ones(channels);
  prepare(layer);
  return layer;
}

void prepare(InvConv& layer) {
  const Eigen::MatrixXd P = layer.P.cast<double>();
  const Eigen::MatrixXd ones = Eigen::MatrixXd::Ones(P.rows(), P.cols());
  if ((P.array() != 0 && P.array() != 1).any() || (P.colwise().sum() - ones.row(0)).cwiseAbs().maxCoeff() > 0 ||
      (P.rowwise().sum() - ones.col(0)).cwiseAbs().maxCoeff() > 0)
    throw Error("invconv: P is not a permutation matrix");
  for (int c = 0; c < layer.sign_s.size(); ++c)
    if (std::abs(layer.sign_s[c]) != 1.0f) throw Error("invconv: sign_s must be +1 or -1");

  Eigen::MatrixXd L = layer.L.cast<double>().triangularView<Eigen::StrictlyLower>();
  L.diagonal().setOnes();
  Eigen::MatrixXd U = layer.U.cast<double>().triangularView<Eigen::StrictlyUpper>();
  U.diagonal() = (layer.sign_s.cast<double>().array() * layer.log_s.cast<double>().array().exp()).matrix();
  const Eigen::MatrixXd W = P * L * U;
  // W^-1 = U^-1 L^-1 P^T, by triangular solves (better conditioned than a general inverse).
  const Eigen::MatrixXd L_inverse_Pt = L.triangularView<Eigen::UnitLower>().solve(P.transpose());
  layer.W = W.cast<float>();
  layer.W_inverse = U.triangularView<Eigen::Upper>().solve(L_inverse_Pt).cast<float>();
  layer.logdet_per_node = float(layer.log_s.cast<double>().sum());
}

void list_parameters(InvConv& layer, const std::string& prefix, Parameters& out) {
  const int64_t c = layer.P.rows();
  // Eigen matrices are column-major: C-order element (r, k) lives at r + c * k.
  out.push_back({prefix + ".P", {c, c}, {1, c}, layer.P.data()});
  out.push_back({prefix + ".L", {c, c}, {1, c}, layer.L.data()});
  out.push_back({prefix + ".U", {c, c}, {1, c}, layer.U.data()});
  out.push_back(contiguous_view(prefix + ".log_s", {c}, layer.log_s.data()));
  out.push_back(contiguous_view(prefix + ".sign_s", {c}, layer.sign_s.data()));
}

void forward(const InvConv& layer, const Eigen::Ref<const Eigen::MatrixXf>& x, Eigen::Ref<Eigen::MatrixXf> y) {
  y.noalias() = layer.W * x;
}

void inverse(const InvConv& layer, const Eigen::Ref<const Eigen::MatrixXf>& y, Eigen::Ref<Eigen::MatrixXf> x) {
  x.noalias() = layer.W_inverse * y;
}

}  // namespace flow
