// foot_contact.cpp — foot contacts and skating (see foot_contact.h).
//
// Contents:  checks · planted height · contacts · skating · the live form
#include "flow/motion/foot_contact.h"

#include "flow/core/error.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace flow {
namespace {

void check(const Clip& clip, int marker, const FootContactOptions& o) {
  if (clip.markers.rows() != kPoseDim)
    throw Error("foot contacts: markers have " + std::to_string(clip.markers.rows()) + " rows, expected " +
                std::to_string(kPoseDim));
  if (!clip.markers.allFinite()) throw Error("foot contacts: markers contain NaN or infinite values");
  if (!(clip.fps > 0)) throw Error("foot contacts: fps must be positive");
  if (marker < 0 || marker >= kMarkers) throw Error("foot contacts: no marker " + std::to_string(marker));
  if (!(o.height_m > 0) || !(o.swing_mps > 0)) throw Error("foot contacts: height_m and swing_mps must be positive");
  if (!(o.ground_percentile >= 0 && o.ground_percentile <= 1))
    throw Error("foot contacts: ground_percentile must be in [0, 1]");
  if (!(o.max_gap_s >= 0) || !(o.min_contact_s >= 0))
    throw Error("foot contacts: max_gap_s and min_contact_s must not be negative");
}

int frames_of(float seconds, float fps) { return static_cast<int>(std::lround(seconds * fps)); }

// Median of v (reordered); 0 for none.
double median(std::vector<float>& v) {
  if (v.empty()) return 0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  if (v.size() % 2) return v[mid];
  const float below = *std::max_element(v.begin(), v.begin() + mid);
  return 0.5 * (double(below) + v[mid]);
}

// Horizontal speed per frame, the smaller of the backward and forward one-sided differences: on the
// frame a foot lands (or lifts) one side still sees the swing, the other the stance; on a sliding
// foot both see the slide.
std::vector<float> contact_speed(const Eigen::MatrixXf& markers, int marker, float fps) {
  const int n = static_cast<int>(markers.cols());
  const std::vector<float> step = ahead_speed(markers, marker, fps);  // step[t]: frame t to t + 1
  std::vector<float> speed(n, 0.0f);
  for (int t = 0; t < n; ++t) {
    const float back = t > 0 ? step[t - 1] : step[0];
    const float ahead = t + 1 < n ? step[t] : back;
    speed[t] = std::min(back, ahead);
  }
  return speed;
}

}  // namespace

std::vector<float> ahead_speed(const Eigen::MatrixXf& markers, int marker, float fps) {
  const int n = static_cast<int>(markers.cols());
  std::vector<float> speed(size_t(n), 0.0f);
  for (int t = 0; t + 1 < n; ++t)
    speed[t] = static_cast<float>(std::hypot(markers(3 * marker, t + 1) - markers(3 * marker, t),
                                             markers(3 * marker + 2, t + 1) - markers(3 * marker + 2, t)) *
                                  fps);
  return speed;
}

// ---------------------------------------------------------------- planted height

float planted_height(const Clip& clip, int marker, float percentile) {
  const int n = clip.frames();
  if (n == 0) return 0;
  std::vector<float> heights;
  heights.reserve(2 * n);
  for (const int m : {marker, kMirror[marker]}) {
    for (int t = 0; t < n; ++t) heights.push_back(clip.markers(3 * m + 1, t));
    if (kMirror[marker] == marker) break;
  }
  const size_t k = std::min(heights.size() - 1, static_cast<size_t>(percentile * (heights.size() - 1) + 0.5));
  std::nth_element(heights.begin(), heights.begin() + k, heights.end());
  return heights[k];
}

// ---------------------------------------------------------------- contacts

FootContacts foot_contacts(const Clip& clip, int marker, const FootContactOptions& o) {
  check(clip, marker, o);
  const int n = clip.frames();
  FootContacts foot;
  foot.marker = marker;
  foot.ground_y = planted_height(clip, marker, o.ground_percentile);
  foot.speed = contact_speed(clip.markers, marker, clip.fps);
  foot.in_contact.assign(n, 0);
  for (int t = 0; t < n; ++t)
    foot.in_contact[t] = clip.markers(3 * marker + 1, t) < foot.ground_y + o.height_m && foot.speed[t] < o.swing_mps;

  // Close short gaps between contact frames (a heel that rolls or a noisy marker), then drop short runs.
  const int max_gap = frames_of(o.max_gap_s, clip.fps), min_run = std::max(1, frames_of(o.min_contact_s, clip.fps));
  for (int t = 0, last = -1; t < n; ++t) {
    if (!foot.in_contact[t]) continue;
    if (last >= 0 && t - last - 1 <= max_gap)
      std::fill(foot.in_contact.begin() + last + 1, foot.in_contact.begin() + t, 1);
    last = t;
  }
  for (int begin = 0; begin < n;) {
    if (!foot.in_contact[begin]) {
      ++begin;
      continue;
    }
    int end = begin;
    while (end < n && foot.in_contact[end]) ++end;
    if (end - begin < min_run) {
      std::fill(foot.in_contact.begin() + begin, foot.in_contact.begin() + end, 0);
    } else {
      FootContact c;
      c.begin = begin;
      c.end = end;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int t = begin; t < end; ++t) {
        sum += marker_at(clip.markers, t, marker).cast<double>();
        c.slide_m += foot.speed[t] / clip.fps;
      }
      c.planted = (sum / (end - begin)).cast<float>();
      foot.contacts.push_back(c);
    }
    begin = end;
  }
  return foot;
}

