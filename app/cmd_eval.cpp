// cmd_eval.cpp — `flowstep eval --models DIR --data DIR --split FILE -o REPORT_DIR [--missing M]...
// [--seeds N] [--clips N] [--threads N] [--save-clips] [--compare-temperature T] [--compare-locked]`: the
// paper's experiment on the held-out test split (flow/eval/evaluation.h), its reconstruction protocol
// (protocol.h), real gaps against interpolation (gaps.h), optionally the generation rows again at another
// temperature and with feet locked live (what the viewer shows), and the walk check (flow/eval/walk_check.h), written
// as a report folder (flow/eval/report.h). A progress bar on stderr.
//   D=../shared/data/bandai_namco_motiondataset_2
//   flowstep eval --models assets/models --data $D --split $D/TEST_SPLIT_proposed.txt -o docs/results
#include "app/commands.h"
#include "flow/core/error.h"
#include "flow/eval/evaluation.h"
#include "flow/eval/report.h"
#include "flow/io/atomic_write.h"
#include "flow/io/output_path.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace app {
namespace {

struct EvalCommand {
  flow::EvalOptions eval;
  std::string output;
  bool save_clips = false;
  float compare_temperature = 0;  // 0 = off
  bool compare_locked = false;    // also the generation rows with feet locked live
  flow::GapOptions gaps;
  bool no_gaps = false;
  int driven_seeds = 3;      // 0: no driven block
  bool driven_only = false;  // only the driven block
};

// "[#########           ]  45%  1m12s left", redrawn in place.
void draw_progress(int done, int total, std::chrono::steady_clock::time_point start) {
  constexpr int kWidth = 30;
  const double fraction = total > 0 ? double(done) / total : 1.0;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const int filled = int(fraction * kWidth + 0.5);
  char bar[kWidth + 1];
  for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '#' : ' ';
  bar[kWidth] = 0;
  const int left = fraction > 0.01 ? int(elapsed * (1 - fraction) / fraction + 0.5) : -1;
  if (left >= 0)
    std::fprintf(stderr, "\reval [%s] %3d%%  %dm%02ds left ", bar, int(100 * fraction), left / 60, left % 60);
  else
    std::fprintf(stderr, "\reval [%s] %3d%%             ", bar, int(100 * fraction));
  std::fflush(stderr);
}

// Options that size work, refused before anything is read (the range named, exit 1).
void check_ranges(const EvalCommand& c) {
  const auto within = [](const char* option, double value, double low, double high) {
    if (value >= low && value <= high) return;
    char text[160];  // "%g": the value as typed ("0", "1e+09"), not "0.000000"
    std::snprintf(text, sizeof text, "%s must be in %g to %g, got %g", option, low, high, value);
    throw flow::Error(text);
  };
  within("--seeds", c.eval.seeds, 1, 64);
  within("--clips", c.eval.clips, 0, 100000);
  within("--threads", c.eval.threads, 0, 256);
  within("--batch", c.eval.batch, 1, 1024);
  within("--temperature", c.eval.temperature, 0, 2);
  within("--fill-temperature", c.eval.fill_temperature, 0, 2);
  within("--compare-temperature", c.compare_temperature, 0, 2);
  within("--gap-clips", c.gaps.clips, 0, 100000);
  within("--driven-seeds", c.driven_seeds, 0, 16);
}

void run_eval(EvalCommand c) {
  check_ranges(c);
  flow::check_output(c.output, {{}, {c.eval.models_dir, c.eval.data_dir, c.eval.split_file}, true, "-o"});
  if (c.save_clips) c.eval.save_clips_dir = c.output + "/clips";
  flow::Evaluation eval = flow::load_evaluation(c.eval);
  if (c.driven_only) {  // the driven block alone, as driven.md and driven.json (for model selection)
    flow::DrivenOptions d;
    d.seeds = std::max(1, c.driven_seeds);
    const flow::DrivenStudy driven = flow::run_driven(eval, d);
    std::filesystem::create_directories(c.output);
    const std::string md = flow::driven_markdown(eval, driven), json = flow::driven_json(eval, driven).dump(1);
    flow::write_file_atomically(c.output + "/driven.md", [&](std::ostream& out) { out << md; });
    flow::write_file_atomically(c.output + "/driven.json", [&](std::ostream& out) { out << json; });
    std::fprintf(stderr, "eval: driven by held commands, %lld frames in %.1f s; %s/driven.md\n",
                 driven.generated_frames, driven.run_seconds, c.output.c_str());
    return;
  }
  std::fprintf(stderr, "eval: %zu model(s), %zu clip(s), %zu input configuration(s), %d seed(s), %d thread(s)\n",
               eval.models.size(), eval.clips.size(), eval.configs.size(), c.eval.seeds, eval.threads);
  const auto start = std::chrono::steady_clock::now();
  eval.options.progress = [start](int done, int total) { draw_progress(done, total, start); };
  flow::run_evaluation(eval);
  std::fprintf(stderr, "\neval: %lld frames in %.1f s; report in %s\n", eval.generated_frames, eval.run_seconds,
               c.output.c_str());
  const flow::ProtocolStudy protocol = flow::run_protocol(eval);
  std::fprintf(stderr, "eval: the paper's reconstruction protocol in %.1f s\n", protocol.run_seconds);
  flow::ReportExtras extras;
  extras.protocol = &protocol;
  flow::GapStudy gaps;
  if (!c.no_gaps) {
    gaps = flow::run_gaps(eval, c.gaps);
    std::fprintf(stderr, "eval: real gaps on %zu clips, %lld frames in %.1f s\n", gaps.clips.size(), gaps.filled_frames,
                 gaps.run_seconds);
    extras.gaps = &gaps;
  }
  flow::Evaluation other;
  if (c.compare_temperature > 0) {
    flow::EvalOptions o = eval.options;
    o.temperature = c.compare_temperature;
    o.generation_only = true;
    o.save_clips_dir.clear();
    other = eval;  // the same models and clips
    other.options = o;
    flow::run_evaluation(other);
    std::fprintf(stderr, "\neval: generation at temperature %.2f in %.1f s\n", o.temperature, other.run_seconds);
    extras.other_temperature = &other;
  }
  flow::Evaluation locked;
  if (c.compare_locked) {  // at the τ comparison's temperature where there is one (the viewer's default τ 0.8)
    const flow::Evaluation& raw = c.compare_temperature > 0 ? other : eval;
    locked = eval;
    locked.options = raw.options;
    locked.options.generation_only = true;
    locked.options.lock_feet = true;
    locked.options.save_clips_dir.clear();
    flow::run_evaluation(locked);
    std::fprintf(stderr, "\neval: generation with feet locked live at temperature %.2f in %.1f s\n",
                 locked.options.temperature, locked.run_seconds);
    extras.locked = &locked;
    extras.raw = &raw;
  }
  const flow::WalkCheck walks = flow::check_walks(eval);
  for (const flow::ModelWalkCheck& m : walks.models)
    std::fprintf(stderr, "walk check %s: %d / %zu walk clips, %d / %zu constant commands passed\n",
                 eval.models[size_t(m.model)].name.c_str(), m.passed_clips(), m.clips.size(), m.passed_constants(),
                 m.constants.size());
  flow::DrivenStudy driven;
  if (c.driven_seeds > 0) {
    flow::DrivenOptions d;
    d.seeds = c.driven_seeds;
    driven = flow::run_driven(eval, d);
    std::fprintf(stderr, "eval: driven by held commands, %lld frames in %.1f s\n", driven.generated_frames,
                 driven.run_seconds);
    extras.driven = &driven;
  }
  flow::write_report(c.output, eval, &walks, extras);
}

}  // namespace

