// skeleton.h — the 21-marker body that every flowstep model speaks (the Edinburgh / MoGlow layout).
//
// A pose is 21 markers x (x, y, z), metres, Y up, stored marker-major: marker j at [3j, 3j+3).
// Contents:  marker indices and names · parents and bones · left/right mirror pairs · name lookup
// The graph (adjacency and ST-GCN partitions) lives in graph.h.
#pragma once
#include <array>
#include <optional>
#include <string_view>

namespace flow {

constexpr int kMarkers = 21;
constexpr int kPoseDim = kMarkers * 3;
constexpr int kBones = kMarkers - 1;  // one bone from each marker to its parent
constexpr int kControlDim = 3;        // forward, sideways, turn

enum Marker : int {
  Hip,
  LHipJoint,
  LKnee,
  LHeel,
  LToe,
  RHipJoint,
  RKnee,
  RHeel,
  RToe,
  LowerBack,
  Spine,
  Neck,
  Head,
  LShoulder,
  LElbow,
  LHand,
  LHandIndex,
  RShoulder,
  RElbow,
  RHand,
  RHandIndex
};

constexpr std::array<std::string_view, kMarkers> kMarkerNames = {
    "Hip",    "LHipJoint", "LKnee",      "LHeel",     "LToe",   "RHipJoint", "RKnee",
    "RHeel",  "RToe",      "LowerBack",  "Spine",     "Neck",   "Head",      "LShoulder",
    "LElbow", "LHand",     "LHandIndex", "RShoulder", "RElbow", "RHand",     "RHandIndex"};

// parent[j] < j for every j > 0, so a forward pass over markers visits parents first.
constexpr std::array<int, kMarkers> kParents = {-1, 0,  1,  2,  3,  0,  5,  6,  7,  0, 9,
                                                10, 11, 11, 13, 14, 15, 11, 17, 18, 19};

// mirror[j]: the marker that j becomes under a left/right swap (centre markers map to themselves).
constexpr std::array<int, kMarkers> kMirror = {0,  5,  6,  7,  8,  1,  2,  3,  4,  9, 10,
                                               11, 12, 17, 18, 19, 20, 13, 14, 15, 16};

// Bone b joins marker b+1 to its parent.
constexpr int bone_child(int bone) { return bone + 1; }
constexpr int bone_parent(int bone) { return kParents[bone + 1]; }

// Marker index by exact name ("LKnee"); nullopt when unknown.
inline std::optional<int> marker_index(std::string_view name) {
  for (int j = 0; j < kMarkers; ++j)
    if (kMarkerNames[j] == name) return j;
  return std::nullopt;
}

}  // namespace flow
