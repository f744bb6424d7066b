// invconv.h — Glow's invertible 1x1 convolution, LU-parametrized:
//   W = P * L * (U + diag(sign_s * exp(log_s))),  L unit lower, U strictly upper (docs/model.md).
// It mixes the C channels of every node with the same W (MG: one node of 63 channels).
#pragma once
#include "flow/model/layers/parameter.h"

#include <Eigen/Core>

namespace flow {

struct InvConv {
  Eigen::MatrixXf P, L, U;        // [C, C]; only the strict triangles of L and U are used
  Eigen::VectorXf log_s, sign_s;  // [C]
  Eigen::MatrixXf W, W_inverse;   // derived by prepare() (in double, then rounded)
  float logdet_per_node = 0;      // sum(log_s)
};

InvConv make_invconv(int channels);  // the identity
void prepare(InvConv& layer);        // throws flow::Error if P is not a permutation
void list_parameters(InvConv& layer, const std::string& prefix, Parameters& out);

// x and y are C x (nodes * batch) views (node-major features); out of place.
void forward(const InvConv& layer, const Eigen::Ref<const Eigen::MatrixXf>& x, Eigen::Ref<Eigen::MatrixXf> y);
void inverse(const InvConv& layer, const Eigen::Ref<const Eigen::MatrixXf>& y, Eigen::Ref<Eigen::MatrixXf> x);

}  // namespace flow
