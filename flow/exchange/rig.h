// rig.h — a take onto the user's own skeleton: their BVH's hierarchy, joint names and bone lengths,
// moving as the take's markers do, feet on the floor.
//
// The rig's joints are found through a joint map (retarget.h: built-in, detected, or the user's
// JSON), the same maps import reads; their OFFSETs are kept exactly, so every bone keeps the rig's
// length. The take is first scaled by the ratio of the rig's leg (hip to heel along its hierarchy)
// to the take's mean leg, so a stride covers the ground it should. Per frame, in hierarchy order,
// each joint turns so that its bones aim at the scaled markers of the mapped joints below them
// (Kabsch over several bones, the shortest swing from its parent's frame for one; a joint with no
// mapped joint below keeps its rest pose). The Hip joint (given position channels; joints above it,
// such as a ground-level root, stay at rest) follows the scaled Hip marker, then moves up or
// down so that the lowest of the rig's feet (its mapped heels and toes) is as high above the floor as
// the take's lowest foot marker, scaled: a planted foot stays on the floor whatever the rig's build.
// A Z-up rig (Blender's exporter) is solved Y up and written back in its own axes. Every joint is
// written with "Zrotation Xrotation Yrotation" channels, the root with positions first; end sites
// stay. Throws flow::Error naming the rig for a map it does not fit or a leg of no length.
#pragma once
#include "flow/exchange/retarget.h"
#include "flow/io/bvh.h"
#include "flow/motion/clip.h"

#include <string>

namespace flow {

struct RigReport {
  std::string map;   // the joint map used
  double scale = 1;  // rig leg / take leg
  UpAxis up = UpAxis::Y;
};

Bvh retarget_onto_rig(const Clip& take, const Bvh& rig, const JointMap& map, UpAxis up = UpAxis::Auto,
                      RigReport* report = nullptr);

// The rig file read with its joint map: `joint_map` (a JSON path) if given, else the built-in that fits.
JointMap rig_joint_map(const Bvh& rig, const std::string& joint_map);

}  // namespace flow
