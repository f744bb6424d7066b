// main.cpp — flowstep-train: libtorch training of the flowstep models, and export to the engine.
//   flowstep-train train --cache CACHE.npz --variant MG|SMG|STMG -o MODEL.ckpt [options]
//   flowstep-train export MODEL.ckpt -o MODEL.safetensors
#include "flow/core/error.h"
#include "flow/io/output_path.h"
#include "trainer/export.h"
#include "trainer/recorded_path.h"
#include "trainer/trainer.h"

#include <CLI/CLI.hpp>

#include <cstdio>

namespace {

std::string command_line(int argc, char** argv) {
  std::string out;
  for (int i = 0; i < argc; ++i) {
    if (i) out += ' ';
    out += argv[i];
  }
  return out;
}

// Model sizes left unset on the command line take the variant's shipped sizes
// (flow::default_hyperparameters), so `--variant STMG` alone trains the proposed STMG.
void add_train_command(CLI::App& root, flow::train::TrainOptions& o, std::string& variant, flow::Hyperparameters& m,
                       std::string& encoder, std::vector<double>& time_warp) {
  auto* cmd = root.add_subcommand("train", "Train a model by maximum likelihood on a dataset cache");
  cmd->add_option("--cache", o.cache, "Dataset cache (flowstep dataset build)")->required();
  cmd->add_option("-o,--checkpoint", o.checkpoint, "Checkpoint to write (and --resume from)")->capture_default_str();
  cmd->add_option("--log", o.log_csv, "CSV log of training and validation NLL (default: checkpoint with .csv)");
  cmd->add_option("--variant", variant, "MG, SMG or STMG")->capture_default_str();
  cmd->add_option("--init", o.init, "Start from this model file's weights (its variant and sizes); fresh Adam state")
      ->check(CLI::ExistingFile);
  cmd->add_option("--K", m.flow_steps, "Flow steps (default: the variant's shipped size)");
  cmd->add_option("--hidden", m.hidden, "LSTM units");
  cmd->add_option("--history", m.history, "History frames T_h");
  cmd->add_option("--sgcn-layers", m.sgcn_layers, "SGCN layers (SMG, STMG)");
  cmd->add_option("--sgcn-channels", m.sgcn_channels, "SGCN channels F_g");
  cmd->add_option("--stgcn-layers", m.stgcn_layers, "History encoder blocks L_p (SMG, STMG)");
  cmd->add_option("--stgcn-channels", m.stgcn_channels, "History encoder channels F_p");
  cmd->add_option("--encoder", encoder, "History encoder: shared (default), per_step (STMG), raw (SMG)")
      ->check(CLI::IsMember({"shared", "per_step", "raw"}));
  cmd->add_option("--predictor", m.predictor,
                  "Hidden width of a pose predictor below the flow (0: none; with --init, added to a file without one; "
                  "beyond the paper)")
      ->check(CLI::Range(0, 4096));
  cmd->add_option("--predictor-lr", o.predictor_lr, "The pose predictor's learning rate as a fraction of --lr")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  // Options that size work are bounded where they enter, the range named in the refusal.
  cmd->add_option("--batch", o.batch, "Windows per batch")->check(CLI::Range(1, 4096))->capture_default_str();
  cmd->add_option("--window", o.window.frames, "Scored frames per window (after T_h history frames)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--steps", o.train_steps, "Optimizer steps (the schedule's length)")
      ->check(CLI::Range(int64_t{1}, int64_t{10000000}))
      ->capture_default_str();
  cmd->add_option("--minutes", o.minutes, "Wall-time budget in minutes (0: none)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  cmd->add_option("--lr", o.lr, "Peak learning rate (Adam)")->capture_default_str();
  cmd->add_option("--lr-final", o.lr_final_fraction, "Final learning rate as a fraction of --lr")
      ->capture_default_str();
  cmd->add_option("--warmup", o.warmup, "Linear warm-up steps")->capture_default_str();
  cmd->add_option("--clip", o.clip_norm, "Gradient-norm clipping")->capture_default_str();
  cmd->add_option("--frame-dropout", o.augment.frame_dropout, "Probability a history frame is dropped")
      ->capture_default_str();
  cmd->add_option("--marker-dropout", o.augment.marker_dropout, "Probability a window's history loses markers")
      ->capture_default_str();
  cmd->add_option("--max-markers", o.augment.max_markers, "Most markers knocked out per window")->capture_default_str();
  cmd->add_option("--limb-dropout", o.augment.limb_dropout,
                  "Probability a window's history loses a whole limb (a leg, both legs, an arm, both arms)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--noise", o.augment.noise, "Gaussian noise std on the history (standardized)")
      ->capture_default_str();
  cmd->add_option("--drift", o.augment.drift,
                  "Std of a slowly wandering error on the history (standardized; beyond the paper)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--drift-frames", o.augment.drift_frames, "Correlation time of --drift, in frames")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--contact-loss", o.contact_weight,
                  "Weight of a planted-foot loss on the flow's mode (or a sample: --contact-temperature), per cm² "
                  "(0: maximum likelihood only; beyond the paper)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--contact-temperature", o.contact.temperature,
                  "The contact loss scores a sample at this temperature (0: the flow's mode)")
      ->check(CLI::Range(0.0, 2.0))
      ->capture_default_str();
  cmd->add_flag("--contact-unobserved", o.contact.unobserved,
                "The contact loss also holds a foot the history misses, judged planted from the data's previous frame");
  cmd->add_option("--contact-tolerance", o.contact.tolerance_m,
                  "Metres a frame under which a foot marker counts as planted")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--rollout-loss", o.rollout_weight,
                  "Weight of a planted-foot loss on the model's own rollouts from each window's start, per cm² "
                  "(0: none; beyond the paper)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--rollout-frames", o.rollout.frames, "Frames of each rollout")
      ->check(CLI::Range(2, 1000))
      ->capture_default_str();
  cmd->add_option("--rollout-temperature", o.rollout.temperature, "Temperature of the rollout's samples (0: the mode)")
      ->check(CLI::Range(0.0, 2.0))
      ->capture_default_str();
  cmd->add_option("--rollout-commanded", o.rollout.commanded,
                  "Fraction of rollouts driven by their window's mean control held constant, as the viewer drives "
                  "(their planted feet judged on the rollout)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--rollout-commanded-tolerance", o.rollout.commanded_tolerance_m,
                  "Metres a frame under which a commanded rollout's generated foot marker counts as planted")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--time-warp", time_warp,
                  "Play each training window back at a random rate in [MIN, MAX], its controls scaled with it "
                  "(beyond the paper: walks at speeds the data lacks)")
      ->expected(2)
      ->check(CLI::Range(0.5, 2.0));
  cmd->add_option("--val-every", o.val_every, "Steps between validation / log rows")
      ->check(CLI::Range(int64_t{1}, int64_t{10000000}))
      ->capture_default_str();
  cmd->add_option("--val-windows", o.val_windows, "Validation windows")
      ->check(CLI::Range(int64_t{1}, int64_t{100000}))
      ->capture_default_str();
  cmd->add_option("--checkpoint-minutes", o.checkpoint_minutes, "Minutes between checkpoints")
      ->check(CLI::Range(0.01, 1e4))
      ->capture_default_str();
  cmd->add_option("--seed", o.seed, "Random seed")->capture_default_str();
  cmd->add_option("--device", o.device, "cpu or cuda")->capture_default_str();
  cmd->add_option("--threads", o.threads, "CPU threads (0: libtorch's default)")->capture_default_str();
  cmd->add_flag("--resume", o.resume, "Continue from the checkpoint if it exists");
  cmd->add_flag("--other-data", o.other_data,
                "With --init: the cache holds other clips than the model was trained on; keep the model's "
                "standardization however far the cache's statistics are from it");
  cmd->add_flag("!--no-progress", o.progress, "No progress line");
  cmd->callback([&o, &variant, &m, &encoder, &time_warp, cmd] {
    if (!time_warp.empty()) {
      if (time_warp[0] > time_warp[1]) throw CLI::ValidationError("--time-warp", "MIN is above MAX");
      o.augment.time_warp_min = time_warp[0];
      o.augment.time_warp_max = time_warp[1];
    }
    o.model.variant = flow::train::variant_from_name(variant);
    o.model.hyper = flow::default_hyperparameters(o.model.variant);
    auto& h = o.model.hyper;
    for (const auto& size : flow::train::kSizeOptions)
      if (cmd->count(size.name) > 0) {
        h.*size.field = m.*size.field;
        o.sizes_asked.insert(size.name);
      }
    for (const char* name : {"--variant", "--encoder"})
      if (cmd->count(name) > 0) o.sizes_asked.insert(name);
    if (encoder == "per_step") h.encoder = flow::HistoryEncoder::PerStep;
    if (encoder == "raw") h.encoder = flow::HistoryEncoder::Raw;
    flow::check_output(o.checkpoint, {{}, {o.cache, o.init}, false, "-o"});
    if (!o.log_csv.empty()) flow::check_output(o.log_csv, {{".csv"}, {o.cache, o.init, o.checkpoint}, false, "--log"});
    const auto s = flow::train::train(o);
    std::printf(
        "trained %lld steps in %.0f s: train NLL %.4f, validation NLL %.4f (planted feet of the mode %.2f cm off), "
        "%.0f frames/s -> %s\n",
        static_cast<long long>(s.train_steps), s.seconds, s.train_nll, s.val_nll, s.val_planted_cm, s.frames_per_s,
        o.checkpoint.c_str());
  });
}

