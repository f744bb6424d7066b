// metrics.cpp — footstep and bone-length analysis (see metrics.h).
//
// Contents:  input checks · heel speeds · footstep counting and the sweep · bone lengths ·
//            the windowed footstep form
#include "flow/motion/metrics.h"

#include "flow/core/error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace flow {
namespace {

void check_markers(const Eigen::MatrixXf& markers, int min_frames, const char* what) {
  if (markers.rows() != kPoseDim)
    throw Error(std::string(what) + ": markers have " + std::to_string(markers.rows()) + " rows, expected " +
                std::to_string(kPoseDim));
  if (markers.cols() < min_frames)
    throw Error(std::string(what) + ": needs at least " + std::to_string(min_frames) + " frames, got " +
                std::to_string(markers.cols()));
  if (!markers.allFinite()) throw Error(std::string(what) + ": markers contain NaN or infinite values");
}

void check_options(const FootstepOptions& o, float fps) {
  if (!(fps > 0)) throw Error("footsteps: fps must be positive");
  if (!(o.vtol_min > 0) || !(o.vtol_step > 0) || !(o.vtol_max >= o.vtol_min))
    throw Error("footsteps: the tolerance sweep needs 0 < vtol_min <= vtol_max and vtol_step > 0");
  if ((o.vtol_max - o.vtol_min) / o.vtol_step > 1e6) throw Error("footsteps: more than a million sweep steps");
  if (!(o.median_s >= 0) || !(o.min_step_s >= 0))
    throw Error("footsteps: median_s and min_step_s must not be negative");
}

struct RunSums {  // footstep durations in frames
  double count = 0, sum = 0, sum_sq = 0;
};

// Footsteps of one heel at one tolerance: the contact signal (speed < vtol) through a binary median
// of 2 * radius + 1 frames (edges repeat the end frames), then runs of at least min_frames. Sliding
// window sum, no buffers.
int count_footsteps(const float* speed, int n, float vtol, int radius, int min_frames, RunSums* sums) {
  auto contact = [&](int i) { return speed[std::clamp(i, 0, n - 1)] < vtol ? 1 : 0; };
  int window = 0;
  for (int i = -radius; i <= radius; ++i) window += contact(i);
  int steps = 0, run = 0;
  auto close_run = [&] {
    if (run >= min_frames) {
      ++steps;
      if (sums) {
        sums->count += 1;
        sums->sum += run;
        sums->sum_sq += double(run) * run;
      }
    }
    run = 0;
  };
  for (int t = 0; t < n; ++t) {
    if (t > 0) window += contact(t + radius) - contact(t - radius - 1);
    if (window > radius)
      ++run;
    else
      close_run();
  }
  close_run();
  return steps;
}

}  // namespace

// ---------------------------------------------------------------- footsteps

std::vector<float> horizontal_speed(const Eigen::MatrixXf& markers, int marker, float fps) {
  const int n = static_cast<int>(markers.cols());
  std::vector<float> speed(n, 0.0f);
  if (n < 2) return speed;
  for (int t = 0; t < n; ++t) {
    const int a = std::max(t - 1, 0), b = std::min(t + 1, n - 1);
    const double dx = markers(3 * marker, b) - markers(3 * marker, a);
    const double dz = markers(3 * marker + 2, b) - markers(3 * marker + 2, a);
    speed[t] = static_cast<float>(std::hypot(dx, dz) * fps / (b - a));
  }
  return speed;
}

void footstep_stats_from_speeds(const float* left, const float* right, int frames, float fps, const FootstepOptions& o,
                                FootstepStats& out) {
  check_options(o, fps);
  const int radius = std::max(0, static_cast<int>(std::lround((o.median_s * fps - 1) / 2)));
  const int min_frames = std::max(1, static_cast<int>(std::ceil(o.min_step_s * fps - 1e-4)));
  const int sweep = static_cast<int>(std::floor((o.vtol_max - o.vtol_min) / o.vtol_step + 1e-4)) + 1;

  out.seconds = frames / static_cast<double>(fps);
  out.curve.resize(sweep);  // keeps its capacity: no allocation once warm
  out.f_est = 0;
  for (int i = 0; i < sweep; ++i) {
    const float vtol = o.vtol_min + i * o.vtol_step;
    const int count = frames == 0 ? 0
                                  : count_footsteps(left, frames, vtol, radius, min_frames, nullptr) +
                                        count_footsteps(right, frames, vtol, radius, min_frames, nullptr);
    out.curve[i] = {vtol, count};
    out.f_est = std::max(out.f_est, count);
  }
  const auto first95 = std::find_if(out.curve.begin(), out.curve.end(),
                                    [&](const FootstepCurvePoint& p) { return p.count >= 0.95 * out.f_est; });
  out.vtol95 = first95->vtol;

  RunSums sums;
  if (frames > 0) {
    count_footsteps(left, frames, out.vtol95, radius, min_frames, &sums);
    count_footsteps(right, frames, out.vtol95, radius, min_frames, &sums);
  }
  out.mu = out.sigma = 0;
  if (sums.count > 0) {
    const double mean = sums.sum / sums.count;
    out.mu = mean / fps;
    out.sigma = std::sqrt(std::max(0.0, sums.sum_sq / sums.count - mean * mean)) / fps;
  }
}

