// generator.cpp — the streaming generator and teacher-forced scoring (see generator.h).
//
// Contents:  pose and root helpers · the context windows · making and seeding · stepping · scoring
#include "flow/model/generator.h"

#include "flow/core/error.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>

namespace flow {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// ---------------------------------------------------------------- pose and root helpers
// False for NaN/Inf or a bone outside [ref / limit, ref * limit]; bones of unknown length
// (ref <= 0) are not checked.
bool plausible_pose(const FlowModel& model, const float* pose, float limit) {
  for (int i = 0; i < kPoseDim; ++i)
    if (!std::isfinite(pose[i])) return false;
  for (int b = 0; b < kBones && b < model.bone_lengths.size(); ++b) {
    const float ref = model.bone_lengths[b];
    if (!(ref > 0)) continue;
    const float* child = pose + 3 * bone_child(b);
    const float* parent = pose + 3 * bone_parent(b);
    const float dx = child[0] - parent[0], dy = child[1] - parent[1], dz = child[2] - parent[2];
    const float length = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (!(length <= limit * ref && length * limit >= ref)) return false;
  }
  return true;
}

// ---------------------------------------------------------------- the context windows
// A raw body-frame pose, masked markers at the body-frame origin, standardized.
void standardize_pose(const FlowModel& model, const float* raw, const MarkerMask& missing, float* out) {
  for (int i = 0; i < kPoseDim; ++i) {
    const float value = missing[size_t(i / 3)] ? 0.0f : raw[i];
    out[i] = (value - model.norm.pose_mean[i]) / model.norm.pose_std[i];
  }
}

void standardize_control(const FlowModel& model, const float* raw, float* out) {
  for (int i = 0; i < kControlDim; ++i) out[i] = (raw[i] - model.norm.control_mean[i]) / model.norm.control_std[i];
}

// Slides column b's history one frame and appends `raw` (masked, standardized) as the newest.
void push_history(Generator& gen, int b, const float* raw) {
  float* column = gen.history.col(b).data();
  const int rows = int(gen.history.rows());
  std::memmove(column, column + kPoseDim, sizeof(float) * size_t(rows - kPoseDim));
  standardize_pose(*gen.model, raw, gen.missing[size_t(b)], column + rows - kPoseDim);
}

float* current_control(Generator& gen, int b) { return gen.controls.col(b).data() + gen.controls.rows() - kControlDim; }

// After a frame: the current control becomes the newest of the past ones.
void slide_controls(Generator& gen, int b) {
  float* column = gen.controls.col(b).data();
  std::memmove(column, column + kControlDim, sizeof(float) * size_t(gen.controls.rows() - kControlDim));
}

void reset_lstm_column(FlowState& state, int b) {
  for (LstmState& s : state.lstm) {
    s.h.col(b).setZero();
    s.c.col(b).setZero();
  }
}

void check_column(const Generator& gen, int column) {
  if (column < 0 || column >= gen.batch)
    throw Error("generator: sequence " + std::to_string(column) + " out of range [0, " + std::to_string(gen.batch) +
                ")");
}

}  // namespace

