// cmd_generate_path.cpp — `flowstep generate --model M --path P.json -o OUT.npz`: a take that walks a
// path (flow/model/path_walk.h), written with generate's arrays and the take's provenance (take.h).
#include "app/edit_output.h"
#include "app/generate_path.h"
#include "flow/exchange/take.h"
#include "flow/io/file_hash.h"
#include "flow/io/npz.h"
#include "flow/model/marker_set.h"
#include "flow/model/model_file.h"
#include "flow/model/path_walk.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>

namespace app {

void generate_along_path(const PathTakeRequest& request) {
  if (!(request.temperature >= 0 && std::isfinite(request.temperature)))
    throw flow::Error("--temperature must be finite and >= 0, got " + flow::number_text(request.temperature));
  const flow::Path path = flow::load_path(request.path);  // fail on the path before the model loads
  check_take_output(request.output, {request.model, request.path});
  const flow::FlowModel model = flow::load_model(request.model);

  flow::PathWalkOptions options;
  options.temperature = request.temperature;
  options.seed = request.seed;
  options.lock_feet = request.lock_feet;
  options.max_frames = request.max_frames;
  const flow::PathWalk walk = flow::walk_path(model, path, options);
  const int frames = walk.clip.frames();
  if (frames < 1) throw flow::Error(request.model + ": the model diverged on its first frame");

  flow::TakeProvenance provenance;
  provenance.made_by = "generate --path";
  provenance.model = request.model;
  provenance.model_hash = flow::file_fingerprint(request.model);
  provenance.seed = request.seed;
  provenance.temperature = request.temperature;
  provenance.path = nlohmann::json::parse(flow::path_to_json(path));
  flow::ClipOrigin origin{request.model, false, request.lock_feet};
  const int64_t diverged = walk.diverged_at >= 0, diverged_frame = walk.diverged_at;
  const flow::MarkerMask none{};
  flow::NpzArchive archive;
  archive["markers"] = flow::npy_from_floats({frames, flow::kMarkers, 3}, walk.clip.markers.data());
  archive["controls"] = flow::npy_from_floats({frames, flow::kControlDim}, walk.clip.controls.data());
  archive["fps"] = flow::npy_from_floats({}, &walk.clip.fps);
  archive["log_likelihood"] = flow::npy_from_floats({frames}, walk.log_likelihood.data());
  archive["diverged"] = flow::npy_from_ints({}, &diverged);
  archive["diverged_frame"] = flow::npy_from_ints({}, &diverged_frame);
  const int64_t allowed = request.allow_divergence;
  archive["allow_divergence"] = flow::npy_from_ints({}, &allowed);
  archive["missing"] = {"|b1", {flow::kMarkers}, std::vector<uint8_t>(none.begin(), none.end())};
  archive["metadata"] = flow::take_metadata(walk.clip.fps, origin, provenance);
  flow::write_npz(request.output, archive);

  const flow::PathError error = flow::measure_path_error(path, flow::make_curve(path), flow::hip_track(walk.clip));
  std::fprintf(stderr,
               "%s: %s walked in %d frames (%.1f s) at temperature %g, seed %llu -> %s; hip to path mean %.3f m, "
               "max %.3f m, farthest waypoint %d at %.3f m",
               request.path.c_str(), request.model.c_str(), frames, frames / double(walk.clip.fps), request.temperature,
               static_cast<unsigned long long>(request.seed), request.output.c_str(), error.mean_m, error.max_m,
               error.worst_waypoint, error.worst_waypoint_m);
  if (!walk.arrived) std::fprintf(stderr, "; did not reach the last waypoint within the frame budget");
  if (walk.diverged_at >= 0) std::fprintf(stderr, "; diverged at frame %d", walk.diverged_at);
  std::fputc('\n', stderr);
  if (walk.diverged_at >= 0 && !request.allow_divergence)  // as generate without --path
    throw flow::Error(request.output + ": the walk diverged at frame " + std::to_string(walk.diverged_at) +
                      "; --allow-divergence accepts such a run");
}

}  // namespace app
