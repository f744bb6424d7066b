// cmd_export.cpp — `flowstep export CLIP -o OUT.(bvh|csv|npz) [--fps F] [--joint-map MAP.json]`:
// a clip (any file load_clip reads) out to other tools: BVH with fitted joint rotations (cm), CSV of
// marker coordinates (m), or a flowstep NPZ clip (see flow/exchange/clip_export.h).
#include "app/clip_options.h"
#include "app/commands.h"
#include "flow/core/error.h"
#include "flow/exchange/clip_export.h"
#include "flow/exchange/clip_io.h"
#include "flow/io/output_path.h"
#include "flow/motion/foot_cleanup.h"

#include <cstdio>
#include <memory>

namespace app {
namespace {

struct ExportOptions {
  std::string input, output, joint_map, up;
  float fps = 0.0f;  // 0 keeps the input's rate
  int clip_index = 0;
  bool clean_feet = false;
};

void run_export(const ExportOptions& o) {
  if (!(o.fps >= 0 && o.fps <= 1000)) throw flow::Error("--fps must be in [0, 1000], got " + std::to_string(o.fps));
  flow::check_output(o.output, {{".bvh", ".csv", ".npz"}, {o.input, o.joint_map}, false, "-o"});
  const std::string ext = flow::lower_extension(o.output);
  flow::LoadOptions load;
  load.fps = o.fps;
  load.joint_map = o.joint_map;
  load.clip_index = o.clip_index;
  load.up = up_axis_option(o.up);
  flow::Clip clip = load_clip_verbose(o.input, load);
  flow::FootCleanupReport cleanup;
  if (o.clean_feet) clip = flow::clean_feet(clip, {}, &cleanup);
  if (ext == ".bvh")
    flow::write_clip_bvh(o.output, clip);
  else if (ext == ".csv")
    flow::write_clip_csv(o.output, clip);
  else
    flow::save_clip_npz(o.output, clip, {"", o.clean_feet});
  std::fprintf(stderr, "%s: %d frames at %g fps -> %s", o.input.c_str(), clip.frames(), clip.fps, o.output.c_str());
  if (o.clean_feet)
    std::fprintf(
        stderr,
        " (feet cleaned: %d heel and %d toe stances pinned, %d of them followed a slide past the unlock radius)",
        cleanup.heel_contacts, cleanup.toe_contacts, cleanup.followed);
  std::fputc('\n', stderr);
}

}  // namespace

void add_export_command(CLI::App& root) {
  auto options = std::make_shared<ExportOptions>();
  CLI::App* cmd = root.add_subcommand(
      "export", "Export a clip as BVH (joint rotations fitted to the markers, cm), CSV (markers, m) or NPZ");
  cmd->add_option("input", options->input, "Input clip (.npz, .csv or .bvh, as for import)")->required();
  cmd->add_option("-o,--output", options->output, "Output .bvh, .csv or .npz (written atomically)")->required();
  cmd->add_option("--fps", options->fps, "Resample to this frame rate (0 keeps the input's)")->capture_default_str();
  cmd->add_option("--joint-map", options->joint_map,
                  "JSON joint map for an unrecognized BVH input (see flow/exchange/retarget.h)");
  cmd->add_option("--clip", options->clip_index, "Which clip of a multi-clip (Edinburgh) npz")->capture_default_str();
  add_up_option(cmd, options->up);
  cmd->add_flag(
      "--clean-feet", options->clean_feet,
      "Pin planted feet first (foot-contact cleanup, flow/motion/foot_cleanup.h; an NPZ says so in its metadata)");
  cmd->callback([options] { run_export(*options); });
}

}  // namespace app
