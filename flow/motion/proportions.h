// proportions.h — a clip's build against a model's: another skeleton (CMU's cgspeed BVH: a longer
// back, hips set wider) puts the markers where no training clip had them, and the model scores and
// fills it far worse than its own data. Measured per bone against the model's mean bone lengths
// (FlowModel::bone_lengths), and corrected by rescaling each bone to the model's length along its own
// direction on every frame, root path kept (what the commands do, with a note, past the tolerance).
#pragma once
#include "flow/motion/clip.h"

#include <Eigen/Core>

#include <string>

namespace flow {

// Relative bone-length mismatch past which the commands rescale: beyond the spread of the training
// data's own builds.
constexpr double kProportionTolerance = 0.15;

struct ProportionCheck {
  double rms = 0;       // RMS over bones of |clip mean / reference - 1|
  int worst_bone = -1;  // the bone furthest off (bone b ends at marker b + 1)
  double worst = 0;     // its |clip mean / reference - 1|
};

ProportionCheck compare_proportions(const Clip& clip, const Eigen::VectorXf& reference_bones);

// Every bone at the reference length along its direction in that frame; the Hip marker unchanged.
Clip rescale_bones(const Clip& clip, const Eigen::VectorXf& reference_bones);

// "bones 37 % off the model's (RMS), the worst LowerBack->Spine 80 %".
std::string describe(const ProportionCheck& check);

}  // namespace flow
