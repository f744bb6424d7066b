// cmd_reconstruct.cpp — `flowstep reconstruct --model M --clip CLIP --missing MARKERS [--frames A:B]
// [--mode reverse|forward] [--no-anchor] [--temperature T] [--seed S] -o OUT.npz`: fill missing markers
// with the model (flow/model/reconstruct.h; --no-anchor: the paper's fill, holes not anchored). MARKERS
// are missing on frames [A, B) (default: all; either end may be left out, "A:" or ":B"). `--missing
// auto` fills exactly the clip's own gaps instead: the markers a mocap take did not see (NaN in its
// NPZ, empty CSV cells; flow/exchange/gaps.h). Writes
//   markers (T,21,3) world: observed as given, missing filled; controls (T,3); fps;
//   missing (T,21) bool, the mask used; log_likelihood (T), NaN for the seed frames;
//   diverged_frame (int64, -1 if none).
#include "app/clip_options.h"
#include "app/commands.h"
#include "app/model_fit.h"
#include "flow/core/error.h"
#include "flow/exchange/clip_io.h"
#include "flow/io/npz.h"
#include "flow/io/output_path.h"
#include "flow/model/model_file.h"
#include "flow/model/reconstruct.h"

#include <cmath>
#include <cstdio>
#include <memory>

namespace app {
namespace {

struct ReconstructCliOptions {
  std::string model, clip, missing, frames, mode = "reverse", output;
  float temperature = 0.0f;
  uint64_t seed = 0;
  bool no_anchor = false;
};

// One end of "A:B": empty gives `fallback`.
int parse_frame(const std::string& text, int fallback, const std::string& whole) {
  if (text.empty()) return fallback;
  if (text.size() > 9 || text.find_first_not_of("0123456789") != std::string::npos)
    throw flow::Error("--frames: expected A:B with non-negative frame numbers, got '" + whole + "'");
  return std::stoi(text);
}

// [first, last) of a clip of `frames` frames.
std::pair<int, int> parse_frame_range(const std::string& text, int frames, const std::string& clip) {
  if (text.empty()) return {0, frames};
  const size_t colon = text.find(':');
  if (colon == std::string::npos) throw flow::Error("--frames: expected A:B, got '" + text + "'");
  const int first = parse_frame(text.substr(0, colon), 0, text);
  const int last = parse_frame(text.substr(colon + 1), frames, text);
  if (first >= last || last > frames)
    throw flow::Error("--frames " + text + ": not a non-empty range within the " + std::to_string(frames) +
                      " frames of " + clip);
  return {first, last};
}

void run_reconstruct(const ReconstructCliOptions& o) {
  const bool automatic = o.missing == "auto";
  if (automatic && !o.frames.empty()) throw flow::Error("--missing auto fills the clip's own gaps: leave out --frames");
  const flow::MarkerMask mask = automatic ? flow::MarkerMask{} : flow::parse_markers(o.missing);
  const std::optional<flow::FillMode> mode = flow::parse_fill_mode(o.mode);
  if (!mode) throw flow::Error("--mode must be reverse or forward, got '" + o.mode + "'");
  if (!(o.temperature >= 0 && std::isfinite(o.temperature)))
    throw flow::Error("--temperature must be finite and >= 0, got " + std::to_string(o.temperature));
  flow::check_output(o.output, {{".npz"}, {o.model, o.clip}, false, "-o"});
  const flow::FlowModel model = flow::load_model(o.model);
  flow::LoadOptions load;
  load.fps = model.fps;
  const flow::Clip clip = fit_to_model(load_clip_verbose(o.clip, load), model, o.clip);
  if (automatic && !clip.has_gaps()) throw flow::file_error(o.clip, 0, "has no gaps to fill (--missing auto)");
  const auto [first, last] = parse_frame_range(o.frames, clip.frames(), o.clip);

  flow::ReconstructOptions options;
  options.mode = *mode;
  options.temperature = o.temperature;
  options.seed = o.seed;
  options.anchor = !o.no_anchor;
  const std::vector<flow::MarkerMask> missing =
      automatic ? clip.unseen : flow::missing_on_frames(mask, clip.frames(), first, last);
  const flow::Reconstruction result = flow::reconstruct(model, clip, missing, options);

  const int frames = clip.frames();
  std::vector<uint8_t> mask_bytes;
  for (const flow::MarkerMask& m : missing) mask_bytes.insert(mask_bytes.end(), m.begin(), m.end());
  const int64_t diverged_frame = result.diverged_at;
  flow::NpzArchive archive;
  archive["markers"] = flow::npy_from_floats({frames, flow::kMarkers, 3}, result.clip.markers.data());
  archive["controls"] = flow::npy_from_floats({frames, flow::kControlDim}, result.clip.controls.data());
  archive["fps"] = flow::npy_from_floats({}, &result.clip.fps);
  archive["missing"] = {"|b1", {frames, flow::kMarkers}, std::move(mask_bytes)};
  archive["log_likelihood"] = flow::npy_from_floats({frames}, result.log_likelihood.data());
  archive["diverged_frame"] = flow::npy_from_ints({}, &diverged_frame);
  archive["metadata"] = flow::clip_metadata(result.clip.fps, {o.model});
  flow::write_npz(o.output, archive);

  std::fprintf(
      stderr, "%s: %s missing on frames %d:%d, %s mode%s with %s -> %s%s\n", o.clip.c_str(),
      automatic ? "the clip's gaps" : flow::format_markers(mask).c_str(), first, last, flow::fill_mode_name(*mode),
      options.anchor ? ", anchored" : "", flow::variant_name(model.variant), o.output.c_str(),
      result.diverged_at >= 0 ? (" (diverged at frame " + std::to_string(result.diverged_at) + ")").c_str() : "");
}

}  // namespace

void add_reconstruct_command(CLI::App& root) {
  auto o = std::make_shared<ReconstructCliOptions>();
  CLI::App* cmd = root.add_subcommand("reconstruct", "Fill missing markers of a clip with a model (.npz)");
  cmd->add_option("--model", o->model, "Model (.safetensors)")->required();
  cmd->add_option("--clip", o->clip, "Clip (.npz or .bvh)")->required();
  cmd->add_option("--missing", o->missing,
                  std::string("Missing markers: ") + flow::kMarkersSyntax + "; or auto: the clip's own gaps")
      ->required();
  cmd->add_option("--frames", o->frames, "Frames A:B on which they are missing (default: all)");
  cmd->add_option("--mode", o->mode, "reverse (the paper's: over the time-reversed clip) or forward")
      ->capture_default_str();
  cmd->add_flag(
      "--no-anchor", o->no_anchor,
      "The paper's fill: holes as generated (default: anchored to their observed neighbours, beyond the paper)");
  cmd->add_option("--temperature", o->temperature, "Sampling temperature (0 = the mode z = 0)")->capture_default_str();
  cmd->add_option("--seed", o->seed, "Random seed (with a temperature above 0)")->capture_default_str();
  cmd->add_option("-o,--output", o->output, "Output .npz (written atomically)")->required();
  cmd->callback([o] { run_reconstruct(*o); });
}

}  // namespace app
