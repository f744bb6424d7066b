// trainer.h — maximum-likelihood training of a FlowNet on the dataset cache.
//
// Loss: the mean negative log-likelihood per scored frame (nats, standardized units), plus, if asked,
// contact_loss.h's planted-foot term on the flow's mode or a sample. Adam with a
// linear warm-up, then cosine decay to lr·lr_final_fraction at `train_steps`; gradient-norm clipping.
// A progress line (loss, frames/s, ETA) on stderr, a CSV log of training and validation NLL (and the
// validation's planted-foot error of the mode, contact_loss.h), and a
// checkpoint every few minutes and at the end; `resume` continues from the checkpoint.
#pragma once
#include "trainer/contact_loss.h"
#include "trainer/data.h"
#include "trainer/flow.h"
#include "trainer/rollout_loss.h"

#include <set>
#include <string>

namespace flow::train {

// The model options that are plain sizes, with their fields: the CLI's and the continuation check's table.
struct SizeOption {
  const char* name;
  int Hyperparameters::*field;
};
inline constexpr SizeOption kSizeOptions[] = {
    {"--K", &Hyperparameters::flow_steps},
    {"--hidden", &Hyperparameters::hidden},
    {"--history", &Hyperparameters::history},
    {"--sgcn-layers", &Hyperparameters::sgcn_layers},
    {"--sgcn-channels", &Hyperparameters::sgcn_channels},
    {"--stgcn-layers", &Hyperparameters::stgcn_layers},
    {"--stgcn-channels", &Hyperparameters::stgcn_channels},
    {"--predictor", &Hyperparameters::predictor},
};

struct TrainOptions {
  std::string cache;  // dataset cache (docs/dataset.md)
  std::string checkpoint = "model.ckpt";
  std::string log_csv;  // default: checkpoint path + ".csv"
  std::string init;     // a model file to start from (its weights and sizes), not fresh ones
  FlowConfig model;
  // The model options given (kSizeOptions' names, "--variant", "--encoder"). A run continued
  // from a checkpoint (resume) or a model file (init) keeps that model's sizes, and an option asking for
  // another is an error, not ignored. The one change allowed: --predictor adds one to a file without.
  std::set<std::string> sizes_asked;
  WindowShape window;  // window.history is taken from model.hyper.history
  int64_t batch = 32;
  int64_t train_steps = 20000;  // optimizer steps: the schedule's length; training stops here
  double minutes = 0;           // wall-time budget (0: none); stops early, checkpointed
  double lr = 1e-3, lr_final_fraction = 0.05;
  int64_t warmup = 500;
  double clip_norm = 5.0;
  Augmentation augment;
  double contact_weight = 0;  // weight of contact_loss.h's cm² beside the NLL (0: maximum likelihood only)
  ContactRule contact;        // the loss's planted feet and what it scores (validation: its tolerance, the mode)
  double rollout_weight = 0;  // weight of rollout_loss.h's cm² on the model's own rollouts (0: none)
  RolloutRule rollout;        // its length and temperature (its tolerance: the contact loss's)
  double predictor_lr = 1.0;  // the pose predictor's learning rate, a fraction of the schedule's
  int64_t val_every = 500, val_windows = 256;
  double checkpoint_minutes = 5;
  uint64_t seed = 1;
  std::string device = "cpu";  // "cpu" | "cuda"
  int threads = 0;             // 0: libtorch's default
  bool resume = false;
  // --init from a model trained on other data (e.g. the cache adds clips): keep its standardization
  // however far the cache's statistics are from it.
  bool other_data = false;
  bool progress = true;
  std::string command;  // the command line, recorded in the checkpoint (recorded_path.h: no absolute paths)
};

struct TrainSummary {
  int64_t train_steps = 0;            // the optimizer steps taken, in all runs of the checkpoint
  double train_nll = 0, val_nll = 0;  // last logged values (val: NaN without validation clips)
  double val_planted_cm = 0;          // the mode's planted-foot error on them (NaN: none planted)
  double seconds = 0, frames_per_s = 0;
  double first_nll = 0;  // mean NLL over the first logged interval of this run
};

TrainSummary train(const TrainOptions& options);

// Keeps freed memory in the process instead of returning it to the kernel. A training step allocates
// and frees the same few hundred megabytes of tensors every time; glibc serves large blocks by mmap
// and trims the heap's top, so each step paid page faults on fresh pages, which dominated a small
// model's step (bench_torch_train). Process-wide and idempotent; call before training.
void keep_freed_memory();

// Learning rate at `step` (0-based) of the schedule.
double learning_rate(const TrainOptions& options, int64_t step);

}  // namespace flow::train
