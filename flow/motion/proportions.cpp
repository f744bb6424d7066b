// proportions.cpp — see proportions.h.
#include "flow/motion/proportions.h"

#include "flow/motion/metrics.h"
#include "flow/motion/skeleton.h"

#include <cmath>
#include <cstdio>

namespace flow {

ProportionCheck compare_proportions(const Clip& clip, const Eigen::VectorXf& reference_bones) {
  ProportionCheck check;
  if (reference_bones.size() != kBones || clip.frames() < 1) return check;
  const Eigen::VectorXf mean = mean_bone_lengths(clip);
  double sum = 0;
  int counted = 0;
  for (int b = 0; b < kBones; ++b) {
    if (!(reference_bones[b] > 1e-4f)) continue;
    const double off = std::abs(double(mean[b]) / reference_bones[b] - 1.0);
    sum += off * off, ++counted;
    if (off > check.worst) check.worst = off, check.worst_bone = b;
  }
  check.rms = counted ? std::sqrt(sum / counted) : 0.0;
  return check;
}

Clip rescale_bones(const Clip& clip, const Eigen::VectorXf& reference_bones) {
  Clip out = clip;
  for (int t = 0; t < clip.frames(); ++t)
    for (int b = 0; b < kBones; ++b) {  // parents come first (skeleton.h)
      const int child = b + 1, parent = bone_parent(b);
      const Eigen::Vector3f bone = marker_at(clip.markers, t, child) - marker_at(clip.markers, t, parent);
      const float length = bone.norm();
      const Eigen::Vector3f scaled = length > 1e-6f ? Eigen::Vector3f(bone * (reference_bones[b] / length)) : bone;
      out.markers.block<3, 1>(3 * child, t) = marker_at(out.markers, t, parent) + scaled;
    }
  return out;
}

std::string describe(const ProportionCheck& check) {
  char text[160];
  if (check.worst_bone < 0) return "bones as the model's";
  std::snprintf(text, sizeof text, "bones %.0f %% off the model's (RMS), the worst %s->%s %.0f %%", 100 * check.rms,
                std::string(kMarkerNames[size_t(bone_parent(check.worst_bone))]).c_str(),
                std::string(kMarkerNames[size_t(check.worst_bone + 1)]).c_str(), 100 * check.worst);
  return text;
}

}  // namespace flow