// ---------------------------------------------------------------- making and seeding
Generator make_generator(const FlowModel& model, int batch, const GeneratorOptions& options) {
  if (batch < 1) throw Error("generator: batch must be at least 1, got " + std::to_string(batch));
  const int history = model.history();
  Generator gen;
  gen.model = &model;
  gen.options = options;
  gen.batch = batch;
  gen.state = make_flow_state(model, batch);
  gen.work = make_flow_workspace(model, batch);
  gen.history = Eigen::MatrixXf::Zero(model.history_rows(), batch);
  gen.controls = Eigen::MatrixXf::Zero(model.control_rows(), batch);
  gen.z = gen.x = gen.pose = gen.last_pose = gen.world = Eigen::MatrixXf::Zero(kPoseDim, batch);
  gen.control = Eigen::MatrixXf::Zero(kControlDim, batch);
  gen.log_likelihood = Eigen::VectorXf::Constant(batch, kNaN);
  gen.root.assign(size_t(batch), RootState{});
  gen.upcoming.assign(size_t(batch), RootState{});
  gen.follow.assign(size_t(batch), make_root_follow(model.fps, options.follow));
  gen.command = Eigen::MatrixXf::Zero(kControlDim, batch);
  gen.missing.assign(size_t(batch), MarkerMask{});
  gen.rng.assign(size_t(batch), Rng{});
  gen.frames.assign(size_t(batch), 0);
  gen.diverged_at.assign(size_t(batch), -1);
  gen.seed_poses = Eigen::MatrixXf::Zero(kPoseDim * history, batch);
  gen.seed_controls = Eigen::MatrixXf::Zero(kControlDim * history, batch);
  gen.seed_root.assign(size_t(batch), RootState{});
  gen.seed.assign(size_t(batch), 0);
  for (int b = 0; b < batch; ++b) start_from_model_seed(gen, b, uint64_t(b));
  return gen;
}

void start(Generator& gen, int column, const Eigen::Ref<const Eigen::MatrixXf>& poses,
           const Eigen::Ref<const Eigen::MatrixXf>& controls, const RootState& root, uint64_t seed) {
  check_column(gen, column);
  const int history = gen.model->history();
  if (poses.rows() != kPoseDim || poses.cols() != history || controls.rows() != kControlDim ||
      controls.cols() != history)
    throw Error("generator: a seed needs " + std::to_string(history) + " poses and controls, got " +
                std::to_string(poses.cols()) + " x " + std::to_string(poses.rows()) + " poses and " +
                std::to_string(controls.cols()) + " x " + std::to_string(controls.rows()) + " controls");
  if (!poses.allFinite() || !controls.allFinite()) throw Error("generator: the seed contains NaN or infinity");
  for (int t = 0; t < history; ++t) {
    gen.seed_poses.col(column).segment(kPoseDim * t, kPoseDim) = poses.col(t);
    gen.seed_controls.col(column).segment(kControlDim * t, kControlDim) = controls.col(t);
  }
  gen.seed_root[size_t(column)] = root;
  restart(gen, column, seed);
}

void start_from_model_seed(Generator& gen, int column, uint64_t seed) {
  const FlowModel& model = *gen.model;
  const int history = model.history();
  if (model.seed_poses.cols() >= history && model.seed_controls.cols() >= history) {
    start(gen, column, model.seed_poses.leftCols(history), model.seed_controls.leftCols(history), RootState{}, seed);
  } else {  // a model without a seed stands still in its mean pose
    start(gen, column, model.norm.pose_mean.replicate(1, history), Eigen::MatrixXf::Zero(kControlDim, history),
          RootState{}, seed);
  }
}

void restart(Generator& gen, int column, uint64_t seed) {
  check_column(gen, column);
  const FlowModel& model = *gen.model;
  const size_t b = size_t(column);
  const int history = model.history();
  gen.seed[b] = seed;
  gen.rng[b] = make_rng(seed);
  gen.frames[b] = 0;
  gen.diverged_at[b] = -1;
  reset_lstm_column(gen.state, column);

  const float* poses = gen.seed_poses.col(column).data();
  const float* controls = gen.seed_controls.col(column).data();
  RootState root = gen.seed_root[b];
  for (int t = 0; t < history; ++t) {
    standardize_pose(model, poses + kPoseDim * t, gen.missing[b], gen.history.col(column).data() + kPoseDim * t);
    standardize_control(model, controls + kControlDim * t, gen.controls.col(column).data() + kControlDim * t);
    if (t > 0) root = advance_root(root, controls + kControlDim * t);
  }
  current_control(gen, column)[0] = current_control(gen, column)[1] = current_control(gen, column)[2] = 0;
  gen.root[b] = gen.upcoming[b] = root;
  reset(gen.follow[b], root);
  gen.last_pose.col(column) = gen.pose.col(column) = gen.seed_poses.col(column).tail(kPoseDim);
  place_pose(gen.pose.col(column).data(), root, gen.world.col(column).data());
  gen.log_likelihood[column] = kNaN;
}

