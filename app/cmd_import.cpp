// cmd_import.cpp — `flowstep import IN.(bvh|npz|csv) -o OUT.npz [--fps 20] [--joint-map MAP.json]
// [--up y|z|auto]`: any supported motion file to a flowstep clip (world-space markers in metres, Y up,
// controls, fps, metadata; gaps of a mocap take as NaN).
#include "app/clip_options.h"
#include "app/commands.h"
#include "flow/core/error.h"
#include "flow/exchange/clip_io.h"
#include "flow/io/output_path.h"

#include <cstdio>
#include <memory>

namespace app {
namespace {

struct ImportOptions {
  std::string input, output, joint_map, up;
  float fps = 20.0f;
  int clip_index = 0;
};

// Mean horizontal speed of the Hip marker over the clip (m/s).
double mean_root_speed(const flow::Clip& clip) {
  if (clip.frames() < 2) return 0.0;
  double path = 0;
  for (int t = 1; t < clip.frames(); ++t) {
    Eigen::Vector3f step =
        flow::marker_at(clip.markers, t, flow::Hip) - flow::marker_at(clip.markers, t - 1, flow::Hip);
    step.y() = 0;
    path += step.norm();
  }
  return path * clip.fps / (clip.frames() - 1);
}

void run_import(const ImportOptions& o) {
  if (!(o.fps >= 0 && o.fps <= 1000)) throw flow::Error("--fps must be in [0, 1000], got " + std::to_string(o.fps));
  flow::check_output(o.output, {{".npz"}, {o.input, o.joint_map}, false, "-o"});
  flow::LoadOptions load;
  load.fps = o.fps;
  load.joint_map = o.joint_map;
  load.clip_index = o.clip_index;
  load.up = up_axis_option(o.up);
  const flow::Clip clip = load_clip_verbose(o.input, load);
  flow::save_clip_npz(o.output, clip);
  std::fprintf(stderr, "%s: %d frames at %g fps (%.2f s), mean root speed %.2f m/s -> %s\n", o.input.c_str(),
               clip.frames(), clip.fps, (clip.frames() - 1) / clip.fps, mean_root_speed(clip), o.output.c_str());
}

}  // namespace

void add_import_command(CLI::App& root) {
  auto options = std::make_shared<ImportOptions>();
  CLI::App* cmd = root.add_subcommand(
      "import", "Convert a BVH, NPZ or CSV clip to a flowstep clip: markers (T,21,3) in metres, controls (T,3), fps");
  cmd->add_option("input", options->input, "Input clip (.bvh, .csv, or .npz: flowstep or Edinburgh/MoGlow)")
      ->required();
  cmd->add_option("-o,--output", options->output, "Output .npz (written atomically)")->required();
  cmd->add_option("--fps", options->fps,
                  "Resample to this frame rate; 0 keeps the input's, as for export (default: the models' 20)")
      ->capture_default_str();
  cmd->add_option("--joint-map", options->joint_map,
                  "JSON joint map for BVH skeletons not recognized built-in (see flow/exchange/retarget.h)");
  cmd->add_option("--clip", options->clip_index, "Which clip of a multi-clip (Edinburgh) npz")->capture_default_str();
  add_up_option(cmd, options->up);
  cmd->callback([options] { run_import(*options); });
}

}  // namespace app
