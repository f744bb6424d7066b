// evaluation.h — the paper's experiment (Table I, Table II, Fig. 3) as a library: rows x clips x seeds.
//
// Rows, for every model (one per *.safetensors file) and missing-marker configuration:
//   ground truth      the test clips themselves (one row)
//   generation        seeded with the clip's first T_h frames, driven by the clip's own controls, the
//                     rest of the clip generated; "complete" past, or each configuration's markers
//                     zeroed in every pose entering the history (generator.h), once per seed
//   reconstruction    the configuration's markers missing on every frame, filled by time reversal
//                     and, as a second row, by forward in-filling (reconstruct.h); deterministic at
//                     the default temperature 0, so run once unless fill_temperature > 0
// Every row is measured over the same span of each clip, frames [T_h, T) (T_h the largest history
// of the models), the frames generation produces; bone lengths against the mean lengths of the
// ground truth over that span (the clip's own skeleton).
// Aggregation of a row, per seed, over clips — as if the clips were one recording:
//   f_est        sum of the clips' f_est;  curve = the sum of the clips' curves
//   vtol95       the first tolerance where the summed curve reaches 0.95 * its maximum
//   mu, sigma    footstep durations pooled over all clips, counted at the row's vtol95
//   bone_rmse    sqrt of the mean squared error over all frames and bones of all clips
//   bone_sigma   the clips' bone sigmas (metrics.h), averaged
//   diverged     clips whose generation diverged
//   log_likelihood        generation: mean over generated frames of the samples' own log p;
//                         reconstruction: of the filled poses (nats, standardized units)
//   truth_log_likelihood  generation: teacher-forced log p of the true frames under the same
//                         (complete or masked) history, the model's test likelihood
//   fill_error_mm         reconstruction: mean distance of the filled markers to the truth, all frames
//   foot_skate            heels' horizontal speed over their contact frames pooled over clips, median
//                         (foot_contact.h); foot_skate_mean its mean, slide_cm per contact
//   *_literal             the footstep statistics without the filter (FootstepOptions::literal)
// and then over seeds: mean and sample standard deviation.
// Work is batched: clips sorted by length are cut into chunks that run as the columns of one
// generator (matrix-matrix products), and the chunks of all rows are shared out over threads.
//
// Contents:  options · inputs · results · running
#pragma once
#include "flow/model/flow_model.h"
#include "flow/model/marker_set.h"
#include "flow/model/reconstruct.h"
#include "flow/motion/features.h"
#include "flow/motion/foot_contact.h"
#include "flow/motion/metrics.h"

#include <functional>
#include <string>
#include <vector>