void set_follow_feet(Generator& gen, bool on) {
  if (on && !gen.options.follow_feet)
    for (int b = 0; b < gen.batch; ++b) reset(gen.follow[size_t(b)], gen.root[size_t(b)]);
  gen.options.follow_feet = on;
}

void set_missing(Generator& gen, int column, const MarkerMask& missing) {
  check_column(gen, column);
  gen.missing[size_t(column)] = missing;
}

// ---------------------------------------------------------------- stepping
void sample_frame(Generator& gen, const Eigen::Ref<const Eigen::MatrixXf>& controls) {
  assert(controls.rows() == kControlDim && controls.cols() == gen.batch);
  const FlowModel& model = *gen.model;
  const float tau = gen.options.temperature;
  gen.command = controls;
  gen.control = controls;
  for (size_t b = 0; gen.options.follow_feet && b < gen.follow.size(); ++b) {
    const Eigen::Vector3f fed = command_for_model(gen.follow[b], gen.command.col(Eigen::Index(b)).data());
    for (int i = 0; i < kControlDim; ++i) gen.control(i, Eigen::Index(b)) = fed[i];  // (GCC 12 misreads col() = fed)
  }
  for (int b = 0; b < gen.batch; ++b) {
    standardize_control(model, gen.control.col(b).data(), current_control(gen, b));
    float* z = gen.z.col(b).data();
    if (tau == 0 || gen.diverged(b)) {
      std::fill(z, z + kPoseDim, 0.0f);
    } else {
      for (int i = 0; i < kPoseDim; ++i) z[i] = tau * float(next_normal(gen.rng[size_t(b)]));
    }
  }
  inverse(model, gen.z, gen.history, gen.controls, gen.state, gen.work, gen.x, gen.log_likelihood);
  gen.pose = (gen.x.array().colwise() * model.norm.pose_std.array()).colwise() + model.norm.pose_mean.array();
  for (int b = 0; b < gen.batch; ++b) {
    const size_t s = size_t(b);
    gen.upcoming[s] = !gen.options.follow_feet ? advance_root(gen.root[s], gen.control.col(b).data())
                                               : followed_root(gen.follow[s], gen.command.col(b).data(),
                                                               gen.control.col(b).data(), gen.pose.col(b).data());
  }
}

void commit_frame(Generator& gen) {
  const FlowModel& model = *gen.model;
  for (int b = 0; b < gen.batch; ++b) {
    const size_t s = size_t(b);
    if (!gen.diverged(b) && !plausible_pose(model, gen.pose.col(b).data(), gen.options.bone_ratio_limit))
      gen.diverged_at[s] = gen.frames[s];
    if (gen.diverged(b)) {  // hold the last good frame
      gen.pose.col(b) = gen.last_pose.col(b);
      gen.log_likelihood[b] = kNaN;
      continue;
    }
    push_history(gen, b, gen.pose.col(b).data());
    if (gen.options.follow_feet) {  // the history's control is the step the root took
      const Eigen::Vector3f taken = control_between(gen.root[s], gen.upcoming[s]);
      standardize_control(model, taken.data(), current_control(gen, b));
      commit(gen.follow[s], gen.command.col(b).data(), gen.upcoming[s], gen.pose.col(b).data());
    }
    slide_controls(gen, b);
    gen.root[s] = gen.upcoming[s];
    gen.last_pose.col(b) = gen.pose.col(b);
    place_pose(gen.pose.col(b).data(), gen.root[s], gen.world.col(b).data());
    ++gen.frames[s];
  }
}

