// dataset.h — the training/test cache built once from a folder of clips and a split file
// (`flowstep dataset build`), read by the trainer and the evaluation. The file format is
// docs/dataset.md; in short: body-frame features (features.h) of every training clip and its three
// augmentations (augment.h), of every test clip (not augmented), normalization statistics over the
// augmented training clips minus the validation slice, and the clip names in meta_json.
//
// The full Bandai build (716 clips):
//   D=../shared/data/bandai_namco_motiondataset_2
//   flowstep dataset build --data $D --split $D/TEST_SPLIT_proposed.txt -o bandai.npz
#pragma once
#include "flow/motion/features.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace flow {

enum Augment : int { kOriginal = 0, kMirrored = 1, kReversed = 2, kMirroredReversed = 3 };

struct ClipSpan {
  int64_t start = 0, frames = 0;  // rows [start, start + frames) of the split's poses/controls
  int augment = kOriginal;
  int source = 0;       // index into the split's names
  bool is_val = false;  // training split only: the validation slice
};

struct DatasetSplit {
  Eigen::MatrixXf poses;     // kPoseDim x N, column = frame (a C-order (N, 63) array)
  Eigen::MatrixXf controls;  // kControlDim x N
  std::vector<ClipSpan> clips;
  std::vector<std::string> names;  // source clip file names, sorted
};

struct DatasetCache {
  Eigen::VectorXf pose_mean, pose_std;        // kPoseDim
  Eigen::VectorXf control_mean, control_std;  // kControlDim
  Eigen::VectorXf bone_lengths;               // kBones, metres
  DatasetSplit train, test;
  float fps = 20.0f;
  nlohmann::json meta;  // the parsed meta_json
};

struct DatasetOptions {
  std::string data_dir;    // searched recursively for .bvh and .npz clips
  std::string split_file;  // test clips, paths relative to data_dir, one per line, '#' comments
  float fps = 20.0f;
  int threads = 2;
  int validation_every = 20;  // every n-th training source clip (by sorted name) is validation
  FeatureOptions features;
  std::function<void(int done, int total)> progress;  // after each source clip is parsed (any thread, serialized)
};

DatasetCache build_dataset(const DatasetOptions& options);

// The training split's validation clips, which no model trains on, as paths relative to data_dir
// in name order: build_dataset's rule, without building. Model selection belongs on these, never
// on the test split (`flowstep dataset validation` writes them as a split file for `flowstep eval`).
std::vector<std::string> validation_clips(const DatasetOptions& options);

// The clips a split file lists, as normalized paths relative to data_dir, in file order ('#'
// comments and blank lines allowed). A clip that does not exist or is listed twice is an error.
std::vector<std::string> read_split_file(const std::string& split_file, const std::string& data_dir);
void save_dataset_cache(const std::string& path, const DatasetCache& cache);  // atomic
DatasetCache load_dataset_cache(const std::string& path);

}  // namespace flow
