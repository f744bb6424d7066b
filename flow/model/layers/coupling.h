// coupling.h — the affine coupling of MoGlow (docs/model.md, step 3), parameter-free: the
// conditioning network that produces h = [raw_s, b] lives in the flow step.
//
// Per node the first c1 channels pass through and condition; the other c2 are transformed:
//   y_b2 = (x_b2 + b) ⊙ s,  s = sigmoid(raw_s + 2) + 1e-6,  logdet = Σ log s.
// Features are node-major: a batch is (N * C) x B, i.e. C x (N * B) viewed per channel.
#pragma once
#include <Eigen/Core>

namespace flow {

struct Coupling {
  int nodes = 1, channels = 0;
  int c1 = 0, c2 = 0;  // passed-through and transformed channels per node
};

// The split of step `step`: flow/model/contract.h coupling_c1 (it alternates).
Coupling make_coupling(int nodes, int channels, int step);

// x_b1: the first c1 channels of every node of x ((N*C) x B) into b1 ((N*c1) x B, node-major).
void pass_through_part(const Coupling& layer, const Eigen::Ref<const Eigen::MatrixXf>& x,
                       Eigen::Ref<Eigen::MatrixXf> b1);

// In place on x ((N*C) x B) given h ((2*N*c2) x B); adds each column's Σ log s to logdet (B).
void forward(const Coupling& layer, const Eigen::Ref<const Eigen::MatrixXf>& h, Eigen::Ref<Eigen::MatrixXf> x,
             Eigen::Ref<Eigen::VectorXf> logdet);
// The exact inverse; adds the same Σ log s (the forward log-determinant at this point) to logdet.
void inverse(const Coupling& layer, const Eigen::Ref<const Eigen::MatrixXf>& h, Eigen::Ref<Eigen::MatrixXf> y,
             Eigen::Ref<Eigen::VectorXf> logdet);

}  // namespace flow