namespace flow {

// ---------------------------------------------------------------- options
struct EvalOptions {
  std::string models_dir, data_dir, split_file;
  std::vector<std::string> missing = {"legs", "arms", "left-arm", "random:0.3"};  // MARKERS each
  int seeds = 3;                                                                  // generation runs per row
  int clips = 0;               // 0 = every test clip; else this many, evenly spaced over the sorted names
  int threads = 0;             // 0 = the hardware's
  int batch = 16;              // clips per generator (columns)
  float temperature = 1.0f;    // generation τ
  float fill_temperature = 0;  // reconstruction τ (0 = z = 0, deterministic: one run)
  // The sweep past the ground truth's plateau (metrics.h), read with the robust filter and
  // literally (no filter), side by side.
  FootstepOptions footsteps;
  FootContactOptions contacts;      // foot skating (foot_contact.h)
  int protocol_future_frames = 40;  // generated frames kept per clip for the protocol (protocol.h)
  bool generation_only = false;     // only the ground truth and generation rows (a temperature comparison)
  bool lock_feet = false;      // generation locks planted feet live, as the viewer does (foot_lock.h; beyond the paper)
  std::string save_clips_dir;  // when set: every scored clip as npz, <dir>/<row id>/seed<s>/<clip>.npz
  std::function<void(int done, int total)> progress;  // called from the running threads, serialized
};

// ---------------------------------------------------------------- inputs
struct EvalModel {
  std::string name;  // the variant ("MG"), or the file stem when two files share a variant
  std::string path;
  FlowModel model;
};

struct EvalClip {
  std::string name;  // file name without folder and extension
  Clip world;        // at the models' rate, with its controls
  Features features;
  Eigen::VectorXf bone_lengths;  // kBones: mean over the scored span, the reference of every row
};

struct MissingConfig {
  std::string name;  // "complete" or the MARKERS text as given ("legs")
  MarkerMask mask{};
};

enum class Task { GroundTruth, Generation, Reconstruction };
const char* task_name(Task task);  // "ground_truth", "generation", "reconstruction"

struct RowSpec {
  Task task = Task::GroundTruth;
  int model = -1;  // into Evaluation::models
  int config = 0;  // into Evaluation::configs (0 = complete)
  FillMode fill = FillMode::Reverse;
  bool anchor = false;  // reconstruction with anchored holes (reconstruct.h; beyond the paper)
  std::string id;       // "gt", "generation/MG/legs", "reconstruction/MG/legs/reverse", ".../reverse-anchored"
};

// ---------------------------------------------------------------- results
struct ClipScore {
  int clip = 0, frames = 0;  // frames scored
  FootstepStats steps;
  FootstepStats steps_literal;             // the paper's definition, no filter
  SkatePool skate;                         // the heels' contact frames (foot_contact.h)
  Eigen::MatrixXf future;                  // generation with missing markers, seed 0: the first generated frames
  BoneStats bones;                         // per_bone kept
  std::vector<float> heel_speed[2];        // left, right: for the row's pooled durations
  std::vector<float> bone_rmse_over_time;  // per scored frame, over bones (metres)
  double squared_bone_error = 0;           // sum over frames and bones
  double log_likelihood = 0, truth_log_likelihood = 0;  // means; NaN where not applicable
  int diverged_at = -1;
  double fill_error_sum = 0;  // metres, over filled markers and frames
  int fill_count = 0;
  std::string saved_path;  // with save_clips_dir
};

struct Spread {
  double mean = 0, std = 0;
  std::vector<double> per_seed;
};

struct RowSummary {
  Spread f_est, vtol95, mu, sigma, bone_rmse, bone_sigma, diverged, log_likelihood, truth_log_likelihood, fill_error_mm;
  Spread f_est_literal, vtol95_literal, mu_literal, sigma_literal;
  Spread foot_skate, foot_skate_mean, slide_cm;  // m/s, m/s, cm per contact
  Spread skate_ratio;                            // foot_skate against the ground truth's, per seed
  std::vector<double> curve;                     // mean over seeds of the summed f(v_tol), on Evaluation::vtol
  std::vector<double> curve_literal;             // the same without the filter
  std::vector<double> bone_rmse_over_time;       // RMS over seeds and the clips still running, metres
};

struct Row {
  RowSpec spec;
  std::vector<std::vector<ClipScore>> seeds;  // [seed][clip]
  RowSummary summary;
};

struct Evaluation {
  EvalOptions options;
  std::vector<EvalModel> models;
  std::vector<EvalClip> clips;
  std::vector<MissingConfig> configs;  // [0] = complete
  std::vector<Row> rows;               // [0] = ground truth
  std::vector<double> vtol;            // the footstep sweep
  int history = 0;                     // T_h: the scored span starts here
  float fps = 20.0f;
  int threads = 1;
  double load_seconds = 0, run_seconds = 0;
  long long generated_frames = 0;  // every frame a model produced or scored, all rows
};

// ---------------------------------------------------------------- running
// The models (sorted MG, SMG, STMG, then by name), the test clips and the configurations. Throws
// flow::Error for an empty or unreadable folder, a bad split file or MARKERS text, models at
// different frame rates, or a clip not longer than T_h + 1 frames.
Evaluation load_evaluation(const EvalOptions& options);

// Plans the rows, runs them (options.threads), aggregates. Fills rows.
void run_evaluation(Evaluation& eval);

// One row's aggregation from its scores (exposed for tests).
RowSummary summarize_row(const Evaluation& eval, const Row& row);

// A sub-folder name for a row id (slashes and colons made safe).
std::string row_folder(const std::string& id);

}  // namespace flow
