// clip_io.h — load any supported motion file as a world-space Clip, and save clips.
//
// Supported inputs (chosen by extension): .bvh (retargeted to the 21 markers, see retarget.h) and
// .npz (flowstep clips with `markers` (T,21,3) or (T,63), `controls` (T,3), `fps`; or the
// Edinburgh/MoGlow format with `clips` (N,T,66): 63 marker coordinates then 3 controls).
#pragma once
#include "flow/motion/clip.h"

#include <string>
#include <vector>

namespace flow {

struct LoadOptions {
  float fps = 20.0f;          // resample to this rate; <= 0 keeps the file's rate
  std::string joint_map;      // optional JSON joint map for BVH skeletons not recognized built-in
  int clip_index = 0;         // which clip of a multi-clip (Edinburgh) file
};

Clip load_clip(const std::string& path, const LoadOptions& options = {});

// Writes markers (T,21,3) f32, controls (T,3) f32 (computed from the markers when the clip has
// none), fps (f32 scalar), plus any extra arrays given, atomically.
void save_clip_npz(const std::string& path, const Clip& clip);

}  // namespace flow
