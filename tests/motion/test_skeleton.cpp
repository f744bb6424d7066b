// test_skeleton.cpp — the 21-marker layout: order, parents, bones and mirror pairs.
#include "flow/motion/skeleton.h"

#include <catch2/catch.hpp>

#include <set>
#include <string>

using namespace flow;

TEST_CASE("markers are in the Edinburgh/MoGlow order with the documented parents", "[skeleton]") {
  CHECK(kMarkerNames[Hip] == "Hip");
  CHECK(kMarkerNames[LHeel] == "LHeel");
  CHECK(kMarkerNames[RHandIndex] == "RHandIndex");
  CHECK(kParents ==
        std::array<int, kMarkers>{-1, 0, 1, 2, 3, 0, 5, 6, 7, 0, 9, 10, 11, 11, 13, 14, 15, 11, 17, 18, 19});
  CHECK(kParents[0] == -1);
  for (int j = 1; j < kMarkers; ++j) CHECK((kParents[j] >= 0 && kParents[j] < j));
  CHECK(std::set<std::string_view>(kMarkerNames.begin(), kMarkerNames.end()).size() == kMarkers);
}

TEST_CASE("bones join each marker to its parent", "[skeleton]") {
  CHECK(kBones == 20);
  CHECK(bone_child(0) == LHipJoint);
  CHECK(bone_parent(0) == Hip);
  CHECK(bone_child(kBones - 1) == RHandIndex);
  CHECK(bone_parent(kBones - 1) == RHand);
  CHECK(bone_parent(Head - 1) == Neck);
}

TEST_CASE("name lookup", "[skeleton]") {
  for (int j = 0; j < kMarkers; ++j) CHECK(marker_index(kMarkerNames[j]) == j);
  CHECK_FALSE(marker_index("LeftFoot").has_value());
  CHECK_FALSE(marker_index("hip").has_value());
}

TEST_CASE("the mirror swaps left and right and respects the tree", "[skeleton]") {
  for (int j = 0; j < kMarkers; ++j) {
    CHECK(kMirror[kMirror[j]] == j);
    const std::string name(kMarkerNames[j]), image(kMarkerNames[kMirror[j]]);
    if (name[0] == 'L' && name != "LowerBack")
      CHECK(image == "R" + name.substr(1));
    else if (name[0] == 'R')
      CHECK(image == "L" + name.substr(1));
    else
      CHECK(kMirror[j] == j);
    if (j > 0) CHECK(kParents[kMirror[j]] == kMirror[kParents[j]]);
  }
}
