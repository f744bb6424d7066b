// dataset.cpp — building, saving and loading the dataset cache (docs/dataset.md).
//   discovery and split · per-clip work · assembly and statistics · save · load
#include "flow/exchange/dataset.h"

#include "flow/core/error.h"
#include "flow/core/parallel_for.h"
#include "flow/core/stats.h"
#include "flow/exchange/clip_io.h"
#include "flow/io/atomic_write.h"
#include "flow/io/limits.h"
#include "flow/io/npz.h"
#include "flow/motion/augment.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

namespace flow {
namespace {

namespace fs = std::filesystem;

constexpr float kPoseStdFloor = 1e-3f;
constexpr float kControlStdFloor = 1e-4f;

// ---------------------------------------------------------------- discovery and split
struct Source {
  std::string name;      // file name, the clip's identity
  std::string relative;  // path relative to the data folder
  std::string path;
};

std::vector<Source> find_clips(const std::string& data_dir) {
  if (!fs::is_directory(data_dir)) throw file_error(data_dir, 0, "not a folder");
  std::vector<Source> clips;
  for (const auto& entry : fs::recursive_directory_iterator(data_dir)) {
    const std::string ext = entry.path().extension().string();
    if (!entry.is_regular_file() || (ext != ".bvh" && ext != ".npz")) continue;
    // Lexically relative: the clips may be symlinks, which fs::relative would resolve.
    std::string relative = entry.path().string().substr(data_dir.size());
    relative.erase(0, relative.find_first_not_of('/'));
    clips.push_back(
        {entry.path().filename().string(), fs::path(relative).lexically_normal().string(), entry.path().string()});
  }
  std::sort(clips.begin(), clips.end(), [](const Source& a, const Source& b) { return a.name < b.name; });
  for (size_t k = 1; k < clips.size(); ++k)
    if (clips[k].name == clips[k - 1].name)
      throw file_error(data_dir, 0,
                       "two clips named '" + clips[k].name + "' (" + clips[k - 1].relative + ", " + clips[k].relative +
                           "): clip names must be unique");
  if (clips.empty()) throw file_error(data_dir, 0, "no .bvh or .npz clips found");
  return clips;
}

// The relative paths listed in the split file.
std::set<std::string> read_split(const std::string& split_file, const std::string& data_dir) {
  const std::vector<std::string> listed = read_split_file(split_file, data_dir);
  return {listed.begin(), listed.end()};
}

// What each clip under data_dir is for: the test split lists it; otherwise every n-th training clip by
// sorted name is validation (never trained on); the rest train. build_dataset and validation_clips
// both read this, so they cannot disagree.
enum class Role { Train, Validation, Test };

struct SplitPlan {
  std::vector<Source> sources;  // sorted by name
  std::vector<Role> roles;      // one per source
};

SplitPlan plan_split(const DatasetOptions& options) {
  SplitPlan plan{find_clips(options.data_dir), {}};
  const std::set<std::string> test_paths = read_split(options.split_file, options.data_dir);
  const int every = options.validation_every;
  size_t train_index = 0;
  for (const Source& source : plan.sources) {
    if (test_paths.count(source.relative)) {
      plan.roles.push_back(Role::Test);
      continue;
    }
    const bool validation = every > 0 && static_cast<int>(train_index++ % size_t(every)) == every - 1;
    plan.roles.push_back(validation ? Role::Validation : Role::Train);
  }
  if (train_index == 0) throw file_error(options.split_file, 0, "every clip is in the test split: nothing to train on");
  return plan;
}

// ---------------------------------------------------------------- per-clip work
struct Processed {
  std::vector<Features> versions;  // in Augment order; the test split keeps only the original
  Eigen::VectorXd bone_length_sum = Eigen::VectorXd::Zero(kBones);
  int64_t frames = 0;
};

Processed process(const Source& source, bool augment, const DatasetOptions& options) {
  LoadOptions load;
  load.fps = options.fps;
  const Clip clip = load_clip(source.path, load);
  Processed out;
  try {
    Features original = to_features(clip, options.features);
    if (augment) {
      Features mirrored = mirror(original);
      out.versions = {original, mirrored, time_reverse(original), time_reverse(mirrored)};
    } else {
      out.versions = {std::move(original)};
    }
  } catch (const Error& e) {
    throw file_error(source.path, 0, e.what());
  }
  for (int t = 0; t < clip.frames(); ++t)
    for (int b = 0; b < kBones; ++b)
      out.bone_length_sum[b] += (marker_at(clip.markers, t, bone_child(b)) - marker_at(clip.markers, t, bone_parent(b)))
                                    .cast<double>()
                                    .norm();
  out.frames = clip.frames();
  return out;
}

// ---------------------------------------------------------------- assembly and statistics
void fill_split(DatasetSplit& split, const std::vector<Processed*>& clips, const std::vector<bool>& is_val) {
  int64_t total = 0;
  for (const Processed* p : clips)
    for (const Features& f : p->versions) total += f.frames();
  split.poses.resize(kPoseDim, total);
  split.controls.resize(kControlDim, total);
  int64_t row = 0;
  for (size_t s = 0; s < clips.size(); ++s) {
    for (size_t a = 0; a < clips[s]->versions.size(); ++a) {
      const Features& f = clips[s]->versions[a];
      split.poses.middleCols(row, f.frames()) = f.poses;
      split.controls.middleCols(row, f.frames()) = f.controls;
      split.clips.push_back({row, f.frames(), static_cast<int>(a), static_cast<int>(s), is_val[s]});
      row += f.frames();
    }
    clips[s]->versions.clear();  // the copy is made: free the memory early
  }
}

// Mean and standard deviation (floored) of the columns of the non-validation training clips.
RowStats training_stats(const Eigen::MatrixXf& data, const std::vector<ClipSpan>& clips, float floor) {
  RowMoments moments;
  for (const ClipSpan& c : clips)
    if (!c.is_val) add_columns(moments, data.middleCols(c.start, c.frames));
  if (moments.count == 0) throw Error("dataset: no training frames outside the validation slice");
  return floored_stats(moments, floor);
}

nlohmann::json provenance(const std::vector<Source>& sources) {
  const bool bandai =
      std::all_of(sources.begin(), sources.end(), [](const Source& s) { return s.name.rfind("dataset-2_", 0) == 0; });
  if (bandai)
    return {{"license", "CC BY-NC 4.0 (Bandai Namco Research Motiondataset-2; non-commercial use only)"},
            {"citation",
             "Kobayashi et al., Motion Capture Dataset for Practical Use of AI-based Motion Editing "
             "and Stylization, arXiv:2306.08861, 2023"}};
  return {{"license", "see the data folder"}, {"citation", "see the data folder"}};
}

// ---------------------------------------------------------------- load helpers
Eigen::MatrixXf matrix_from(const NpzArchive& a, const std::string& key, int64_t cols, const std::string& path,
                            int64_t rows = -1) {
  const NpyArray& array = npz_get(a, key, path);
  const bool ok = cols == 0 ? array.shape.size() == 1 && (rows < 0 || array.shape[0] == rows)
                            : array.shape.size() == 2 && array.shape[1] == cols && (rows < 0 || array.shape[0] == rows);
  if (!ok) throw file_error(path, 0, "array '" + key + "' has the wrong shape");
  const std::vector<float> v = npy_to_floats(array, path + ": " + key);
  if (cols == 0) return Eigen::Map<const Eigen::VectorXf>(v.data(), array.shape[0]);
  return Eigen::Map<const Eigen::MatrixXf>(v.data(), cols, array.shape[0]);
}

std::vector<int64_t> ints_from(const NpzArchive& a, const std::string& key, size_t count, const std::string& path) {
  const std::vector<int64_t> v = npy_to_ints(npz_get(a, key, path), path + ": " + key);
  if (v.size() != count) throw file_error(path, 0, "array '" + key + "' has the wrong length");
  return v;
}

DatasetSplit load_split(const NpzArchive& a, const std::string& prefix, const nlohmann::json& names,
                        const std::string& path) {
  DatasetSplit split;
  split.poses = matrix_from(a, prefix + "_poses", kPoseDim, path);
  split.controls = matrix_from(a, prefix + "_controls", kControlDim, path, split.poses.cols());
  split.names = names.get<std::vector<std::string>>();
  const NpyArray& spans = npz_get(a, prefix + "_clips", path);
  if (spans.shape.size() != 2 || spans.shape[1] != 2) throw file_error(path, 0, prefix + "_clips must be (M, 2)");
  const size_t m = static_cast<size_t>(spans.shape[0]);
  const std::vector<int64_t> se = npy_to_ints(spans, path);
  const std::vector<int64_t> source = ints_from(a, prefix + "_source", m, path);
  const bool train = prefix == "train";
  const std::vector<int64_t> augment = train ? ints_from(a, "train_augment", m, path) : std::vector<int64_t>(m, 0);
  const std::vector<int64_t> is_val = train ? ints_from(a, "train_is_val", m, path) : std::vector<int64_t>(m, 0);
  for (size_t k = 0; k < m; ++k) {
    const ClipSpan c{se[2 * k], se[2 * k + 1], static_cast<int>(augment[k]), static_cast<int>(source[k]),
                     is_val[k] != 0};
    if (c.start < 0 || c.frames < 1 || c.start + c.frames > split.poses.cols() || c.source < 0 ||
        c.source >= static_cast<int>(split.names.size()) || c.augment < 0 || c.augment > 3)
      throw file_error(path, 0, prefix + " clip " + std::to_string(k) + " is out of range");
    split.clips.push_back(c);
  }
  return split;
}

}  // namespace

DatasetCache build_dataset(const DatasetOptions& options) {
  const SplitPlan plan = plan_split(options);  // fails before the slow part when nothing would train
  const std::vector<Source>& sources = plan.sources;
  const auto is_train = [&](size_t k) { return plan.roles[k] != Role::Test; };
  std::vector<Processed> processed(sources.size());  // the first failure in source order is rethrown
  std::mutex progress_mutex;
  int parsed = 0;
  parallel_for(int(sources.size()), std::clamp(options.threads, 1, 64), [&](int k) {
    processed[size_t(k)] = process(sources[size_t(k)], is_train(size_t(k)), options);
    if (!options.progress) return;
    std::lock_guard<std::mutex> lock(progress_mutex);
    options.progress(++parsed, int(sources.size()));
  });

  DatasetCache cache;
  cache.fps = options.fps;
  std::vector<Processed*> train, test;
  std::vector<bool> train_val, test_val;
  Eigen::VectorXd bone_sum = Eigen::VectorXd::Zero(kBones);
  int64_t bone_frames = 0;
  for (size_t k = 0; k < sources.size(); ++k) {
    DatasetSplit& split = is_train(k) ? cache.train : cache.test;
    const bool val = plan.roles[k] == Role::Validation;
    split.names.push_back(sources[k].name);
    (is_train(k) ? train : test).push_back(&processed[k]);
    (is_train(k) ? train_val : test_val).push_back(val);
    if (is_train(k) && !val) {
      bone_sum += processed[k].bone_length_sum;
      bone_frames += processed[k].frames;
    }
  }
  fill_split(cache.train, train, train_val);
  fill_split(cache.test, test, test_val);
  RowStats pose = training_stats(cache.train.poses, cache.train.clips, kPoseStdFloor);
  RowStats control = training_stats(cache.train.controls, cache.train.clips, kControlStdFloor);
  cache.pose_mean = std::move(pose.mean);
  cache.pose_std = std::move(pose.std);
  cache.control_mean = std::move(control.mean);
  cache.control_std = std::move(control.std);
  cache.bone_lengths = (bone_sum / static_cast<double>(std::max<int64_t>(bone_frames, 1))).cast<float>();

  cache.meta = provenance(sources);
  cache.meta["names"] = {{"train", cache.train.names}, {"test", cache.test.names}};
  cache.meta["fps"] = options.fps;
  cache.meta["data_dir"] = options.data_dir;
  cache.meta["split_file"] = options.split_file;
  cache.meta["feature_options"] = {{"smoothing_s", std::round(options.features.smoothing_s * 1e6) / 1e6}};
  cache.meta["validation_every"] = options.validation_every;
  return cache;
}

std::vector<std::string> validation_clips(const DatasetOptions& options) {
  const SplitPlan plan = plan_split(options);
  std::vector<std::string> validation;
  for (size_t k = 0; k < plan.sources.size(); ++k)
    if (plan.roles[k] == Role::Validation) validation.push_back(plan.sources[k].relative);
  return validation;
}

void save_dataset_cache(const std::string& path, const DatasetCache& cache) {
  NpzArchive a;
  a["pose_mean"] = npy_from_floats({kPoseDim}, cache.pose_mean.data());
  a["pose_std"] = npy_from_floats({kPoseDim}, cache.pose_std.data());
  a["control_mean"] = npy_from_floats({kControlDim}, cache.control_mean.data());
  a["control_std"] = npy_from_floats({kControlDim}, cache.control_std.data());
  a["bone_lengths"] = npy_from_floats({kBones}, cache.bone_lengths.data());
  for (const auto& [prefix, split] : {std::pair{"train", &cache.train}, std::pair{"test", &cache.test}}) {
    const std::string p = prefix;
    const int64_t n = split->poses.cols(), m = static_cast<int64_t>(split->clips.size());
    a[p + "_poses"] = npy_from_floats({n, kPoseDim}, split->poses.data());
    a[p + "_controls"] = npy_from_floats({n, kControlDim}, split->controls.data());
    std::vector<int64_t> spans;
    std::vector<int32_t> source, augment;
    std::string is_val;
    for (const ClipSpan& c : split->clips) {
      spans.insert(spans.end(), {c.start, c.frames});
      source.push_back(c.source);
      augment.push_back(c.augment);
      is_val.push_back(c.is_val ? 1 : 0);
    }
    a[p + "_clips"] = npy_from_ints({m, 2}, spans.data());
    a[p + "_source"] = npy_from_int32({m}, source.data());
    if (p == "train") {
      a["train_augment"] = npy_from_int32({m}, augment.data());
      a["train_is_val"] = npy_from_bytes(is_val);
    }
  }
  a["meta_json"] = npy_from_bytes(cache.meta.dump());
  write_npz(path, a);
}

DatasetCache load_dataset_cache(const std::string& path) {
  const NpzArchive a = read_npz(path);
  DatasetCache cache;
  const NpyArray& meta = npz_get(a, "meta_json", path);
  try {
    cache.meta = nlohmann::json::parse(meta.bytes.begin(), meta.bytes.end());
    cache.fps = cache.meta.at("fps").get<float>();
    if (!(cache.fps >= limits::kMinFps && cache.fps <= limits::kMaxFps))
      throw file_error(path, 0, "meta_json 'fps' " + number_text(cache.fps) + " is outside [1, 1000]");
    cache.train = load_split(a, "train", cache.meta.at("names").at("train"), path);
    cache.test = load_split(a, "test", cache.meta.at("names").at("test"), path);
  } catch (const nlohmann::json::exception& e) {
    throw file_error(path, 0, std::string("bad meta_json: ") + e.what());
  }
  cache.pose_mean = matrix_from(a, "pose_mean", 0, path, kPoseDim);
  cache.pose_std = matrix_from(a, "pose_std", 0, path, kPoseDim);
  cache.control_mean = matrix_from(a, "control_mean", 0, path, kControlDim);
  cache.control_std = matrix_from(a, "control_std", 0, path, kControlDim);
  cache.bone_lengths = matrix_from(a, "bone_lengths", 0, path, kBones);
  return cache;
}

std::vector<std::string> read_split_file(const std::string& split_file, const std::string& data_dir) {
  std::istringstream in(read_file(split_file));
  std::vector<std::string> listed;
  std::set<std::string> seen;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    line = line.substr(0, line.find('#'));
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    line = line.substr(first, line.find_last_not_of(" \t\r") - first + 1);
    const std::string relative = fs::path(line).lexically_normal().string();
    if (!fs::is_regular_file(fs::path(data_dir) / relative))
      throw file_error(split_file, number, "listed clip '" + line + "' does not exist in " + data_dir);
    if (!seen.insert(relative).second) throw file_error(split_file, number, "clip '" + line + "' listed twice");
    listed.push_back(relative);
  }
  return listed;
}

}  // namespace flow