std::string footstep_problem(const Clip& clip, float min_seconds, float still_mps) {
  const double seconds = clip.fps > 0 ? clip.frames() / double(clip.fps) : 0;
  if (clip.frames() < 2 || seconds < min_seconds) {
    char text[160];
    std::snprintf(text, sizeof text, "too short: %d frames (%.2f s) at %g fps; footstep analysis needs at least %.1f s",
                  clip.frames(), seconds, clip.fps, min_seconds);
    return text;
  }
  float fastest = 0;
  for (const int heel : {LHeel, RHeel})
    for (const float v : horizontal_speed(clip.markers, heel, clip.fps)) fastest = std::max(fastest, v);
  if (fastest < still_mps) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "too still: the heels never move faster than %.3f m/s (a step needs a swing above %.2f m/s)", fastest,
                  still_mps);
    return text;
  }
  return "";
}

FootstepStats footstep_stats(const Clip& clip, const FootstepOptions& options) {
  check_markers(clip.markers, 2, "footsteps");
  check_options(options, clip.fps);
  const std::vector<float> left = horizontal_speed(clip.markers, LHeel, clip.fps);
  const std::vector<float> right = horizontal_speed(clip.markers, RHeel, clip.fps);
  FootstepStats stats;
  footstep_stats_from_speeds(left.data(), right.data(), clip.frames(), clip.fps, options, stats);
  return stats;
}

// ---------------------------------------------------------------- bone lengths

std::array<float, kBones> bone_lengths_at(const Eigen::MatrixXf& markers, int frame) {
  std::array<float, kBones> lengths{};
  for (int b = 0; b < kBones; ++b)
    lengths[b] = (marker_at(markers, frame, bone_child(b)) - marker_at(markers, frame, bone_parent(b))).norm();
  return lengths;
}

Eigen::MatrixXf bone_lengths(const Eigen::MatrixXf& markers) {
  check_markers(markers, 0, "bone lengths");
  Eigen::MatrixXf lengths(kBones, markers.cols());
  for (int t = 0; t < markers.cols(); ++t) {
    const auto frame = bone_lengths_at(markers, t);
    lengths.col(t) = Eigen::Map<const Eigen::VectorXf>(frame.data(), kBones);
  }
  return lengths;
}

Eigen::VectorXf mean_bone_lengths(const Clip& clip) {
  check_markers(clip.markers, 1, "bone lengths");
  return bone_lengths(clip.markers).cast<double>().rowwise().mean().cast<float>();
}

BoneStats bone_stats(const Clip& clip, const Eigen::VectorXf& reference) {
  check_markers(clip.markers, 1, "bone lengths");
  if (reference.size() != 0 && reference.size() != kBones)
    throw Error("bone lengths: " + std::to_string(reference.size()) + " reference lengths, expected " +
                std::to_string(kBones));
  if (!reference.allFinite()) throw Error("bone lengths: reference lengths contain NaN or infinite values");

  const Eigen::MatrixXd lengths = bone_lengths(clip.markers).cast<double>();
  const Eigen::VectorXd mean = lengths.rowwise().mean();
  const Eigen::VectorXd ref = reference.size() == 0 ? mean : Eigen::VectorXd(reference.cast<double>());
  const double frames = static_cast<double>(lengths.cols());

  BoneStats stats;
  double total_sq = 0;
  for (int b = 0; b < kBones; ++b) {
    const double deviation_sq = (lengths.row(b).array() - mean[b]).square().sum();
    const double error_sq = (lengths.row(b).array() - ref[b]).square().sum();
    stats.per_bone.push_back({std::string(kMarkerNames[bone_child(b)]), mean[b], std::sqrt(deviation_sq / frames),
                              std::sqrt(error_sq / frames)});
    stats.sigma += stats.per_bone.back().sigma / kBones;
    total_sq += error_sq;
  }
  stats.rmse = std::sqrt(total_sq / (frames * kBones));
  return stats;
}

// ---------------------------------------------------------------- windowed footsteps

FootstepWindow make_footstep_window(float seconds, float fps) {
  if (!(fps > 0) || !(seconds > 0)) throw Error("footstep window: seconds and fps must be positive");
  FootstepWindow w;
  w.fps = fps;
  w.capacity = std::max(3, static_cast<int>(std::lround(seconds * fps)));
  for (auto& s : w.speed) s.assign(2 * static_cast<size_t>(w.capacity), 0.0f);
  w.last_heels.assign(4, Eigen::Vector2f::Zero());
  return w;
}

// Speeds lag one frame: frame t-1 gets its central difference when frame t arrives.
void push_pose(FootstepWindow& w, const float* pose) {
  if (w.capacity <= 0) throw Error("footstep window: not made with make_footstep_window");
  const Eigen::Vector2f now[2] = {{pose[3 * LHeel], pose[3 * LHeel + 2]}, {pose[3 * RHeel], pose[3 * RHeel + 2]}};
  if (w.frames >= 1) {
    for (int side = 0; side < 2; ++side) {
      const bool central = w.frames >= 2;
      const Eigen::Vector2f& from = central ? w.last_heels[side] : w.last_heels[2 + side];
      const float speed = (now[side] - from).norm() * w.fps / (central ? 2.0f : 1.0f);
      w.speed[side][w.head] = w.speed[side][w.head + w.capacity] = speed;
    }
    w.head = (w.head + 1) % w.capacity;
  }
  for (int side = 0; side < 2; ++side) {
    w.last_heels[side] = w.last_heels[2 + side];
    w.last_heels[2 + side] = now[side];
  }
  ++w.frames;
}

const FootstepStats& analyze(FootstepWindow& w, const FootstepOptions& options) {
  const int n = std::min(std::max(w.frames - 1, 0), w.capacity);  // frames with a speed
  const int start = w.head + w.capacity - n;
  footstep_stats_from_speeds(w.speed[0].data() + start, w.speed[1].data() + start, n, w.fps, options, w.stats);
  return w.stats;
}

}  // namespace flow