void add_export_command(CLI::App& root, std::string& checkpoint, std::string& output, std::string& weights,
                        const std::string& command) {
  auto* cmd = root.add_subcommand("export", "Write a checkpoint as the engine's model file (safetensors)");
  cmd->add_option("checkpoint", checkpoint, "Checkpoint from flowstep-train train")->required();
  cmd->add_option("-o,--output", output, "Model file to write")->required();
  cmd->add_option("--weights", weights,
                  "LSTM and output matrices as f16 (half the bytes per frame), int8 (LSTM int8, output f16) or f32")
      ->check(CLI::IsMember({"f16", "int8", "f32"}))
      ->capture_default_str();
  cmd->callback([&] {
    flow::check_output(output, {{".safetensors"}, {checkpoint}, false, "-o"});
    flow::train::export_model(checkpoint, output, *flow::parse_weight_format(weights), command);
    std::printf("wrote %s\n", output.c_str());
  });
}

}  // namespace

int main(int argc, char** argv) {
  flow::train::keep_freed_memory();  // without it a step page-faults its tensors in again (trainer.h)
  CLI::App root{"flowstep-train — train flowstep's MG, SMG and STMG models (libtorch)"};
  root.require_subcommand(1);
  flow::train::TrainOptions options;
  flow::Hyperparameters sizes;
  std::string variant = "MG", checkpoint, output, weights = "f16", encoder;
  std::vector<double> time_warp;                                              // --time-warp MIN MAX
  options.command = flow::train::recorded_command(command_line(argc, argv));  // no absolute paths
  add_train_command(root, options, variant, sizes, encoder, time_warp);
  add_export_command(root, checkpoint, output, weights, options.command);
  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return root.exit(e);
  } catch (const flow::Error& e) {
    std::fprintf(stderr, "flowstep-train: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flowstep-train: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
