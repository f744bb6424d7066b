// data.cpp — the cache reader, window sampling and batch assembly.
#include "trainer/data.h"

#include "flow/core/error.h"
#include "flow/io/npz.h"
#include "flow/model/marker_set.h"
#include "flow/motion/skeleton.h"

#include <algorithm>
#include <cmath>

namespace flow::train {
namespace {

// A float array of the cache with its shape checked: `dims` with -1 for "any".
torch::Tensor float_array(const NpzArchive& npz, const std::string& path, const std::string& name,
                          const std::vector<int64_t>& dims) {
  const NpyArray& a = npz_get(npz, name, path);
  bool ok = a.shape.size() == dims.size();
  for (size_t i = 0; ok && i < dims.size(); ++i) ok = dims[i] < 0 || a.shape[i] == dims[i];
  if (!ok) throw file_error(path, 0, "array '" + name + "' has an unexpected shape");
  std::vector<float> values = npy_to_floats(a, path + ": " + name);
  return torch::from_blob(values.data(), {static_cast<int64_t>(values.size())}, torch::kFloat32).clone().view(a.shape);
}

std::vector<int64_t> int_array(const NpzArchive& npz, const std::string& path, const std::string& name, int64_t count,
                               int64_t columns) {
  const NpyArray& a = npz_get(npz, name, path);
  const bool ok = columns == 1 ? a.shape.size() == 1 && a.shape[0] == count
                               : a.shape.size() == 2 && a.shape[0] == count && a.shape[1] == columns;
  if (!ok) throw file_error(path, 0, "array '" + name + "' has an unexpected shape");
  return npy_to_ints(a, path + ": " + name);
}

// The seed: the first frames of an original (not augmented) training clip, a normal walk if any.
void choose_seed(TrainingData& data, const torch::Tensor& raw_poses, const torch::Tensor& raw_controls,
                 int64_t seed_frames) {
  const ClipRange* best = nullptr;
  for (const ClipRange& c : data.train) {
    if (c.augment != 0) continue;
    const std::string& name = data.source_names[c.source];
    const bool walk = name.find("walk_normal") != std::string::npos;
    if (!best || (walk && data.source_names[best->source].find("walk_normal") == std::string::npos)) best = &c;
    if (walk) break;
  }
  if (!best) best = &data.train.front();
  const int64_t frames = std::min(best->frames, seed_frames);
  data.seed_name = data.source_names[best->source];
  data.seed_poses = raw_poses.narrow(0, best->start, frames).clone();
  data.seed_controls = raw_controls.narrow(0, best->start, frames).clone();
}

}  // namespace

TrainingData load_training_data(const std::string& path, int64_t seed_frames) {
  const NpzArchive npz = read_npz(path);
  TrainingData data;
  data.path = path;
  data.pose_mean = float_array(npz, path, "pose_mean", {kPoseDim});
  data.pose_std = float_array(npz, path, "pose_std", {kPoseDim});
  data.control_mean = float_array(npz, path, "control_mean", {kControlDim});
  data.control_std = float_array(npz, path, "control_std", {kControlDim});
  data.bone_lengths = float_array(npz, path, "bone_lengths", {kBones});
  auto raw_poses = float_array(npz, path, "train_poses", {-1, kPoseDim});
  auto raw_controls = float_array(npz, path, "train_controls", {raw_poses.size(0), kControlDim});
  if ((data.pose_std <= 0).any().item<bool>() || (data.control_std <= 0).any().item<bool>())
    throw file_error(path, 0, "pose_std / control_std must be positive");

  const int64_t rows = raw_poses.size(0);
  const int64_t clips =
      npz_get(npz, "train_clips", path).shape.empty() ? 0 : npz_get(npz, "train_clips", path).shape[0];
  auto ranges = int_array(npz, path, "train_clips", clips, 2);
  auto augment = int_array(npz, path, "train_augment", clips, 1);
  auto source = int_array(npz, path, "train_source", clips, 1);
  auto is_val = int_array(npz, path, "train_is_val", clips, 1);

  const NpyArray& meta = npz_get(npz, "meta_json", path);
  try {
    data.meta = nlohmann::json::parse(std::string(meta.bytes.begin(), meta.bytes.end()));
    data.source_names = data.meta.at("names").at("train").get<std::vector<std::string>>();
    if (data.meta.contains("fps")) data.fps = data.meta.at("fps").get<float>();
  } catch (const nlohmann::json::exception& e) {
    throw file_error(path, 0, std::string("meta_json: ") + e.what());
  }

  for (int64_t i = 0; i < clips; ++i) {
    ClipRange c{ranges[2 * i], ranges[2 * i + 1], static_cast<int32_t>(source[i]), static_cast<int32_t>(augment[i])};
    if (c.start < 0 || c.frames < 1 || c.start + c.frames > rows)
      throw file_error(path, 0, "train_clips row " + std::to_string(i) + " lies outside train_poses");
    if (c.source < 0 || c.source >= static_cast<int32_t>(data.source_names.size()))
      throw file_error(path, 0, "train_source row " + std::to_string(i) + " is not a valid name index");
    (is_val[i] ? data.validation : data.train).push_back(c);
  }
  if (data.train.empty()) throw file_error(path, 0, "no training clips (all are validation?)");

  choose_seed(data, raw_poses, raw_controls, seed_frames);
  data.poses = (raw_poses - data.pose_mean) / data.pose_std;
  data.controls = (raw_controls - data.control_mean) / data.control_std;
  data.masked_pose = -data.pose_mean / data.pose_std;
  return data;
}

void restandardize(TrainingData& data, const torch::Tensor& pose_mean, const torch::Tensor& pose_std,
                   const torch::Tensor& control_mean, const torch::Tensor& control_std) {
  data.poses = (data.poses * data.pose_std + data.pose_mean - pose_mean) / pose_std;
  data.controls = (data.controls * data.control_std + data.control_mean - control_mean) / control_std;
  data.pose_mean = pose_mean.clone();
  data.pose_std = pose_std.clone();
  data.control_mean = control_mean.clone();
  data.control_std = control_std.clone();
  data.masked_pose = -data.pose_mean / data.pose_std;
}

std::vector<Window> sample_windows(const std::vector<ClipRange>& clips, const WindowShape& shape, int64_t count,
                                   std::mt19937_64& rng) {
  std::vector<int64_t> cumulative;  // cumulative[i] = valid starts in clips [0, i]
  int64_t total = 0;
  for (const ClipRange& c : clips) {
    if (c.frames > shape.history) total += std::max<int64_t>(1, c.frames - shape.length() + 1);
    cumulative.push_back(total);
  }
  if (total == 0) throw Error("no clip is longer than the history (" + std::to_string(shape.history) + " frames)");
  std::uniform_int_distribution<int64_t> pick(0, total - 1);
  std::vector<Window> windows;
  windows.reserve(count);
  for (int64_t i = 0; i < count; ++i) {
    const int64_t r = pick(rng);
    const auto clip = std::upper_bound(cumulative.begin(), cumulative.end(), r) - cumulative.begin();
    const int64_t before = clip == 0 ? 0 : cumulative[clip - 1];
    windows.push_back({static_cast<int32_t>(clip), r - before});
  }
  return windows;
}

std::vector<Window> tiled_windows(const std::vector<ClipRange>& clips, const WindowShape& shape, int64_t limit) {
  std::vector<Window> all;
  for (size_t i = 0; i < clips.size(); ++i)
    for (int64_t s = 0; s + shape.history < clips[i].frames; s += shape.frames)
      all.push_back({static_cast<int32_t>(i), s});
  if (static_cast<int64_t>(all.size()) <= limit) return all;
  std::vector<Window> spread;
  for (int64_t i = 0; i < limit; ++i) spread.push_back(all[i * all.size() / limit]);
  return spread;
}

// The limb presets a window may lose whole: what a user knocks out in the viewer and the
// evaluation's "legs" condition, so robust models see it in training.
static torch::Tensor limb_presets() {
  static const char* names[] = {"left-leg", "right-leg", "legs", "left-arm", "right-arm", "arms"};
  auto presets = torch::zeros({6, kMarkers}, torch::kBool);
  for (int64_t i = 0; i < 6; ++i) {
    const MarkerMask mask = parse_markers(names[i]);
    for (int m = 0; m < kMarkers; ++m) presets[i][m] = mask[m];
  }
  return presets;
}

// (batch, length, 63): each value an AR(1) over the frames, stationary with std `sigma`, its correlation
// falling by 1/e every `frames` frames.
static torch::Tensor wandering_error(int64_t batch, int64_t length, double sigma, double frames) {
  const double rho = std::exp(-1.0 / frames);
  auto steps = torch::randn({batch, length, kPoseDim}) * (sigma * std::sqrt(1.0 - rho * rho));
  std::vector<torch::Tensor> error{torch::randn({batch, kPoseDim}) * sigma};
  for (int64_t j = 1; j < length; ++j) error.push_back(rho * error.back() + steps.select(1, j));
  return torch::stack(error, 1);
}

// The history frames' poses after data dropout: whole frames, a few markers or a whole limb for
// the whole window become "missing" (raw position 0, the engine's convention), plus optional noise.
// `clean` gets the same poses with only the markers missing (what the engine would see: it never
// drops a frame or adds noise), for Context::clean_newest.
static torch::Tensor augment_history(const torch::Tensor& poses, const torch::Tensor& masked, const Augmentation& a,
                                     torch::Tensor& clean) {
  const int64_t batch = poses.size(0), length = poses.size(1);
  auto markers = torch::zeros({batch, kMarkers}, torch::kBool);  // missing for the whole window
  if (a.marker_dropout > 0 && a.max_markers > 0) {
    auto chosen = torch::rand({batch}) < a.marker_dropout;
    auto count = torch::randint(1, a.max_markers + 1, {batch}, torch::kLong);
    auto rank =
        torch::rand({batch, kMarkers}).argsort(int64_t{1}).argsort(int64_t{1});  // a random permutation per window
    markers |= (rank < count.unsqueeze(1)) & chosen.unsqueeze(1);
  }
  if (a.limb_dropout > 0) {
    static const torch::Tensor presets = limb_presets();
    auto chosen = torch::rand({batch}) < a.limb_dropout;
    auto knocked = presets.index_select(0, torch::randint(0, presets.size(0), {batch}, torch::kLong));
    markers |= knocked & chosen.unsqueeze(1);
  }
  auto missing = markers.unsqueeze(1).expand({batch, length, kMarkers});
  // Observed markers carry the drift, if any; missing ones take the masked value exactly, as in the
  // engine, so carried_pose never mistakes one for an observed marker.
  const auto drifted = a.drift > 0 ? poses + wandering_error(batch, length, a.drift, a.drift_frames) : poses;
  const auto mask_poses = [&](const torch::Tensor& which) {
    auto per_value = which.unsqueeze(3).expand({batch, length, kMarkers, 3}).reshape({batch, length, kPoseDim});
    return torch::where(per_value, masked.view({1, 1, kPoseDim}).expand_as(poses), drifted);
  };
  clean = mask_poses(missing);
  if (a.frame_dropout > 0)
    missing = missing | (torch::rand({batch, length, 1}) < a.frame_dropout).expand({batch, length, kMarkers});
  auto out = mask_poses(missing);
  if (a.noise > 0) out = out + a.noise * torch::randn_like(out);
  return out;
}

// The rows a window reads: frame j of window b sits at clip position start + j·rate, between rows
// lower[b][j] and lower + 1 with weight `upper`; positions past the clip's last frame are padding.
struct WindowRows {
  torch::Tensor lower, upper_row, upper, rate;  // (B, L) long, (B, L) long, (B, L) float, (B) float
  torch::Tensor weight;                         // (B, T): 1 for a real scored frame
};

static WindowRows window_rows(const std::vector<ClipRange>& clips, const std::vector<Window>& windows,
                              const WindowShape& shape, const Augmentation* augment) {
  const int64_t batch = static_cast<int64_t>(windows.size()), length = shape.length(), th = shape.history;
  WindowRows r{torch::empty({batch, length}, torch::kLong), torch::empty({batch, length}, torch::kLong),
               torch::zeros({batch, length}), torch::ones({batch}), torch::empty({batch, shape.frames})};
  if (augment && augment->time_warped())
    r.rate = augment->time_warp_min + (augment->time_warp_max - augment->time_warp_min) * torch::rand({batch});
  auto lower = r.lower.accessor<int64_t, 2>(), upper_row = r.upper_row.accessor<int64_t, 2>();
  auto upper = r.upper.accessor<float, 2>(), w = r.weight.accessor<float, 2>();
  auto rate = r.rate.accessor<float, 1>();
  for (int64_t b = 0; b < batch; ++b) {
    const ClipRange& c = clips[windows[b].clip];
    for (int64_t j = 0; j < length; ++j) {
      const double at = static_cast<double>(windows[b].start) + j * static_cast<double>(rate[b]);
      const int64_t below = std::min(static_cast<int64_t>(at), c.frames - 1);  // pad with the last frame
      lower[b][j] = c.start + below;
      upper_row[b][j] = c.start + std::min(below + 1, c.frames - 1);
      upper[b][j] = below < c.frames - 1 ? static_cast<float>(at - below) : 0.0f;
      if (j >= th) w[b][j - th] = at <= c.frames - 1 ? 1.0f : 0.0f;
    }
  }
  return r;
}

Batch make_batch(const TrainingData& data, const std::vector<ClipRange>& clips, const std::vector<Window>& windows,
                 const WindowShape& shape, const Augmentation* augment, torch::Device device) {
  const int64_t batch = static_cast<int64_t>(windows.size()), length = shape.length();
  const int64_t th = shape.history, frames = shape.frames;
  const WindowRows rows = window_rows(clips, windows, shape, augment);
  const auto gather = [&](const torch::Tensor& table, int64_t width) {
    auto below = table.index_select(0, rows.lower.view({-1})).view({batch, length, width});
    auto above = table.index_select(0, rows.upper_row.view({-1})).view({batch, length, width});
    return torch::lerp(below, above, rows.upper.unsqueeze(2));
  };
  auto poses = gather(data.poses, kPoseDim);
  auto controls = gather(data.controls, kControlDim);
  const torch::Tensor weight = rows.weight;
  if (augment && augment->time_warped()) {  // a frame now spans `rate` source frames: scale the raw controls
    const auto mean = data.control_mean.view({1, 1, kControlDim}), std = data.control_std.view({1, 1, kControlDim});
    controls = ((controls * std + mean) * rows.rate.view({batch, 1, 1}) - mean) / std;
  }
  torch::Tensor clean;
  auto past = augment ? augment_history(poses, data.masked_pose, *augment, clean) : poses;

  // Frame t's history is window frames [t, t + T_h), its controls [t, t + T_h]; rows time-major.
  auto history =
      past.narrow(1, 0, length - 1).unfold(1, th, 1).permute({1, 0, 3, 2}).reshape({frames * batch, th, kPoseDim});
  auto ctrl = controls.unfold(1, th + 1, 1).permute({1, 0, 3, 2}).reshape({frames * batch, (th + 1) * kControlDim});
  auto x = poses.narrow(1, th, frames).transpose(0, 1).reshape({frames * batch, kPoseDim});
  Batch out;
  out.x = x.to(device);
  out.context = {history.to(device), ctrl.to(device), frames, {}, {}};
  if (augment)  // frame t's newest history frame is window frame t + T_h - 1
    out.context.clean_newest =
        clean.narrow(1, th - 1, frames).transpose(0, 1).reshape({frames * batch, kPoseDim}).to(device);
  out.weight = weight.t().reshape({frames * batch}).to(device);
  return out;
}

}  // namespace flow::train
