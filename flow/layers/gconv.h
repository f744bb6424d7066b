// gconv.h — ST-GCN's spatial graph convolution over the 21-node skeleton (docs/model.md):
//   Y = sum_p W_p X (A_p ⊙ M_p) + bias 1ᵀ,   X: C_in x N, one block of N columns per frame.
// A_p ⊙ M_p keeps A_p's sparsity (61 non-zeros over the 3 parts of the skeleton's partition), so the
// node mixing is a short edge list, and the channel mixing is one matrix product over all frames
// with the partitions stacked: Y = [W_0 W_1 W_2] [X Â_0; X Â_1; X Â_2].
#pragma once
#include "flow/graph.h"
#include "flow/layers/parameter.h"

#include <Eigen/Core>

#include <vector>

namespace flow {

struct GraphEdge {
  int part, from, to;  // Â_part(from, to): carries node `from`'s features into node `to`
  float weight;        // A_p(from, to) * M_p(from, to)
};

struct GConv {
  int inputs = 0, outputs = 0, parts = 0, nodes = 0;
  Eigen::MatrixXf weight;       // C_out x (P * C_in): [W_0 W_1 ... W_{P-1}]
  Eigen::VectorXf bias;         // C_out
  Eigen::VectorXf importance;   // [P, N, N] in C order: the learnable edge importance M
  std::vector<GraphEdge> edges; // derived by prepare() from A and M
};

GConv make_gconv(int inputs, int outputs, int parts, int nodes);  // zero weights, importance ones
void prepare(GConv& layer, const Partition& partition);           // A_p: P matrices N x N
void list_parameters(GConv& layer, const std::string& prefix, Parameters& out);

// x: C_in x (N * frames); mixed: (P * C_in) x (N * frames) scratch; y: C_out x (N * frames).
void forward(const GConv& layer, const Eigen::Ref<const Eigen::MatrixXf>& x, Eigen::Ref<Eigen::MatrixXf> mixed,
             Eigen::Ref<Eigen::MatrixXf> y);

}  // namespace flow
