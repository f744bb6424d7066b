// cmd_view.cpp — `flowstep view`: options → app::run_viewer. Built without the viewer
// (FLOWSTEP_BUILD_VIEWER=OFF) the command still exists and says so.
#include "app/clip_options.h"
#include "app/commands.h"

#include "flow/core/error.h"
#include "flow/model/marker_set.h"

#ifdef FLOWSTEP_HAS_VIEWER
#include "app/viewer/viewer.h"
#include "engine/capture.h"
#include "flow/io/atomic_write.h"
#endif

#include <cstdio>
#include <memory>

namespace app {
namespace {

struct ViewArgs {
  std::string model, compare, clip, missing, script, screenshot, record, video, up, size = "1280x720";
  int frames = 0, msaa = -1;
  bool benchmark = false, random_models = false, no_ui_cache = false;
};

void run(const ViewArgs& a) {
#ifdef FLOWSTEP_HAS_VIEWER
  ViewerOptions o;
  o.model = a.model;
  o.compare_model = a.compare;
  o.clip = a.clip;
  o.missing = a.missing;
  o.script = a.script;
  o.screenshot = a.screenshot;
  o.record = a.record;
  o.frames = a.frames;
  o.benchmark = a.benchmark;
  o.msaa = a.msaa;
  o.random_models = a.random_models;
  o.ui_cache = !a.no_ui_cache;
  o.video = a.video;
  o.up = up_axis_option(a.up);
  if (std::sscanf(a.size.c_str(), "%dx%d", &o.width, &o.height) != 2 || o.width < 320 || o.height < 240 ||
      o.width > 8192 || o.height > 8192)
    throw flow::Error("--size: expected WIDTHxHEIGHT of at least 320x240, got '" + a.size + "'");
  // PNG frames go through flowstep's one temporary-file scheme (stale temporaries cleaned, none left
  // behind by a failed write).
  engine::set_file_writer([](const std::string& path, const std::vector<std::uint8_t>& bytes) {
    flow::write_file_atomically(path, [&](std::ostream& out) {
      out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    });
  });
  run_viewer(o);
#else
  (void)a;
  throw flow::Error("this flowstep was built without the viewer (FLOWSTEP_BUILD_VIEWER=OFF)");
#endif
}

}  // namespace

void add_view_command(CLI::App& root) {
  auto args = std::make_shared<ViewArgs>();
  CLI::App* view = root.add_subcommand("view", "Open the viewer: drive, knock out markers, compare, plot, export");
  view->add_option("--model", args->model, "Model (.safetensors) for the left character");
  view->add_option("--compare", args->compare, "Second model, shown side by side");
  view->add_option("--clip", args->clip, "Motion clip (.npz, .csv or .bvh) for playback and reconstruction");
  view->add_option("--missing", args->missing, std::string("Knocked-out markers: ") + flow::kMarkersSyntax);
  view->add_option("--script", args->script, "Scripted run: a file of timed actions (see app/viewer/script.h)");
  view->add_option("--frames", args->frames, "Quit after rendering this many frames")->check(CLI::NonNegativeNumber);
  view->add_option("--screenshot", args->screenshot, "Write a PNG of the last frame");
  view->add_option("--record", args->record, "Write the take as NPZ when the viewer closes");
  view->add_option("--video", args->video,
                   "Record the whole run as a video (ffmpeg; 60 fps, timed by the frames' capture times: a "
                   "scripted or --frames run of N frames is N/60 s), or as PNG frames into a folder ending in '/'");
  add_up_option(view, args->up);
  view->add_option("--size", args->size, "Window size WIDTHxHEIGHT");
  view->add_option("--msaa", args->msaa, "Multisample anti-aliasing samples (default: 4, or 0 under software OpenGL)")
      ->check(CLI::Range(-1, 16));
  view->add_flag("--benchmark", args->benchmark,
                 "Compare mode with plots, 600 frames; print frame-time median and p99");
  view->add_flag("--no-ui-cache", args->no_ui_cache,
                 "Draw the panels directly every frame instead of redrawing only what changed");
  // Development only, hidden from --help: models of random weights (labelled so on screen) for
  // working on the viewer before trained models exist.
  view->add_flag("--random-models", args->random_models, "STMG vs MG of random weights")->group("");
  view->callback([args] { run(*args); });
}

void run_default_view() { run(ViewArgs{}); }

}  // namespace app
