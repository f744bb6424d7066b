// test_graph.cpp — adjacency, hop distances and ST-GCN partitions against hand-computed cases.
#include "flow/core/error.h"
#include "flow/motion/graph.h"

#include <catch2/catch.hpp>

using namespace flow;

namespace {

const Parents kChain3 = {-1, 0, 1};     // 0 - 1 - 2
const Parents kChain4 = {-1, 0, 1, 2};  // 0 - 1 - 2 - 3

Eigen::MatrixXf sum(const Partition& parts) {
  Eigen::MatrixXf total = Eigen::MatrixXf::Zero(parts[0].rows(), parts[0].cols());
  for (const auto& p : parts) total += p;
  return total;
}

}  // namespace

TEST_CASE("adjacency of a three-node chain, with and without self-loops", "[graph]") {
  Eigen::Matrix3f expected;
  expected << 0, 1, 0, 1, 0, 1, 0, 1, 0;
  CHECK(adjacency(kChain3, false) == expected);
  CHECK(adjacency(kChain3, true) == expected + Eigen::Matrix3f::Identity());
}

TEST_CASE("the skeleton graph has the 20 bones as symmetric edges", "[graph]") {
  const Eigen::MatrixXf a = adjacency();
  REQUIRE(a.rows() == kMarkers);
  CHECK(a.sum() == 2 * kBones);
  CHECK(a == a.transpose());
  CHECK(a.diagonal().isZero());
  for (int b = 0; b < kBones; ++b) CHECK(a(bone_child(b), bone_parent(b)) == 1.0f);
  CHECK(a(LHand, LHandIndex) == 1.0f);
  CHECK(a(LHand, RHand) == 0.0f);
}

TEST_CASE("hop distances, limited by max_hop", "[graph]") {
  Eigen::Matrix3i expected;
  expected << 0, 1, 2, 1, 0, 1, 2, 1, 0;
  CHECK(hop_distances(kChain3) == expected);
  const Eigen::MatrixXi near = hop_distances(kChain3, 1);
  CHECK(near(0, 2) == kFarHops);
  CHECK(near(0, 1) == 1);

  const Eigen::MatrixXi hops = hop_distances();
  CHECK(hops(LToe, Hip) == 4);
  CHECK(hops(LHandIndex, RHandIndex) == 8);  // hand-index, hand, elbow, shoulder, neck and back
  CHECK(hops(Head, Hip) == 4);
}

TEST_CASE("normalize_digraph divides every column by its sum", "[graph]") {
  Eigen::Matrix3f a;
  a << 1, 1, 0, 1, 1, 0, 0, 2, 0;
  Eigen::Matrix3f expected;
  expected << 0.5f, 0.25f, 0, 0.5f, 0.25f, 0, 0, 0.5f, 0;  // zero column stays zero
  CHECK(normalize_digraph(a).isApprox(expected));
}

TEST_CASE("partitions of a three-node chain by hand", "[graph]") {
  const float h = 0.5f, t = 1.0f / 3.0f;
  Eigen::Matrix3f self, inward, outward;
  self << h, 0, 0, 0, t, 0, 0, 0, h;
  inward << 0, 0, 0, h, 0, 0, 0, t, 0;   // A[v][w]: v farther from the centre than w
  outward << 0, t, 0, 0, 0, h, 0, 0, 0;  // v nearer the centre

  const Partition uniform = uniform_partition(kChain3);
  REQUIRE(uniform.size() == 1);
  CHECK(uniform[0].isApprox(self + inward + outward));

  const Partition distance = distance_partition(kChain3);
  REQUIRE(distance.size() == 2);
  CHECK(distance[0].isApprox(self));
  CHECK(distance[1].isApprox(inward + outward));

  const Partition spatial = spatial_partition(kChain3, 0);
  REQUIRE(spatial.size() == 3);
  CHECK(spatial[0].isApprox(self));
  CHECK(spatial[1].isApprox(inward));
  CHECK(spatial[2].isApprox(outward));

  // Centre at the middle node: both ends flow inward into it, and out of it.
  const Partition mid = spatial_partition(kChain3, 1);
  CHECK(mid[1](0, 1) == Approx(t));
  CHECK(mid[1](2, 1) == Approx(t));
  CHECK(mid[2](1, 0) == Approx(h));
  CHECK(mid[2](1, 2) == Approx(h));
}

TEST_CASE("uniform partition with two hops on a chain of three", "[graph]") {
  const Partition u = uniform_partition(kChain3, 2);
  CHECK(u[0].isApprox(Eigen::Matrix3f::Constant(1.0f / 3.0f)));
  CHECK(distance_partition(kChain3, 2).size() == 3);
  CHECK(spatial_partition(kChain3, 0, 2).size() == 5);
}

TEST_CASE("ST-GCN's max_hop-limited centre distance is available as the reference quirk", "[graph]") {
  // Nodes 2 and 3 are both beyond one hop of the centre: the reference code treats them as equally far.
  const Partition exact = spatial_partition(kChain4, 0, 1, false);
  const Partition quirk = spatial_partition(kChain4, 0, 1, true);
  CHECK(exact[1](3, 2) > 0);  // 3 -> 2 flows toward the centre
  CHECK(exact[1](2, 3) == 0);
  CHECK(exact[2](2, 3) > 0);  // 2 -> 3 flows away
  CHECK(quirk[1](3, 2) > 0);
  CHECK(quirk[1](2, 3) > 0);  // both directions centripetal
  CHECK(quirk[2](2, 3) == 0);
  CHECK(sum(exact).isApprox(sum(quirk)));
}

TEST_CASE("skeleton partitions: column sums, symmetry and the spatial split", "[graph]") {
  const Partition uniform = uniform_partition();
  const Partition distance = distance_partition();
  const Partition spatial = spatial_partition();
  REQUIRE(spatial.size() == 3);
  for (const auto& parts : {uniform, distance, spatial}) {
    const Eigen::MatrixXf total = sum(parts);
    CHECK(total.colwise().sum().isApprox(Eigen::RowVectorXf::Ones(kMarkers)));
    CHECK(total.isApprox(uniform[0]));
    for (const auto& p : parts) CHECK(p.minCoeff() >= 0.0f);
  }
  // The normalized matrix scales each column by its degree, so only its pattern is symmetric.
  const Eigen::MatrixXf pattern = (uniform[0].array() > 0).cast<float>().matrix();
  CHECK(pattern == pattern.transpose());
  CHECK(pattern == adjacency(skeleton_parents(), true));
  CHECK(spatial[0].isApprox(distance[0]));
  CHECK((spatial[1] + spatial[2]).isApprox(distance[1]));
  // Every bone appears once inward (child -> parent, toward the Hip) and once outward.
  for (int b = 0; b < kBones; ++b) {
    CHECK(spatial[1](bone_child(b), bone_parent(b)) > 0);
    CHECK(spatial[2](bone_parent(b), bone_child(b)) > 0);
    CHECK(spatial[1](bone_parent(b), bone_child(b)) == 0);
  }
  // Column of the Neck: itself, Spine, Head and both shoulders: 5 entries of 1/5.
  CHECK(uniform[0].col(Neck).sum() == Approx(1.0f));
  CHECK(uniform[0](Head, Neck) == Approx(0.2f));
}

TEST_CASE("malformed parent arrays and centres are errors", "[graph]") {
  CHECK_THROWS_AS(adjacency({}), Error);
  CHECK_THROWS_AS(adjacency({-1, 5}), Error);
  CHECK_THROWS_AS(adjacency({-1, 1}), Error);
  CHECK_THROWS_AS(spatial_partition(kChain3, 3), Error);
}
