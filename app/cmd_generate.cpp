// cmd_generate.cpp — `flowstep generate --model M.safetensors [--seed-clip CLIP] [--controls CLIP |
// --constant FWD,SIDE,TURN] --frames N [--missing MARKERS] [--seed S] [--temperature T] [--lock-feet]
// [--clean-feet] -o OUT.npz`:
// N frames from the streaming generator, written as
//   markers (N,21,3) world, controls (N,3) per-frame units, fps, log_likelihood (N) nats (NaN once
//   diverged), diverged (int64 0/1), diverged_frame (int64, -1 if none), missing (21,) bool,
//   allow_divergence (int64 0/1). A diverged run exits 1 after writing, unless --allow-divergence.
// Seed: the seed clip's first T_h frames, else the model's bundled seed. Controls: frames T_h ...
// T_h+N-1 of the controls clip (it is aligned with the seed), else the constant rates, else the seed
// clip's own continuation, else standing still.
// With --path P.json instead of controls: a take that walks the path (cmd_generate_path.cpp), as many
// frames as it takes (--frames, if given, caps them).
#include "app/commands.h"
#include "app/control_limits.h"
#include "app/generate_path.h"
#include "app/model_fit.h"
#include "app/progress.h"
#include "flow/core/error.h"
#include "flow/exchange/clip_io.h"
#include "flow/io/limits.h"
#include "flow/io/npz.h"
#include "flow/io/output_path.h"
#include "flow/model/generator.h"
#include "flow/model/marker_set.h"
#include "flow/model/model_file.h"
#include "flow/motion/features.h"
#include "flow/motion/foot_cleanup.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

