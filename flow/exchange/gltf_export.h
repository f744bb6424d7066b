// gltf_export.h — a clip out to Blender, game engines and viewers as glTF 2.0 (.gltf: JSON with the
// buffer embedded; .glb: binary), through tinygltf (Debian's libtinygltf-dev).
//
// What the file holds, in metres, Y up (glTF's own convention):
//   - the skeleton as a skin: one node per joint of the clip's fitted BVH (clip_export.h: a joint per
//     marker, named like it, rotations fitted to the markers), at rest in the BVH's T-pose, with
//     inverse bind matrices of that pose;
//   - a mesh bound to it: a capsule along each bone, every vertex weighted fully to the bone's parent
//     joint (the joint that turns it);
//   - the take as one animation, "take": per joint a rotation channel, the root's translation too,
//     one key per frame at the clip's own rate (frame t at t / fps seconds), linear;
//   - optionally (markers) the 21 markers as empty nodes "marker_<Name>" animated in world space; a
//     marker's gap (Clip::unseen) is a scale of 0 on those frames (step), so a gap stays a gap.
// write_bvh_gltf does the same for any BVH (a user's rig after retargeting, rig.h), in its units
// times metres_per_unit. Writes are atomic; failures throw flow::Error naming the path.
#pragma once
#include "flow/io/bvh.h"
#include "flow/motion/clip.h"

#include <string>

namespace flow {

struct GltfOptions {
  bool markers = false;    // also the markers as animated empties
  bool fill_gaps = false;  // a clip with gaps: the skeleton follows the placeholders (else refused, as BVH)
};

void write_clip_gltf(const std::string& path, const Clip& clip, const GltfOptions& options = GltfOptions());
// `clip` (may be null) supplies the marker empties when options.markers.
void write_bvh_gltf(const std::string& path, const Bvh& bvh, double metres_per_unit, const Clip* clip,
                    const GltfOptions& options = GltfOptions());

}  // namespace flow
