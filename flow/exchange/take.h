// take.h — a take: a clip with where it came from, as the NPZ metadata of an authored clip carries it.
//
// A take is a clip file (any that load_clip reads, at its own frame rate) plus its provenance, kept in
// the clip metadata (clip_io.h) under "provenance":
//   {"made_by": "generate --path", "model": "assets/models/stmg-robust.safetensors",
//    "model_hash": "fnv1a64:...", "seed": 3, "temperature": 0.8, "path": {"waypoints": [...]},
//    "edits": [{"edit": "regenerate", "input": "walk.npz", "span_s": [2, 4], "frames": [40, 80],
//               "seed": 7, "temperature": 0.8, "model": "...", "candidate": 2}, ...]}
// "edits" lists every edit that made this take from the first one, oldest first, so a take says how it
// was made however many edits ago. A clip without provenance (data, an import) loads with an empty one.
#pragma once
#include "flow/exchange/clip_io.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

namespace flow {

struct TakeProvenance {
  std::string made_by;     // "generate", "generate --path", "edit regenerate", ...; "" for data
  std::string model;       // the model file that generated it, "" for data
  std::string model_hash;  // file_fingerprint (file_hash.h) of that file when it was used
  uint64_t seed = 0;
  float temperature = 0;
  nlohmann::json edits = nlohmann::json::array();  // oldest first, see above
  nlohmann::json path;                             // the path it walked (path.h's JSON), null if none
};

struct Take {
  Clip clip;  // at the file's own frame rate, with its controls when the file has them
  ClipOrigin origin;
  TakeProvenance provenance;
};

// Throws flow::Error naming the file (load_clip's errors).
Take load_take(const std::string& path);

// Writes markers (T,21,3), controls (T,3), fps and the metadata with the provenance, atomically.
void save_take(const std::string& path, const Take& take);

nlohmann::json provenance_json(const TakeProvenance& provenance);
TakeProvenance provenance_from_json(const nlohmann::json& json);  // missing or mistyped fields left empty

// clip_metadata (clip_io.h) with "provenance" added.
NpyArray take_metadata(float fps, const ClipOrigin& origin, const TakeProvenance& provenance);

}  // namespace flow