namespace app {
namespace {

struct GenerateOptions {
  std::string model, seed_clip, controls_clip, constant, missing = "none", output;
  std::string path;  // --path: walk it instead (cmd_generate_path.cpp)
  int frames = 0;
  uint64_t seed = 0;
  float temperature = 1.0f;
  bool clean_feet = false, lock_feet = false;
  std::string root_motion = "on";  // the viewer's one-character default (root_follow.h)
  bool allow_divergence = false;   // a diverged run exits 0 (recorded in the output)
};

// "FWD,SIDE,TURN": m/s, m/s, degrees/s.
Eigen::Vector3f parse_rates(const std::string& text) {
  Eigen::Vector3f rates;
  const char* p = text.c_str();
  for (int i = 0; i < 3; ++i) {
    char* end = nullptr;
    errno = 0;
    rates[i] = std::strtof(p, &end);
    const char expected = i < 2 ? ',' : '\0';
    if (end == p || errno != 0 || *end != expected || !std::isfinite(rates[i]))
      throw flow::Error("--constant: expected FWD,SIDE,TURN (m/s, m/s, degrees/s), got '" + text + "'");
    p = end + 1;
  }
  return rates;
}

// The controls of generated frames 0 .. n-1, raw per-frame units.
Eigen::MatrixXf frame_controls(const GenerateOptions& o, const flow::FlowModel& model, const flow::Features* seed) {
  const int n = o.frames, history = model.history();
  const std::string& path = !o.controls_clip.empty() ? o.controls_clip : o.seed_clip;
  if (!o.constant.empty() || path.empty()) {
    const Eigen::Vector3f rates = o.constant.empty() ? Eigen::Vector3f::Zero() : parse_rates(o.constant);
    return flow::controls_from_rates(rates[0], rates[1], rates[2], model.fps).replicate(1, n);
  }
  flow::LoadOptions load;
  load.fps = model.fps;
  const flow::Features clip = o.controls_clip.empty() ? *seed : flow::to_features(flow::load_clip(path, load));
  if (clip.frames() < history + n)
    throw flow::file_error(path, 0,
                           "has " + std::to_string(clip.frames()) + " frames; " + std::to_string(n) +
                               " generated frames after a seed of " + std::to_string(history) + " need " +
                               std::to_string(history + n) + " (or use --constant)");
  return clip.controls.middleCols(history, n);
}

void run_generate(const GenerateOptions& o) {
  if (!o.path.empty())
    return generate_along_path(
        {o.model, o.path, o.output, o.seed, o.temperature, o.lock_feet, o.frames, o.allow_divergence});
  if (o.frames < 1 || o.frames > flow::limits::kMaxClipFrames)  // the readers' limit: the output re-imports
    throw flow::Error("--frames must be in [1, " + std::to_string(flow::limits::kMaxClipFrames) + "], got " +
                      std::to_string(o.frames));
  if (!(o.temperature >= 0 && std::isfinite(o.temperature)))
    throw flow::Error("--temperature must be finite and >= 0, got " + std::to_string(o.temperature));
  const flow::MarkerMask missing = flow::parse_markers(o.missing);
  if (!o.constant.empty()) parse_rates(o.constant);  // fail before the slow part
  flow::check_output(o.output, {{".npz"}, {o.model, o.seed_clip, o.controls_clip}, false, "-o"});
  const flow::FlowModel model = flow::load_model(o.model);
  if (!o.constant.empty()) refuse_rates_outside(model, o.model, parse_rates(o.constant), "--constant");

  flow::GeneratorOptions options;
  options.temperature = o.temperature;
  options.follow_feet = o.root_motion == "on";
  flow::Generator gen = flow::make_generator(model, 1, options);
  flow::set_missing(gen, 0, missing);
  flow::Features seed;
  const int history = model.history();
  if (!o.seed_clip.empty()) {
    flow::LoadOptions load;
    load.fps = model.fps;
    seed = flow::to_features(fit_to_model(flow::load_clip(o.seed_clip, load), model, o.seed_clip));
    if (seed.frames() < history)
      throw flow::file_error(
          o.seed_clip, 0,
          "has " + std::to_string(seed.frames()) + " frames; the seed needs " + std::to_string(history));
    flow::start(gen, 0, seed.poses.leftCols(history), seed.controls.leftCols(history), seed.start, o.seed);
  } else {
    flow::start_from_model_seed(gen, 0, o.seed);
  }
  Eigen::MatrixXf controls = frame_controls(o, model, &seed);
  if (o.constant.empty()) clamp_controls(model, controls, o.controls_clip.empty() ? o.seed_clip : o.controls_clip);

  flow::Clip out;
  out.fps = model.fps;
  out.controls = controls;
  out.markers.resize(flow::kPoseDim, o.frames);
  Eigen::VectorXf log_likelihood(o.frames);
  std::vector<flow::FootLock> locks(o.lock_feet ? 1 : 0, flow::make_foot_lock(model.fps));
  ProgressLine progress{"generate"};
  for (int t = 0; t < o.frames; ++t) {
    if (t % 64 == 0) update_progress(progress, t, o.frames);
    flow::step(gen, controls.col(t), locks);
    out.markers.col(t) = gen.world.col(0);
    log_likelihood[t] = gen.log_likelihood[0];
  }

  finish_progress(progress);
  flow::FootCleanupReport cleanup;
  if (o.clean_feet) out.markers = flow::clean_feet(out, {}, &cleanup).markers;  // labelled in the metadata
  const int64_t diverged = gen.diverged(0), diverged_frame = gen.diverged_at[0];
  flow::NpzArchive archive;
  archive["markers"] = flow::npy_from_floats({o.frames, flow::kMarkers, 3}, out.markers.data());
  archive["controls"] = flow::npy_from_floats({o.frames, flow::kControlDim}, out.controls.data());
  archive["fps"] = flow::npy_from_floats({}, &out.fps);
  archive["log_likelihood"] = flow::npy_from_floats({o.frames}, log_likelihood.data());
  archive["diverged"] = flow::npy_from_ints({}, &diverged);
  archive["diverged_frame"] = flow::npy_from_ints({}, &diverged_frame);
  const int64_t allowed = o.allow_divergence;
  archive["allow_divergence"] = flow::npy_from_ints({}, &allowed);
  archive["missing"] = {"|b1", {flow::kMarkers}, std::vector<uint8_t>(missing.begin(), missing.end())};
  archive["metadata"] = flow::clip_metadata(out.fps, {o.model, o.clean_feet, o.lock_feet, options.follow_feet});
  flow::write_npz(o.output, archive);

  std::fprintf(stderr, "%s (%s): %d frames at %g fps, temperature %g, seed %llu -> %s", o.model.c_str(),
               flow::variant_name(model.variant), o.frames, out.fps, o.temperature,
               static_cast<unsigned long long>(o.seed), o.output.c_str());
  if (diverged) std::fprintf(stderr, " (diverged at frame %lld)", static_cast<long long>(diverged_frame));
  if (o.lock_feet) std::fprintf(stderr, "; feet locked live on %d frames", locks[0].locked_frames);
  if (o.clean_feet)
    std::fprintf(
        stderr,
        "; feet cleaned: %d heel and %d toe stances cleaned, %d of them followed a slide past the unlock radius",
        cleanup.heel_contacts, cleanup.toe_contacts, cleanup.followed);
  std::fputc('\n', stderr);
  // Divergence is a result, not a success: the output is kept for a look, the exit status says it.
  if (diverged && !o.allow_divergence)
    throw flow::Error(o.output + ": the generation diverged at frame " + std::to_string(diverged_frame) +
                      " (the frames after it hold its last good pose); --allow-divergence accepts such a run");
}

}  // namespace

void add_generate_command(CLI::App& root) {
  auto o = std::make_shared<GenerateOptions>();
  CLI::App* cmd = root.add_subcommand("generate",
                                      "Generate motion with a model: world markers, controls, fps, "
                                      "per-frame log-likelihood and a divergence flag (.npz)");
  cmd->add_option("--model", o->model, "Model (.safetensors)")->required();
  cmd->add_option("--seed-clip", o->seed_clip,
                  "Clip (.npz or .bvh) whose first T_h frames seed the history "
                  "(default: the model's bundled seed)");
  auto* controls = cmd->add_option("--controls", o->controls_clip,
                                   "Clip whose controls drive frames T_h, T_h+1, ... (aligned with the seed)");
  auto* constant = cmd->add_option("--constant", o->constant,
                                   "Constant FWD,SIDE,TURN in m/s, m/s, degrees/s (default: the seed clip's "
                                   "controls, or standing still)");
  controls->excludes(constant);
  auto* frames = cmd->add_option("--frames", o->frames, "Frames to generate (with --path: at most)");
  cmd->add_option("--path", o->path,
                  "Walk a path (JSON waypoints, flow/motion/path.h): the take starts at the first waypoint "
                  "and ends standing at the last")
      ->excludes(controls)
      ->excludes(constant);
  cmd->callback([o, frames] {
    if (o->path.empty() && frames->count() == 0) throw flow::Error("--frames is required (or walk a --path)");
    if (!o->path.empty() && (!o->seed_clip.empty() || o->missing != "none" || o->clean_feet))
      throw flow::Error(
          "--path walks from the model's seed with every marker: --seed-clip, --missing and "
          "--clean-feet do not apply");
    run_generate(*o);
  });
  cmd->add_option("--missing", o->missing, std::string("Markers missing from the history: ") + flow::kMarkersSyntax)
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Random seed")->capture_default_str();
  cmd->add_option("--temperature", o->temperature, "Sampling temperature (0 = the mode z = 0)")->capture_default_str();
  cmd->add_flag("--clean-feet", o->clean_feet,
                "Clean planted feet (foot-contact cleanup, flow/motion/foot_cleanup.h); "
                "labelled \"feet\": \"cleaned\" in the metadata");
  cmd->add_option("--root-motion", o->root_motion,
                  "on: the root follows the planted feet near where the controls drive it, the lag fed back into "
                  "the model's command (root_follow.h; beyond the paper; the viewer's default); off: the root "
                  "integrates the controls exactly (the paper's sampling). Labelled \"root\" in the metadata")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_flag("--lock-feet", o->lock_feet,
                "Lock planted feet live, before each pose joins the history (flow/motion/"
                "foot_lock.h; beyond the paper); labelled \"feet\": \"locked\" in the metadata");
  cmd->add_option("-o,--output", o->output, "Output .npz (written atomically)")->required();
  cmd->add_flag("--allow-divergence", o->allow_divergence,
                "Exit 0 when the generation diverges (else exit 1; the output is written either way and "
                "records the flag as allow_divergence)");
}

}  // namespace app
