// leg_ik.h — what moving a foot takes: a two-bone IK for the leg and the offset spring that eases a
// correction in or out. Shared by the offline foot cleanup (foot_cleanup.h) and the live foot lock
// (foot_lock.h). Plain functions on Eigen vectors; nothing allocates.
#pragma once
#include "flow/motion/skeleton.h"

#include <Eigen/Core>

#include <cmath>

namespace flow {

// The markers of one leg, hip joint to toe: kLegs[0] the left, [1] the right.
struct Leg {
  int hip, knee, heel, toe;
};
inline constexpr Leg kLegs[2] = {{LHipJoint, LKnee, LHeel, LToe}, {RHipJoint, RKnee, RHeel, RToe}};

// The knee for a heel at `heel_goal`, with the hip fixed and the thigh and shin lengths of the raw
// frame (hip, knee, heel); the knee stays on the side the raw knee bent to. Moves `heel_goal` in to
// the leg's reach when it lies beyond it (returns false then); the raw heel as its own goal is
// left where it is.
bool two_bone_ik(const Eigen::Vector3f& hip, const Eigen::Vector3f& knee, const Eigen::Vector3f& heel,
                 Eigen::Vector3f& heel_goal, Eigen::Vector3f& knee_out);

// `y` of the offset spring for a half-life: half the damping of a critically damped spring.
inline float spring_damping(float halflife_s) { return 2.0f * std::log(2.0f) / halflife_s; }

// An offset (position x0, velocity v0) decaying to zero as a critically damped spring, `tau`
// seconds after it was handed over: exact at any frame rate. Run forward after a stance and
// backward (tau counted back in time) before one, it eases a correction out and in with position
// and velocity continuous.
inline Eigen::Vector3f spring_offset(const Eigen::Vector3f& x0, const Eigen::Vector3f& v0, float y, float tau) {
  return std::exp(-y * tau) * (x0 + (v0 + y * x0) * tau);
}

// The same spring advanced by `dt` in place, velocity too (the live form: one step per frame).
inline void spring_offset_step(Eigen::Vector3f& x, Eigen::Vector3f& v, float y, float dt) {
  const Eigen::Vector3f j = v + y * x;
  const float decay = std::exp(-y * dt);
  x = decay * (x + j * dt);
  v = decay * (v - j * (y * dt));
}

}  // namespace flow
