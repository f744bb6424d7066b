// train_cache.h — a tiny synthetic dataset cache (docs/dataset.md) for the trainer's tests: smooth
// periodic "motion" whose next frame is predictable from its history, so a few training steps
// visibly lower the NLL. Clip 5 is validation; clip 6 is shorter than a window (padding).
// stats_jitter states the same data's statistics a little off (means shifted by that many standard
// deviations, deviations scaled by 1 + it), as a cache rebuilt on another host can.
// tiny_training: a few seconds' run on it (dir/cache.npz) of a model a few kilobytes large.
#pragma once
#include "flow/io/npz.h"
#include "flow/motion/skeleton.h"
#include "trainer/trainer.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace testdata {

inline void write_synthetic_cache(const std::string& path, uint64_t seed = 7, float stats_jitter = 0.0f) {
  const std::vector<int64_t> frames = {60, 48, 55, 64, 50, 40, 9};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  std::vector<float> base(flow::kPoseDim), phase(flow::kPoseDim);
  for (int i = 0; i < flow::kPoseDim; ++i) {
    base[i] = 0.5f * uniform(rng);
    phase[i] = 3.0f * uniform(rng);
  }
  std::vector<float> poses, controls;
  std::vector<int64_t> clips;
  std::vector<int32_t> augment, source;
  std::string is_val;
  int64_t row = 0;
  for (size_t c = 0; c < frames.size(); ++c) {
    const float freq = 0.25f + 0.03f * static_cast<float>(c);
    for (int64_t t = 0; t < frames[c]; ++t) {
      for (int i = 0; i < flow::kPoseDim; ++i)
        poses.push_back(base[i] + 0.1f * std::sin(freq * static_cast<float>(t) + phase[i]));
      controls.insert(controls.end(), {0.06f + 0.01f * std::sin(freq * t), 0.002f * std::cos(freq * t), 0.01f * freq});
    }
    clips.insert(clips.end(), {row, frames[c]});
    row += frames[c];
    augment.push_back(static_cast<int32_t>(c % 4));
    source.push_back(static_cast<int32_t>(c));
    is_val.push_back(c == 5 ? 1 : 0);
  }
  auto stats = [&](const std::vector<float>& v, int dim, std::vector<float>& mean, std::vector<float>& std) {
    mean.assign(dim, 0.0f);
    std.assign(dim, 0.0f);
    const size_t n = v.size() / dim;
    for (size_t r = 0; r < n; ++r)
      for (int d = 0; d < dim; ++d) mean[d] += v[r * dim + d] / n;
    for (size_t r = 0; r < n; ++r)
      for (int d = 0; d < dim; ++d) std[d] += (v[r * dim + d] - mean[d]) * (v[r * dim + d] - mean[d]) / n;
    for (auto& s : std) s = std::max(1e-3f, std::sqrt(s));
  };
  std::vector<float> pose_mean, pose_std, control_mean, control_std, bones(flow::kBones, 0.25f);
  stats(poses, flow::kPoseDim, pose_mean, pose_std);
  stats(controls, flow::kControlDim, control_mean, control_std);
  for (int d = 0; d < flow::kPoseDim; ++d) pose_mean[d] += stats_jitter * pose_std[d], pose_std[d] *= 1 + stats_jitter;
  const int64_t m = static_cast<int64_t>(frames.size());
  const std::string meta = R"json({"names": {"train": ["a_walk_normal_001.bvh", "b.bvh", "c.bvh", "d.bvh",
      "e.bvh", "f.bvh", "g.bvh"], "test": ["t.bvh"]}, "fps": 20, "data_dir": "synthetic", "split_file": "none",
      "license": "CC0 (synthetic test data)", "citation": "none"})json";
  const int64_t test_clip[2] = {0, 10};
  const int32_t test_source = 0;
  flow::NpzArchive npz;
  npz["pose_mean"] = flow::npy_from_floats({flow::kPoseDim}, pose_mean.data());
  npz["pose_std"] = flow::npy_from_floats({flow::kPoseDim}, pose_std.data());
  npz["control_mean"] = flow::npy_from_floats({flow::kControlDim}, control_mean.data());
  npz["control_std"] = flow::npy_from_floats({flow::kControlDim}, control_std.data());
  npz["bone_lengths"] = flow::npy_from_floats({flow::kBones}, bones.data());
  npz["train_poses"] = flow::npy_from_floats({row, flow::kPoseDim}, poses.data());
  npz["train_controls"] = flow::npy_from_floats({row, flow::kControlDim}, controls.data());
  npz["train_clips"] = flow::npy_from_ints({m, 2}, clips.data());
  npz["train_augment"] = flow::npy_from_int32({m}, augment.data());
  npz["train_source"] = flow::npy_from_int32({m}, source.data());
  npz["train_is_val"] = flow::npy_from_bytes(is_val);
  npz["test_poses"] = flow::npy_from_floats({10, flow::kPoseDim}, poses.data());
  npz["test_controls"] = flow::npy_from_floats({10, flow::kControlDim}, controls.data());
  npz["test_clips"] = flow::npy_from_ints({1, 2}, test_clip);
  npz["test_source"] = flow::npy_from_int32({1}, &test_source);
  npz["meta_json"] = flow::npy_from_bytes(meta);
  flow::write_npz(path, npz);
}

// K 3, LSTM 12, T_h 4, 2 SGCN layers of 4, 2 encoder blocks of 5: every part of a variant, tiny.
inline flow::train::FlowConfig tiny_config(flow::Variant variant) {
  flow::train::FlowConfig c{variant, {}};
  c.hyper = {3, 12, 4, 2, 4, 2, 5};  // K, hidden, history, L_g, F_g, L_p, F_p
  return c;
}

inline flow::train::TrainOptions tiny_training(const std::string& dir, flow::Variant variant, int64_t train_steps) {
  flow::train::TrainOptions o;
  o.cache = dir + "/cache.npz";
  o.checkpoint = dir + "/" + flow::variant_name(variant) + ".ckpt";
  o.model = tiny_config(variant);
  o.window.frames = 8;
  o.batch = 8;
  o.train_steps = train_steps;
  o.lr = 3e-3;
  o.warmup = 5;
  o.val_every = 10;
  o.val_windows = 16;
  o.progress = false;
  o.threads = 1;
  return o;
}

}  // namespace testdata
