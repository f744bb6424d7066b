// cmd_export.cpp — `flowstep export CLIP -o OUT.(bvh|glb|gltf|csv|npz) [--fps F] [--joint-map MAP.json]
// [--rig THEIR.bvh [--rig-joint-map MAP.json]] [--fill] [--markers]`: a clip (any file load_clip reads)
// out to other tools: BVH with fitted joint rotations (cm), glTF / GLB with a skinned capsule figure
// (flow/exchange/gltf_export.h), CSV of marker coordinates (m), or a flowstep NPZ clip (see
// flow/exchange/clip_export.h). --rig: BVH or glTF of the user's own skeleton (flow/exchange/rig.h).
#include "app/clip_options.h"
#include "app/commands.h"
#include "flow/core/error.h"
#include "flow/exchange/clip_export.h"
#include "flow/exchange/clip_io.h"
#include "flow/exchange/gltf_export.h"
#include "flow/exchange/rig.h"
#include "flow/io/atomic_write.h"
#include "flow/io/output_path.h"
#include "flow/motion/foot_cleanup.h"

#include <cstdio>
#include <memory>

namespace app {
namespace {

struct ExportOptions {
  std::string input, output, joint_map, up, rig, rig_joint_map;
  float fps = 0.0f;  // 0 keeps the input's rate
  int clip_index = 0;
  bool clean_feet = false, fill = false, markers = false;
};

// The take on the user's rig, as BVH in the rig's units or as glTF.
void export_onto_rig(const ExportOptions& o, const flow::Clip& clip, const std::string& ext) {
  const flow::Bvh rig = flow::read_bvh(o.rig);
  const flow::JointMap map = flow::rig_joint_map(rig, o.rig_joint_map);
  flow::RigReport report;
  const flow::Bvh moved = flow::retarget_onto_rig(clip, rig, map, flow::UpAxis::Auto, &report);
  if (ext == ".bvh") {
    const std::string text = flow::format_bvh(moved);
    flow::write_file_atomically(o.output, [&](std::ostream& out) { out << text; });
  } else {
    if (report.up == flow::UpAxis::Z)  // glTF is Y up; the rig's own BVH keeps its axes
      throw flow::file_error(o.output, 0, o.rig + " is Z up: export the take onto it as .bvh");
    flow::write_bvh_gltf(o.output, moved, map.scale, nullptr);
  }
  std::fprintf(stderr, "%s: onto %s (joint map %s, %s up): the take scaled by %.3f to the rig's legs\n",
               o.output.c_str(), o.rig.c_str(), report.map.c_str(), flow::up_axis_name(report.up), report.scale);
}

void run_export(const ExportOptions& o) {
  if (!(o.fps >= 0 && o.fps <= 1000)) throw flow::Error("--fps must be in [0, 1000], got " + std::to_string(o.fps));
  const std::vector<std::string> types = o.rig.empty()
                                             ? std::vector<std::string>{".bvh", ".glb", ".gltf", ".csv", ".npz"}
                                             : std::vector<std::string>{".bvh", ".glb", ".gltf"};
  flow::check_output(o.output, {types, {o.input, o.joint_map, o.rig, o.rig_joint_map}, false, "-o"});
  const std::string ext = flow::lower_extension(o.output);
  flow::LoadOptions load;
  load.fps = o.fps;
  load.joint_map = o.joint_map;
  load.clip_index = o.clip_index;
  load.up = up_axis_option(o.up);
  flow::Clip clip = load_clip_verbose(o.input, load);
  flow::FootCleanupReport cleanup;
  if (o.clean_feet) clip = flow::clean_feet(clip, {}, &cleanup);
  const bool skeleton = ext == ".bvh" || ext == ".glb" || ext == ".gltf";
  if (skeleton && clip.has_gaps() && !o.fill)
    throw flow::file_error(o.output, 0,
                           "the clip has gaps (" + flow::gap_summary(clip) +
                               ") and a skeleton cannot leave a joint "
                               "out; export .csv or .npz to keep them as gaps, or --fill to write straight lines "
                               "between the seen frames");
  if (!o.rig.empty()) {
    export_onto_rig(o, clip, ext);
  } else if (ext == ".bvh") {
    flow::write_clip_bvh(o.output, clip, {o.fill});
  } else if (ext == ".glb" || ext == ".gltf") {
    flow::GltfOptions gltf;
    gltf.markers = o.markers;
    gltf.fill_gaps = o.fill;
    flow::write_clip_gltf(o.output, clip, gltf);
  } else if (ext == ".csv")
    flow::write_clip_csv(o.output, clip);
  else
    flow::save_clip_npz(o.output, clip, {"", o.clean_feet});
  if (skeleton && clip.has_gaps())
    std::fprintf(stderr, "%s: filled the clip's %s with straight lines between the seen frames (--fill)\n",
                 o.output.c_str(), flow::gap_summary(clip).c_str());
  std::fprintf(stderr, "%s: %d frames at %g fps -> %s", o.input.c_str(), clip.frames(), clip.fps, o.output.c_str());
  if (o.clean_feet)
    std::fprintf(
        stderr,
        " (feet cleaned: %d heel and %d toe stances cleaned, %d of them followed a slide past the unlock radius)",
        cleanup.heel_contacts, cleanup.toe_contacts, cleanup.followed);
  std::fputc('\n', stderr);
}

}  // namespace

void add_export_command(CLI::App& root) {
  auto options = std::make_shared<ExportOptions>();
  CLI::App* cmd = root.add_subcommand(
      "export",
      "Export a clip as BVH (joint rotations fitted to the markers, cm), glTF / GLB (a skinned figure, m), CSV "
      "(markers, m) or NPZ; or onto the user's own rig (--rig)");
  cmd->add_option("input", options->input, "Input clip (.npz, .csv or .bvh, as for import)")->required();
  cmd->add_option("-o,--output", options->output, "Output .bvh, .glb, .gltf, .csv or .npz (written atomically)")
      ->required();
  cmd->add_option("--fps", options->fps,
                  "Resample to this frame rate; 0 (the default) keeps the input's, as for import")
      ->capture_default_str();
  cmd->add_option("--joint-map", options->joint_map,
                  "JSON joint map for an unrecognized BVH input (see flow/exchange/retarget.h)");
  cmd->add_option("--clip", options->clip_index, "Which clip of a multi-clip (Edinburgh) npz")->capture_default_str();
  add_up_option(cmd, options->up);
  cmd->add_option("--rig", options->rig,
                  "The user's own skeleton (.bvh): the take retargeted onto its joints and bone lengths, feet on the "
                  "floor (output .bvh, .glb or .gltf)");
  cmd->add_option("--rig-joint-map", options->rig_joint_map,
                  "JSON joint map for a --rig whose joint names no built-in map knows (as --joint-map)");
  cmd->add_flag("--markers", options->markers, "glTF: also the 21 markers as animated empties (a gap: scale 0)");
  cmd->add_flag("--fill", options->fill,
                "BVH of a clip with gaps: write straight lines between the seen frames (said so on stderr); "
                "without it such a clip is refused (CSV and NPZ keep gaps as gaps)");
  cmd->add_flag(
      "--clean-feet", options->clean_feet,
      "Clean planted feet first (foot-contact cleanup, flow/motion/foot_cleanup.h; an NPZ says so in its metadata)");
  cmd->callback([options] { run_export(*options); });
}

}  // namespace app
