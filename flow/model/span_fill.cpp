// span_fill.cpp — a span generated between kept frames (see span_fill.h).
#include "flow/model/span_fill.h"

#include "flow/core/error.h"
#include "flow/model/generator.h"
#include "flow/motion/foot_lock.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace flow {
namespace {

uint64_t candidate_seed(uint64_t seed, int candidate) {
  uint64_t x = seed ^ (0x9e3779b97f4a7c15ull * uint64_t(candidate + 1));  // splitmix64's finalizer
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return candidate == 0 ? seed : x ^ (x >> 31);
}

double mean_marker_distance(const Eigen::VectorXf& a, const Eigen::VectorXf& b) {
  double sum = 0;
  for (int m = 0; m < kMarkers; ++m) sum += (a.segment<3>(3 * m) - b.segment<3>(3 * m)).norm();
  return sum / kMarkers;
}

// The median over markers of |c - 2 b + a|: a frame's bend from the two before it, metres.
double median_kink(const Eigen::VectorXf& a, const Eigen::VectorXf& b, const Eigen::VectorXf& c) {
  std::array<float, kMarkers> kinks;
  for (int m = 0; m < kMarkers; ++m)
    kinks[size_t(m)] = (c.segment<3>(3 * m) - 2 * b.segment<3>(3 * m) + a.segment<3>(3 * m)).norm();
  std::nth_element(kinks.begin(), kinks.begin() + kMarkers / 2, kinks.end());
  return kinks[kMarkers / 2];
}

}  // namespace

SpanFill fill_span(const FlowModel& model, const SpanFillRequest& r, const SpanFillOptions& o) {
  const int history = model.history(), n = int(r.controls.cols());
  if (n < 1 || r.controls.rows() != kControlDim) throw Error("fill_span: the span needs at least one frame");
  const int past = int(r.history_poses.cols());
  if (r.history_poses.rows() != kPoseDim || past < history || r.history_controls.rows() != kControlDim ||
      r.history_controls.cols() != past)
    throw Error("fill_span: the history must be at least " + std::to_string(history) + " frames");
  if (!r.controls.allFinite() || (r.has_target && !r.target_pose.allFinite()))
    throw Error("fill_span: non-finite controls or target");
  if (o.candidates < 1 || o.candidates > 64) throw Error("fill_span: candidates must be in [1, 64]");
  const int batch = r.has_target ? o.candidates : 1;

  GeneratorOptions generator_options;
  generator_options.temperature = o.temperature;
  Generator gen = make_generator(model, batch, generator_options);
  for (int b = 0; b < batch; ++b)
    start(gen, b, r.history_poses.leftCols(history), r.history_controls.leftCols(history), r.history_start,
          candidate_seed(o.seed, b));
  // Teacher forcing over the rest of the history: each frame is sampled (which fills this frame's
  // control slot), then the state goes back and the flow runs forward over the real pose instead.
  Eigen::MatrixXf controls(kControlDim, batch);
  for (int t = history; t < past; ++t) {
    const FlowState before = gen.state;
    controls.colwise() = Eigen::Vector3f(r.history_controls.col(t));
    sample_frame(gen, controls);
    gen.state = before;
    gen.pose.colwise() = Eigen::VectorXf(r.history_poses.col(t));
    gen.x = (gen.pose.array().colwise() - model.norm.pose_mean.array()).colwise() / model.norm.pose_std.array();
    forward(model, gen.x, gen.history, gen.controls, gen.state, gen.work, gen.z, gen.log_likelihood);
    commit_frame(gen);
  }
  // The history in the world: the last two frames judge each candidate's first frame.
  Eigen::MatrixXf history_world(kPoseDim, past);
  RootState root = r.history_start;
  for (int t = 0; t < past; ++t) {
    if (t > 0) root = advance_root(root, r.history_controls.col(t).data());
    place_pose(r.history_poses.col(t).data(), root, history_world.col(t).data());
  }
  std::vector<FootLock> locks(o.lock_feet ? size_t(batch) : 0, make_foot_lock(model.fps));
  // The locks learn the ground and the stances from the history first (nothing of it is output).
  for (FootLock& lock : locks) {
    for (int t = 0; t < past; ++t) {
      Eigen::VectorXf world = history_world.col(t);
      lock_feet(lock, world.data());
    }
    // The kept frames were shown raw, so a foot held during the history is held from where it was
    // shown last, not where the lock would have held it: the first generated frame does not jump.
    for (MarkerLock& marker : lock.markers) {
      if (marker.locked) marker.lock = marker.previous;
      marker.offset.setZero();
      marker.offset_velocity.setZero();
    }
  }

  std::vector<Eigen::MatrixXf> body(size_t(batch), Eigen::MatrixXf(kPoseDim, n));
  std::vector<std::vector<RootState>> roots(static_cast<size_t>(batch));
  for (auto& column : roots) column.resize(size_t(n));
  const int steps = n + (r.has_target ? 1 : 0);
  std::vector<double> start_kink(static_cast<size_t>(batch), 0.0);
  for (int t = 0; t < steps; ++t) {
    controls.colwise() = t < n ? Eigen::Vector3f(r.controls.col(t)) : r.target_control;
    step(gen, controls, locks);
    if (t == n) break;  // the target frame: only compared, never output
    for (int b = 0; b < batch; ++b) {
      body[size_t(b)].col(t) = gen.pose.col(b);
      roots[size_t(b)][size_t(t)] = gen.root[size_t(b)];
      if (t == 0)
        start_kink[size_t(b)] = median_kink(history_world.col(past - 2), history_world.col(past - 1), gen.world.col(b));
    }
  }

  SpanFill fill;
  double best = std::numeric_limits<double>::infinity();
  for (int b = 0; b < batch; ++b) {
    if (gen.diverged(b)) continue;
    // How far it arrives from the target, and how sharply its first frame bends away from the history
    // (a second difference, metres): both are what a join's pop is made of.
    const double arrival = r.has_target ? mean_marker_distance(gen.pose.col(b), r.target_pose) : 0.0;
    const double cost = arrival + start_kink[size_t(b)];
    if (cost < best) {
      best = cost;
      fill.candidate = b;
      fill.arrival_error_m = arrival;
    }
  }
  if (fill.candidate < 0)
    throw Error("every one of the " + std::to_string(batch) +
                " candidates diverged (try another seed or a lower temperature)");
  const size_t k = size_t(fill.candidate);
  Eigen::MatrixXf chosen = body[k];
  fill.roots = roots[k];
  fill.after = advance_root(fill.roots.back(), r.target_control.data());
  if (r.has_target) {
    const Eigen::VectorXf offset = r.target_pose - gen.pose.col(fill.candidate);
    const int blend = std::clamp(int(std::lround(o.blend_s * model.fps)), 1, n);
    for (int i = 0; i < blend; ++i) {  // frame n - blend + i, weight rising to 1 at the target (frame n)
      const float u = float(i + 1) / float(blend + 1);
      chosen.col(n - blend + i) += (u * u * (3 - 2 * u)) * offset;
    }
  }
  fill.world.resize(kPoseDim, n);
  for (int t = 0; t < n; ++t) place_pose(chosen.col(t).data(), fill.roots[size_t(t)], fill.world.col(t).data());
  return fill;
}

}  // namespace flow
