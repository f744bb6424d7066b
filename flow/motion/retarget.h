// retarget.h — from a BVH skeleton to the 21 flowstep markers (skeleton.h), in metres, Y up.
//
// A JointMap names the BVH joint that each marker sits on, and the scale from file units to metres.
// Built in: the Bandai Namco dataset-2 skeleton (cm), the CMU cgspeed MotionBuilder naming
// (02_01.bvh) and the cgspeed 3ds Max naming (131_*.bvh), both in CMU units (x 0.056444).
// And "flowstep": the markers' own names in cm, as clip_export.h writes them.
// detect_joint_map picks the built-in whose joints all exist in the file. Markers mapped to no joint
// (the hand-index markers, which Bandai lacks) are synthesized: the hand extended along the
// elbow->hand direction by hand_index_extension_m.
// User maps are JSON: {"Hip": "Hips", "LKnee": "LeftLeg", ..., "scale": 0.01,
// "hand_index_extension_m": 0.08}; LHandIndex/RHandIndex may be left out, every other marker is required.
#pragma once
#include "flow/io/bvh.h"
#include "flow/motion/clip.h"

#include <array>
#include <optional>
#include <string>

namespace flow {

struct JointMap {
  std::string name;                          // "bandai", "cmu-motionbuilder", "cmu-3dsmax", "flowstep", or a file
  std::array<std::string, kMarkers> joints;  // BVH joint per marker; empty = synthesize (hand index)
  double scale = 1.0;                        // file units to metres
  double hand_index_extension_m = 0.08;
};

JointMap builtin_joint_map(const std::string& name);     // Error for an unknown name
std::optional<JointMap> detect_joint_map(const Bvh& bvh);
JointMap read_joint_map(const std::string& json_path);

// Resamples to fps (<= 0 keeps the file's rate; see resample.h) and places the markers. No controls.
Clip retarget(const Bvh& bvh, const JointMap& map, double fps);

}  // namespace flow
