// generate_path.h — `flowstep generate --path P.json`: a take that walks a path (cmd_generate_path.cpp).
#pragma once
#include <cstdint>
#include <string>

namespace app {

struct PathTakeRequest {
  std::string model, path, output;
  uint64_t seed = 0;
  float temperature = 1.0f;
  bool lock_feet = false;
  int max_frames = 0;             // 0: the path's own frame budget
  bool allow_divergence = false;  // a diverged walk exits 0 (recorded as allow_divergence)
};

// Writes the take as `generate` writes its clips (markers, controls, fps, log_likelihood, diverged,
// diverged_frame, missing, allow_divergence, metadata with the path's provenance) and reports the path
// error; then throws when the walk diverged, unless request.allow_divergence.
void generate_along_path(const PathTakeRequest& request);

}  // namespace app
