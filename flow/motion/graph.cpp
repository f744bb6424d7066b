// graph.cpp — skeleton adjacency, hop distances and ST-GCN partitions (see graph.h).
#include "flow/motion/graph.h"

#include "flow/core/error.h"

#include <deque>
#include <string>

namespace flow {
namespace {

void check_parents(const Parents& parents) {
  const int n = static_cast<int>(parents.size());
  if (n == 0) throw Error("graph: empty parent array");
  for (int j = 0; j < n; ++j) {
    const int p = parents[j];
    if (p < -1 || p >= n || p == j)
      throw Error("graph: node " + std::to_string(j) + " has invalid parent " + std::to_string(p));
  }
}

void check_node(int node, int n, const char* what) {
  if (node < 0 || node >= n) throw Error(std::string("graph: ") + what + " " + std::to_string(node) + " is not a node");
}

// Pairs within max_hop hops, self-loops included: the matrix ST-GCN normalizes.
Eigen::MatrixXf reachable_within(const Eigen::MatrixXi& hops, int max_hop) {
  return (hops.array() <= max_hop).cast<float>().matrix();
}

}  // namespace

Parents skeleton_parents() { return Parents(kParents.begin(), kParents.end()); }

Eigen::MatrixXf adjacency(const Parents& parents, bool self_loops) {
  check_parents(parents);
  const int n = static_cast<int>(parents.size());
  Eigen::MatrixXf a = Eigen::MatrixXf::Zero(n, n);
  for (int j = 0; j < n; ++j)
    if (parents[j] >= 0) a(j, parents[j]) = a(parents[j], j) = 1.0f;
  if (self_loops) a.diagonal().setOnes();
  return a;
}

Eigen::MatrixXi hop_distances(const Parents& parents, int max_hop) {
  const Eigen::MatrixXf a = adjacency(parents, false);
  const int n = static_cast<int>(a.rows());
  Eigen::MatrixXi hops = Eigen::MatrixXi::Constant(n, n, kFarHops);
  for (int source = 0; source < n; ++source) {  // breadth-first from every node; trees are small
    std::deque<int> queue{source};
    hops(source, source) = 0;
    while (!queue.empty()) {
      const int v = queue.front();
      queue.pop_front();
      if (hops(source, v) >= max_hop) continue;
      for (int w = 0; w < n; ++w)
        if (a(v, w) != 0 && hops(source, w) == kFarHops) {
          hops(source, w) = hops(source, v) + 1;
          queue.push_back(w);
        }
    }
  }
  return hops;
}

Eigen::MatrixXf normalize_digraph(const Eigen::MatrixXf& a) {
  Eigen::MatrixXf ad = a;
  for (int w = 0; w < a.cols(); ++w) {
    const float degree = a.col(w).sum();
    if (degree > 0) ad.col(w) /= degree;
  }
  return ad;
}

Partition uniform_partition(const Parents& parents, int max_hop) {
  return {normalize_digraph(reachable_within(hop_distances(parents, max_hop), max_hop))};
}

Partition distance_partition(const Parents& parents, int max_hop) {
  const Eigen::MatrixXi hops = hop_distances(parents, max_hop);
  const Eigen::MatrixXf normalized = normalize_digraph(reachable_within(hops, max_hop));
  Partition parts;
  for (int d = 0; d <= max_hop; ++d) parts.push_back((hops.array() == d).select(normalized, 0.0f));
  return parts;
}

Partition spatial_partition(const Parents& parents, int center, int max_hop, bool reference_quirk) {
  const Eigen::MatrixXi hops = hop_distances(parents, max_hop);
  const int n = static_cast<int>(hops.rows());
  check_node(center, n, "centre");
  const Eigen::MatrixXf normalized = normalize_digraph(reachable_within(hops, max_hop));
  const Eigen::MatrixXi to_center = reference_quirk ? hops : hop_distances(parents);

  Partition parts;
  for (int d = 0; d <= max_hop; ++d) {
    Eigen::MatrixXf inward = Eigen::MatrixXf::Zero(n, n), outward = Eigen::MatrixXf::Zero(n, n);
    for (int v = 0; v < n; ++v)
      for (int w = 0; w < n; ++w) {
        if (hops(v, w) != d) continue;
        const bool v_nearer = to_center(v, center) < to_center(w, center);
        (v_nearer ? outward : inward)(v, w) = normalized(v, w);
      }
    parts.push_back(inward);  // d = 0: self (every pair is "equally far")
    if (d > 0) parts.push_back(outward);
  }
  return parts;
}

}  // namespace flow
