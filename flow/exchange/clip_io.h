// clip_io.h — load any supported motion file as a world-space Clip, and save clips.
//
// Supported inputs (chosen by extension): .bvh (retargeted to the 21 markers, see retarget.h; Y or
// Z up), .npz (flowstep clips with `markers` (T,21,3) or (T,63), `controls` (T,3), `fps`; or the
// Edinburgh/MoGlow format with `clips` (N,T,66): 63 marker coordinates then 3 controls) and .csv
// (the columns `flowstep export` writes, flow/io/csv.h). NaN markers (NPZ) and empty marker cells
// (CSV) are gaps, kept as Clip::unseen (gaps.h); infinity and NaN controls are refused.
//
// Every clip NPZ flowstep writes carries `metadata`: UTF-8 JSON bytes (|u1), read in numpy with
// json.loads(bytes(npz["metadata"])):
//   {"format": "flowstep-clip", "flowstep_version": "0.9.0", "markers_unit": "m", "up": "y",
//    "fps": 20, "controls": ["forward m/frame", "sideways m/frame", "turn rad/frame"],
//    "model": "<file that generated it, or empty>", "feet": "raw" or "cleaned" (foot_cleanup.h)}
#pragma once
#include "flow/exchange/retarget.h"
#include "flow/io/npz.h"
#include "flow/motion/clip.h"

#include <string>
#include <vector>

namespace flow {

struct LoadOptions {
  float fps = 20.0f;         // resample to this rate; <= 0 keeps the file's rate
  std::string joint_map;     // optional JSON joint map for BVH skeletons not recognized built-in
  int clip_index = 0;        // which clip of a multi-clip (Edinburgh) file
  UpAxis up = UpAxis::Auto;  // BVH: the file's up axis (Auto: the joint map's, else detected)
};

// Where a clip came from, for its metadata.
struct ClipOrigin {
  std::string model;           // the model file that generated or filled it; "" for data
  bool feet_cleaned = false;   // went through foot_cleanup.h
  bool feet_locked = false;    // made with live foot locking (foot_lock.h)
  bool root_followed = false;  // its root followed its planted feet (root_follow.h), else integrated the controls
};

// What loading noticed, for the commands to tell the user.
struct LoadNotes {
  std::string up = "y";               // the up axis the file was read with
  std::vector<std::string> warnings;  // e.g. a figure that is not upright
  ClipOrigin origin;                  // from a flowstep NPZ's metadata (a generated clip names its model)
};

Clip load_clip(const std::string& path, const LoadOptions& options = {}, LoadNotes* notes = nullptr);

// "" for an upright figure; else a one-line warning naming `where` and the head-above-heels direction.
std::string upright_warning(const Clip& clip, const std::string& where);

// Writes markers (T,21,3) f32 (NaN where unseen), controls (T,3) f32 (computed from the markers when
// the clip has none), fps (f32 scalar) and metadata (above), atomically.
void save_clip_npz(const std::string& path, const Clip& clip, const ClipOrigin& origin = {});

// The `metadata` member (above) of a clip NPZ at `fps`.
NpyArray clip_metadata(float fps, const ClipOrigin& origin = {});

}  // namespace flow
