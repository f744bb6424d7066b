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
// "hand_index_extension_m": 0.08, "up": "z"}; LHandIndex/RHandIndex may be left out, every other
// marker is required; "up" ("y", "z" or "auto", the default) says which file axis points up.
// Up axis: Blender's exporter writes Z up. With "auto" the axis is the one along which the head
// stands above the heels (mean over the clip); a Z-up file is turned -90 degrees about x, the
// Blender convention (x, y, z) -> (x, z, -y), so it walks at its true speed and height.
#pragma once
#include "flow/io/bvh.h"
#include "flow/motion/clip.h"

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace flow {

enum class UpAxis { Auto, Y, Z };
const char* up_axis_name(UpAxis up);  // "auto", "y", "z"
std::optional<UpAxis> parse_up_axis(std::string_view name);

struct JointMap {
  std::string name;                          // "bandai", "cmu-motionbuilder", "cmu-3dsmax", "flowstep", or a file
  std::array<std::string, kMarkers> joints;  // BVH joint per marker; empty = synthesize (hand index)
  double scale = 1.0;                        // file units to metres
  double hand_index_extension_m = 0.08;
  UpAxis up = UpAxis::Auto;
};

JointMap builtin_joint_map(const std::string& name);  // Error for an unknown name
std::optional<JointMap> detect_joint_map(const Bvh& bvh);
JointMap read_joint_map(const std::string& json_path);

// Y or Z: the file axis along which the mapped head stands above the mapped heels (never Auto).
UpAxis detect_up_axis(const Bvh& bvh, const JointMap& map);

// Resamples to fps (<= 0 keeps the file's rate; see resample.h) and places the markers, Y up (`up`
// says the file's up axis; Auto takes map.up, then detects). No controls.
Clip retarget(const Bvh& bvh, const JointMap& map, double fps, UpAxis up = UpAxis::Auto);

}  // namespace flow
