// join_check.cpp — see join_check.h.
#include "flow/motion/join_check.h"

#include "flow/core/error.h"
#include "flow/motion/foot_contact.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace flow {

std::vector<float> body_acceleration(const Clip& clip) {
  const int n = clip.frames();
  std::vector<float> out(size_t(std::max(n, 0)), 0.0f);
  std::array<float, kMarkers> norms;
  const float fps2 = clip.fps * clip.fps;
  for (int t = 1; t + 1 < n; ++t) {
    for (int m = 0; m < kMarkers; ++m)
      norms[size_t(m)] =
          (marker_at(clip.markers, t + 1, m) - 2 * marker_at(clip.markers, t, m) + marker_at(clip.markers, t - 1, m))
              .norm() *
          fps2;
    std::nth_element(norms.begin(), norms.begin() + kMarkers / 2, norms.end());
    out[size_t(t)] = norms[kMarkers / 2];
  }
  return out;
}

double body_acceleration_quantile(const std::vector<Clip>& clips, double q) {
  std::vector<float> all;
  for (const Clip& clip : clips) {
    if (clip.frames() < 3) continue;
    const std::vector<float> a = body_acceleration(clip);
    all.insert(all.end(), a.begin() + 1, a.end() - 1);
  }
  if (all.empty()) return 0;
  const size_t k = std::min(all.size() - 1, size_t(std::clamp(q, 0.0, 1.0) * double(all.size() - 1) + 0.5));
  std::nth_element(all.begin(), all.begin() + std::ptrdiff_t(k), all.end());
  return all[k];
}

JoinCheck check_join(const Clip& clip, int frame) {
  if (frame < 1 || frame + 1 >= clip.frames())
    throw Error("check_join: frame " + std::to_string(frame) + " of " + std::to_string(clip.frames()) +
                " has no frames on both sides");
  JoinCheck check;
  check.frame = frame;
  const std::vector<float> a = body_acceleration(clip);
  check.acceleration_mps2 = std::max(a[size_t(frame - 1)], a[size_t(frame)]);
  for (const int marker : kFootMarkers) {
    const FootContacts foot = foot_contacts(clip, marker);
    if (!foot.in_contact[size_t(frame - 1)] || !foot.in_contact[size_t(frame)]) continue;
    ++check.planted_feet;
    const Eigen::Vector3f step = marker_at(clip.markers, frame, marker) - marker_at(clip.markers, frame - 1, marker);
    check.planted_step_m = std::max(check.planted_step_m, double(std::hypot(step.x(), step.z())));
  }
  return check;
}

}  // namespace flow
