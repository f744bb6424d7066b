// clip_options.cpp — the --up option and load_clip's notes on stderr.
#include "app/clip_options.h"

#include "flow/exchange/gaps.h"

#include <cstdio>

namespace app {

void add_up_option(CLI::App* cmd, std::string& text) {
  cmd->add_option("--up", text, "BVH up axis: y, z (Blender's exporter) or auto (head above the heels)")
      ->check(CLI::IsMember({"y", "z", "auto"}));
}

flow::UpAxis up_axis_option(const std::string& text) { return flow::parse_up_axis(text).value_or(flow::UpAxis::Auto); }

flow::Clip load_clip_verbose(const std::string& path, const flow::LoadOptions& options) {
  flow::LoadNotes notes;
  flow::Clip clip = flow::load_clip(path, options, &notes);
  if (notes.up == "z") std::fprintf(stderr, "%s: Z up (read as Y up: (x, y, z) -> (x, z, -y))\n", path.c_str());
  for (const std::string& warning : notes.warnings) std::fprintf(stderr, "%s\n", warning.c_str());
  if (clip.has_gaps()) {
    const flow::GapStats g = flow::gap_stats(clip);
    std::fprintf(stderr, "%s: %d gaps (markers not seen), the longest %d frames (%s); kept as a mask\n", path.c_str(),
                 g.gaps, g.longest_frames, std::string(flow::kMarkerNames[g.longest_marker]).c_str());
  }
  return clip;
}

}  // namespace app