// ---------------------------------------------------------------- skating

void add(SkatePool& pool, const FootContacts& foot) {
  for (const FootContact& c : foot.contacts) {
    pool.speeds.insert(pool.speeds.end(), foot.speed.begin() + c.begin, foot.speed.begin() + c.end);
    pool.slide_m_sum += c.slide_m;
    ++pool.contacts;
  }
}

void add(SkatePool& pool, const SkatePool& other) {
  pool.speeds.insert(pool.speeds.end(), other.speeds.begin(), other.speeds.end());
  pool.slide_m_sum += other.slide_m_sum;
  pool.contacts += other.contacts;
}

SkateStats finish(SkatePool pool) {
  SkateStats s;
  s.contact_frames = static_cast<int>(pool.speeds.size());
  s.contacts = pool.contacts;
  if (s.contact_frames == 0) return s;
  double sum = 0;
  for (const float v : pool.speeds) sum += v;
  s.mean_mps = sum / s.contact_frames;
  s.median_mps = median(pool.speeds);
  s.slide_cm = 100.0 * pool.slide_m_sum / s.contacts;
  return s;
}

SkateStats skate_stats(const FootContacts& foot) {
  SkatePool pool;
  add(pool, foot);
  return finish(std::move(pool));
}

FootSkating foot_skating(const Clip& clip, const FootContactOptions& options) {
  FootSkating out;
  SkatePool heels, toes;
  for (size_t i = 0; i < kFootMarkers.size(); ++i) {
    out.feet[i] = foot_contacts(clip, kFootMarkers[i], options);
    out.per_foot[i] = skate_stats(out.feet[i]);
    add(i < 2 ? heels : toes, out.feet[i]);
  }
  out.heels = finish(std::move(heels));
  out.toes = finish(std::move(toes));
  return out;
}

// ---------------------------------------------------------------- the live form

SkateWindow make_skate_window(float seconds, float fps) {
  if (!(fps > 0) || !(seconds > 0)) throw Error("skate window: seconds and fps must be positive");
  SkateWindow w;
  w.fps = fps;
  w.capacity = std::max(3, static_cast<int>(std::lround(seconds * fps)));
  for (int side = 0; side < 2; ++side) {
    w.height[side].assign(size_t(w.capacity), 0.0f);
    w.speed[side].assign(size_t(w.capacity), 0.0f);
  }
  w.scratch.reserve(2 * size_t(w.capacity));
  return w;
}

// A frame's speed needs the frame after it (the smaller one-sided difference), so frame t-1 is
// stored when frame t arrives.
void push_pose(SkateWindow& w, const float* pose) {
  if (w.capacity <= 0) throw Error("skate window: not made with make_skate_window");
  for (int side = 0; side < 2; ++side) {
    const int heel = side == 0 ? LHeel : RHeel;
    const Eigen::Vector3f now(pose[3 * heel], pose[3 * heel + 1], pose[3 * heel + 2]);
    Eigen::Vector3f* last = w.last[side];
    if (w.frames >= 1) {
      const auto horizontal = [&](const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
        return std::hypot(b.x() - a.x(), b.z() - a.z()) * w.fps;
      };
      const float ahead = horizontal(last[1], now);
      const float back = w.frames >= 2 ? horizontal(last[0], last[1]) : ahead;
      w.height[side][size_t(w.head)] = last[1].y();
      w.speed[side][size_t(w.head)] = std::min(back, ahead);
    }
    last[0] = last[1];
    last[1] = now;
  }
  if (w.frames >= 1) w.head = (w.head + 1) % w.capacity;
  ++w.frames;
}

const SkateStats& analyze(SkateWindow& w, const FootContactOptions& o) {
  const int n = std::min(std::max(w.frames - 1, 0), w.capacity);  // frames with a speed
  w.stats = SkateStats{};
  w.in_contact[0] = w.in_contact[1] = false;
  if (n < 2) return w.stats;
  // The window's ground: the percentile of both heels' heights.
  w.scratch.clear();
  for (int side = 0; side < 2; ++side)
    for (int i = 0; i < n; ++i) w.scratch.push_back(w.height[side][size_t((w.head - 1 - i + w.capacity) % w.capacity)]);
  const size_t k =
      std::min(w.scratch.size() - 1, static_cast<size_t>(o.ground_percentile * (w.scratch.size() - 1) + 0.5));
  std::nth_element(w.scratch.begin(), w.scratch.begin() + k, w.scratch.end());
  const float ground = w.scratch[k];
  w.scratch.clear();
  double sum = 0;
  for (int side = 0; side < 2; ++side)
    for (int i = 0; i < n; ++i) {
      const size_t slot = size_t((w.head - 1 - i + w.capacity) % w.capacity);
      const bool contact = w.height[side][slot] < ground + o.height_m && w.speed[side][slot] < o.swing_mps;
      if (i == 0) w.in_contact[side] = contact;
      if (contact) w.scratch.push_back(w.speed[side][slot]), sum += w.speed[side][slot];
    }
  w.stats.contact_frames = int(w.scratch.size());
  if (w.stats.contact_frames == 0) return w.stats;
  w.stats.mean_mps = sum / w.stats.contact_frames;
  w.stats.median_mps = median(w.scratch);
  return w.stats;
}

}  // namespace flow
