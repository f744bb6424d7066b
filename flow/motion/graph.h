// graph.h — the skeleton as a graph: adjacency, hop distances and ST-GCN's partition strategies.
//
// A graph is given by a parent array (parent[j] = -1 for the root), so small hand-checkable trees can
// be tested; every function has a default of the 21-marker skeleton (skeleton.h), whose 20 bones are
// the undirected edges. Matrices are N x N float.
//
// Partitions follow ST-GCN (Yan et al. 2018, net/utils/graph.py): the adjacency with self-loops (all
// pairs within max_hop hops) is normalized once, A * D^-1 with D the column sums (normalize_digraph),
// and then split into P parts that sum back to it. Convention, as in docs/model.md: Y = X * A_p with
// X (C x N), so A[v][w] carries node v's features into node w and every column of the sum adds to 1.
//   uniform   P = 1: the whole normalized adjacency
//   distance  P = max_hop + 1: part d holds the pairs exactly d hops apart (d = 0: self)
//   spatial   P = 1 + 2 * max_hop (3 for max_hop 1): self; then per hop the centripetal part (input v
//             farther from the centre than output w, or equally far) and the centrifugal part (v nearer)
// Distances to the centre are true graph distances. ST-GCN's code measures them with the same
// max_hop-limited matrix, so every node beyond max_hop of the centre is "equally far" (inf == inf)
// and both directions of its edges land in the centripetal part; `reference_quirk` reproduces that.
#pragma once
#include "flow/motion/skeleton.h"

#include <Eigen/Core>

#include <limits>
#include <vector>

namespace flow {

using Parents = std::vector<int>;
using Partition = std::vector<Eigen::MatrixXf>;  // P matrices, N x N

constexpr int kFarHops = std::numeric_limits<int>::max();  // "more than max_hop hops apart"

Parents skeleton_parents();  // kParents as a Parents array

// 0/1 adjacency of the tree's edges, symmetric; self_loops adds the identity. Throws flow::Error on
// a malformed parent array (a parent out of range or a node its own parent).
Eigen::MatrixXf adjacency(const Parents& parents = skeleton_parents(), bool self_loops = false);

// Graph distance in hops between every pair; kFarHops when more than max_hop (or disconnected).
Eigen::MatrixXi hop_distances(const Parents& parents = skeleton_parents(), int max_hop = kFarHops);

// A * D^-1, D = diag(column sums); an all-zero column stays zero.
Eigen::MatrixXf normalize_digraph(const Eigen::MatrixXf& a);

Partition uniform_partition(const Parents& parents = skeleton_parents(), int max_hop = 1);
Partition distance_partition(const Parents& parents = skeleton_parents(), int max_hop = 1);
Partition spatial_partition(const Parents& parents = skeleton_parents(), int center = Hip, int max_hop = 1,
                            bool reference_quirk = false);

}  // namespace flow