RootState next_root(const Generator& gen, int column) { return gen.upcoming[size_t(column)]; }

void lock_sampled_feet(Generator& gen, int column, FootLock& lock, const RootState& root) {
  float* pose = gen.pose.col(column).data();
  if (gen.diverged(column) || !gen.pose.col(column).allFinite()) return;
  std::array<float, kPoseDim> world, locked, back;
  place_pose(pose, root, world.data());
  locked = world;
  lock_feet(lock, locked.data());
  body_pose_of(locked.data(), root, back.data());
  // Only the markers the lock moved are carried back: the round trip would round the others.
  for (int m = 0; m < kMarkers; ++m)
    if (!std::equal(&world[size_t(3 * m)], &world[size_t(3 * m + 3)], &locked[size_t(3 * m)]))
      std::copy(&back[size_t(3 * m)], &back[size_t(3 * m + 3)], pose + 3 * m);
}

void step(Generator& gen, const Eigen::Ref<const Eigen::MatrixXf>& controls) {
  sample_frame(gen, controls);
  commit_frame(gen);
}

void step(Generator& gen, const Eigen::Ref<const Eigen::MatrixXf>& controls, std::vector<FootLock>& locks) {
  if (!locks.empty() && int(locks.size()) != gen.batch)
    throw Error("generator: " + std::to_string(locks.size()) + " foot locks for " + std::to_string(gen.batch) +
                " sequences");
  sample_frame(gen, controls);
  for (int b = 0; b < int(locks.size()); ++b) lock_sampled_feet(gen, b, locks[size_t(b)], next_root(gen, b));
  commit_frame(gen);
}

// ---------------------------------------------------------------- scoring
std::vector<Eigen::VectorXf> score(const FlowModel& model, const std::vector<Features>& clips,
                                   const MarkerMask& missing) {
  const int history = model.history(), batch = int(clips.size());
  std::vector<Eigen::VectorXf> out;
  if (batch == 0) return out;
  int longest = 0;
  for (const Features& clip : clips) {
    if (clip.frames() <= history || clip.poses.rows() != kPoseDim || clip.controls.cols() != clip.frames())
      throw Error("score: a clip of " + std::to_string(clip.frames()) + " frames; the model needs more than " +
                  std::to_string(history) + " (its history)");
    longest = std::max(longest, clip.frames());
  }
  GeneratorOptions options;
  options.temperature = 0.0f;
  options.bone_ratio_limit = std::numeric_limits<float>::infinity();
  Generator gen = make_generator(model, batch, options);
  for (int b = 0; b < batch; ++b) {
    set_missing(gen, b, missing);
    start(gen, b, clips[size_t(b)].poses.leftCols(history), clips[size_t(b)].controls.leftCols(history),
          clips[size_t(b)].start, 0);
    out.push_back(Eigen::VectorXf::Constant(clips[size_t(b)].frames(), kNaN));
  }
  // Shorter clips repeat their last frame until the longest ends; those scores are dropped.
  for (int t = history; t < longest; ++t) {
    for (int b = 0; b < batch; ++b) {
      const Features& clip = clips[size_t(b)];
      const int frame = std::min(t, clip.frames() - 1);
      standardize_control(model, clip.controls.col(frame).data(), current_control(gen, b));
      standardize_pose(model, clip.poses.col(frame).data(), MarkerMask{}, gen.x.col(b).data());
    }
    forward(model, gen.x, gen.history, gen.controls, gen.state, gen.work, gen.z, gen.log_likelihood);
    for (int b = 0; b < batch; ++b) {
      const Features& clip = clips[size_t(b)];
      if (t < clip.frames()) out[size_t(b)][t] = gen.log_likelihood[b];
      push_history(gen, b, clip.poses.col(std::min(t, clip.frames() - 1)).data());
      slide_controls(gen, b);
    }
  }
  return out;
}

}  // namespace flow
