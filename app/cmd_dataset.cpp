// cmd_dataset.cpp — `flowstep dataset build --data DIR --split FILE -o CACHE [--fps 20] [--threads N]`:
// the training/test cache of docs/dataset.md (flow/exchange/dataset.h); `flowstep dataset validation
// --data DIR --split FILE -o LIST`: the validation clips as a split file, for model selection.
#include "app/commands.h"
#include "app/progress.h"
#include "flow/core/error.h"
#include "flow/exchange/dataset.h"
#include "flow/io/atomic_write.h"
#include "flow/io/output_path.h"

#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>

namespace app {
namespace {

struct BuildOptions {
  flow::DatasetOptions dataset;
  std::string output;
};

int64_t count_validation(const flow::DatasetSplit& split) {
  int64_t n = 0;
  for (const flow::ClipSpan& c : split.clips) n += c.is_val;
  return n;
}

void run_build(const BuildOptions& o) {
  if (!(o.dataset.fps > 0 && o.dataset.fps <= 1000)) throw flow::Error("--fps must be in (0, 1000]");
  flow::check_output(o.output, {{".npz"}, {o.dataset.split_file}, false, "-o"});
  const auto start = std::chrono::steady_clock::now();
  ProgressLine progress("dataset build: parsing clips");
  flow::DatasetOptions options = o.dataset;
  options.progress = [&progress](int done, int total) { update_progress(progress, done, total); };
  const flow::DatasetCache cache = flow::build_dataset(options);
  finish_progress(progress);
  flow::save_dataset_cache(o.output, cache);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr,
               "%s: %zu train clips (%zu with augmentations, %lld of them validation; %lld frames), %zu test clips "
               "(%lld frames) at %g fps, built in %.1f s\n",
               o.output.c_str(), cache.train.names.size(), cache.train.clips.size(),
               static_cast<long long>(count_validation(cache.train)), static_cast<long long>(cache.train.poses.cols()),
               cache.test.names.size(), static_cast<long long>(cache.test.poses.cols()), cache.fps, seconds);
}

void run_validation(const BuildOptions& o) {
  flow::check_output(o.output, {{}, {o.dataset.split_file}, false, "-o"});
  const std::vector<std::string> clips = flow::validation_clips(o.dataset);
  flow::write_file_atomically(o.output, [&](std::ostream& out) {
    out << "# The validation clips of the training split (one in " << o.dataset.validation_every
        << " training clips, by name; no model trains on them), beside the test split " << o.dataset.split_file
        << ".\n# Select models on these, never on the test split: flowstep eval --split THIS_FILE\n";
    for (const std::string& clip : clips) out << clip << "\n";
  });
  std::fprintf(stderr, "%s: %zu validation clips\n", o.output.c_str(), clips.size());
}

}  // namespace

void add_dataset_command(CLI::App& root) {
  CLI::App* dataset = root.add_subcommand("dataset", "Training data: build the cache the trainer and evaluation read");
  dataset->require_subcommand(1);
  auto options = std::make_shared<BuildOptions>();
  options->dataset.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  CLI::App* build = dataset->add_subcommand(
      "build", "Parse every clip under --data, resample, compute features and augmentations, write one npz");
  build->add_option("--data", options->dataset.data_dir, "Folder of .bvh/.npz clips (searched recursively)")
      ->required();
  build
      ->add_option("--split", options->dataset.split_file,
                   "Test split: clip paths relative to --data, one per line, '#' comments")
      ->required();
  build->add_option("-o,--output", options->output, "Cache file (.npz, written atomically)")->required();
  build->add_option("--fps", options->dataset.fps, "Model frame rate")->capture_default_str();
  build->add_option("--threads", options->dataset.threads, "Parsing threads")->capture_default_str();
  build->footer(
      "Full Bandai build:\n  flowstep dataset build --data ../shared/data/bandai_namco_motiondataset_2 \\\n"
      "    --split ../shared/data/bandai_namco_motiondataset_2/TEST_SPLIT_proposed.txt -o bandai.npz\n");
  build->callback([options] { run_build(*options); });

  CLI::App* validation = dataset->add_subcommand(
      "validation", "Write the training split's validation clips (never trained on) as a split file for flowstep eval");
  validation->add_option("--data", options->dataset.data_dir, "Folder of .bvh/.npz clips (searched recursively)")
      ->required();
  validation->add_option("--split", options->dataset.split_file, "Test split, as for dataset build")->required();
  validation->add_option("-o,--output", options->output, "Split file to write (atomically)")->required();
  validation->callback([options] { run_validation(*options); });
}

}  // namespace app