void add_eval_command(CLI::App& root) {
  auto c = std::make_shared<EvalCommand>();
  CLI::App* cmd = root.add_subcommand("eval", "Reproduce the paper's experiments on the test split as a report");
  cmd->add_option("--models", c->eval.models_dir, "Folder of *.safetensors models (one per variant)")->required();
  cmd->add_option("--data", c->eval.data_dir, "Dataset folder the split's paths are relative to")->required();
  cmd->add_option("--split", c->eval.split_file,
                  "Split file, one clip path per line: the test split, or the validation clips for model "
                  "selection (flowstep dataset validation)")
      ->required();
  cmd->add_option("-o,--output", c->output, "Report folder (report.md, tables.json, curves.csv, figures)")->required();
  cmd->add_option("--missing", c->eval.missing,
                  "Missing-marker configurations, one MARKERS text each (repeat the option; 'a;b' also splits)")
      ->delimiter(';')
      ->capture_default_str();
  cmd->add_option("--seeds", c->eval.seeds, "Generation runs per row")->capture_default_str();
  cmd->add_option("--clips", c->eval.clips, "Use this many test clips, evenly spaced (0 = all)")->capture_default_str();
  cmd->add_option("--threads", c->eval.threads, "Worker threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--batch", c->eval.batch, "Clips per generator batch (matrix columns)")->capture_default_str();
  cmd->add_option("--temperature", c->eval.temperature, "Generation temperature τ")->capture_default_str();
  cmd->add_option("--fill-temperature", c->eval.fill_temperature,
                  "Reconstruction temperature (0 = deterministic, one run)")
      ->capture_default_str();
  cmd->add_option("--compare-temperature", c->compare_temperature,
                  "Also run the generation rows at this temperature and report both side by side (0 = off)")
      ->capture_default_str();
  cmd->add_option("--gap-clips", c->gaps.clips, "Clips for the real-gap rows (those long enough, evenly spaced)")
      ->capture_default_str();
  cmd->add_flag("--compare-locked", c->compare_locked,
                "Also run the generation rows with planted feet locked live, as the viewer does (at the "
                "--compare-temperature where given), and report them beside the raw ones");
  cmd->add_flag("--no-gaps", c->no_gaps, "Skip the real-gap rows");
  cmd->add_option("--driven-seeds", c->driven_seeds,
                  "Seeds of the driven block: held commands from each model's seed, as the viewer drives "
                  "(0 = skip it)")
      ->capture_default_str();
  cmd->add_flag("--driven-only", c->driven_only, "Run only the driven block (driven.md, driven.json)");
  cmd->add_flag("--save-clips", c->save_clips, "Also write every scored clip as npz under REPORT_DIR/clips/");
  cmd->callback([c] { run_eval(*c); });
}

}  // namespace app
