// data.h — training windows cut from the dataset cache (docs/dataset.md).
//
// The cache already holds every training clip with its mirrored / time-reversed augmentations;
// clips marked train_is_val form the validation slice and never reach the optimizer. A window is
// T_h + T consecutive frames of one clip: T_h frames of history, then T scored frames. Clips shorter
// than that are padded by repeating their last frame, and the padded frames get weight 0.
//
// Contents: the loaded cache · window sampling · batches (with MoGlow's data dropout) · seed clip
#pragma once
#include "trainer/cond.h"

#include <nlohmann/json.hpp>

#include <random>
#include <string>
#include <vector>

namespace flow::train {

struct ClipRange {
  int64_t start = 0, frames = 0;  // rows in the pose / control arrays
  int32_t source = 0, augment = 0;
};

struct TrainingData {
  std::string path;
  float fps = 20.0f;
  torch::Tensor pose_mean, pose_std, control_mean, control_std;  // (63), (63), (3), (3)
  torch::Tensor bone_lengths;                                    // (20) metres
  torch::Tensor poses, controls;  // (N, 63), (N, 3): standardized, every training-split row
  torch::Tensor masked_pose;      // (63): a missing marker's standardized value, -mean/std
  std::vector<ClipRange> train, validation;
  std::vector<std::string> source_names;  // names.train
  nlohmann::json meta;                    // meta_json
  // A real training clip's first frames, raw body-frame features: the model file's seed.
  std::string seed_name;
  torch::Tensor seed_poses, seed_controls;  // (S, 63), (S, 3)
};

// Reads and checks the cache; throws flow::Error naming the file and the problem.
TrainingData load_training_data(const std::string& cache_path, int64_t seed_frames = 200);

// Standardizes the data with other statistics (a model trained further keeps the standardization its
// weights were learned in): poses, controls and masked_pose are redone, the statistics replaced.
void restandardize(TrainingData& data, const torch::Tensor& pose_mean, const torch::Tensor& pose_std,
                   const torch::Tensor& control_mean, const torch::Tensor& control_std);

struct WindowShape {
  int64_t history = 10;  // T_h
  int64_t frames = 40;   // T, scored frames per window
  int64_t length() const { return history + frames; }
};

struct Window {
  int32_t clip = 0;   // index into the clip list the window was cut from
  int64_t start = 0;  // first frame (of the history) within the clip
};

// Random windows, every valid start of every clip equally likely (clips with fewer than T_h + 1
// frames have none).
std::vector<Window> sample_windows(const std::vector<ClipRange>& clips, const WindowShape& shape, int64_t count,
                                   std::mt19937_64& rng);
// Non-overlapping windows tiling every clip, at most `limit` (evenly spread): a fixed validation set.
std::vector<Window> tiled_windows(const std::vector<ClipRange>& clips, const WindowShape& shape, int64_t limit);

// MoGlow's data dropout and the missing-marker augmentation, applied to the history only.
struct Augmentation {
  double frame_dropout = 0.1;   // probability that a history frame is replaced by all-missing markers
  double marker_dropout = 0.1;  // probability that a window loses 1..max_markers markers throughout
  int max_markers = 4;
  double limb_dropout = 0.0;  // probability that a window loses a whole limb preset throughout (a leg, both legs, ...)
  double noise = 0.0;         // std of Gaussian noise added to the history (standardized units)
  // A slowly wandering error on the history and its clean newest frame (standardized units, each coordinate
  // an AR(1) over the window with this stationary std and correlation time): what a free-running model's
  // own frames carry, so that it learns to pull a drifted marker back (beyond the paper).
  double drift = 0.0;
  double drift_frames = 20.0;
  // Each window played back at a random rate in [min, max] (uniform; 1: off), poses interpolated and
  // the per-frame controls scaled with it: walks at speeds and cadences the data lacks (beyond the paper).
  double time_warp_min = 1.0;
  double time_warp_max = 1.0;
  bool time_warped() const { return time_warp_min != 1.0 || time_warp_max != 1.0; }
};

struct Batch {
  torch::Tensor x;       // (T·B, 63) standardized poses of the scored frames, time-major
  Context context;       // their histories and controls
  torch::Tensor weight;  // (T·B) 1 for a real frame, 0 for padding
};

// Gathers the windows into a batch on `device`; `augment` null: no augmentation (validation).
Batch make_batch(const TrainingData& data, const std::vector<ClipRange>& clips, const std::vector<Window>& windows,
                 const WindowShape& shape, const Augmentation* augment, torch::Device device);

}  // namespace flow::train
