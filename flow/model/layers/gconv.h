// gconv.h — ST-GCN's spatial graph convolution over the 21-node skeleton (docs/model.md):
//   Y = sum_p W_p X (A_p ⊙ M_p) + bias 1ᵀ,   X: C_in x N, one block of N columns per frame.
// A_p ⊙ M_p keeps A_p's sparsity (61 non-zeros over the 3 parts of the skeleton's partition), so the
// node mixing is a short edge list. Each output column is finished in one go: its stacked
// aggregation [X Â_0; X Â_1; X Â_2] (P C_in floats) is built on the stack, then mixed by
// [W_0 W_1 ... W_{P-1}]. The sizes are tiny (C of 1-16), so compile-time channel counts and no
// per-call GEMM set-up beat a general matrix product here, at B = 1 and batched alike.
#pragma once
#include "flow/model/layers/parameter.h"
#include "flow/model/layers/small_matvec.h"
#include "flow/motion/graph.h"

#include <Eigen/Core>

#include <vector>

namespace flow {

constexpr int kMaxGraphChannels = kMaxSmallRows;  // per node, in or out: bounds the kernels' stack buffers
constexpr int kMaxGraphParts = 4;

struct GraphEdge {
  int part, from, to;  // Â_part(from, to): carries node `from`'s features into node `to`
  float weight;        // A_p(from, to) * M_p(from, to)
};

struct GConv {
  int inputs = 0, outputs = 0, parts = 0, nodes = 0;
  Eigen::MatrixXf weight;      // C_out x (P * C_in): [W_0 W_1 ... W_{P-1}]
  Eigen::VectorXf bias;        // C_out
  Eigen::VectorXf importance;  // [P, N, N] in C order: the learnable edge importance M
  // Derived by prepare() from A and M: the edges sorted by (to, part); those of target n and part p
  // are edges[groups[n P + p] .. groups[n P + p + 1]).
  std::vector<GraphEdge> edges;
  std::vector<int> groups;
};

enum class Activation { None, Relu };

// Zero weights, importance ones. Throws flow::Error for channel or part counts beyond the kernels'.
GConv make_gconv(int inputs, int outputs, int parts, int nodes);
void prepare(GConv& layer, const Partition& partition);  // A_p: P matrices N x N
void list_parameters(GConv& layer, const std::string& prefix, Parameters& out);

// x: C_in x (N * frames) -> y: C_out x (N * frames), then the activation. y must not alias x.
void forward(const GConv& layer, const Eigen::Ref<const Eigen::MatrixXf>& x, Eigen::Ref<Eigen::MatrixXf> y,
             Activation activation = Activation::None);

}  // namespace flow
