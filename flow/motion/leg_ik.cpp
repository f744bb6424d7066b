// leg_ik.cpp — the two-bone IK of a leg (hip joint -> knee -> heel).
#include "flow/motion/leg_ik.h"

#include <Eigen/Geometry>  // unitOrthogonal, Quaternion

#include <algorithm>

namespace flow {

bool two_bone_ik(const Eigen::Vector3f& hip, const Eigen::Vector3f& knee, const Eigen::Vector3f& heel,
                 Eigen::Vector3f& heel_goal, Eigen::Vector3f& knee_out) {
  using Vec3 = Eigen::Vector3f;
  const float thigh = (knee - hip).norm(), shin = (heel - knee).norm();
  Vec3 axis = heel_goal - hip;
  float reach = axis.norm();
  if (reach < 1e-6f) return knee_out = knee, false;
  axis /= reach;
  // The longest reach: the leg kept a little bent (a straight knee's position swings fast with the
  // reach), but never shorter than the raw leg, so a foot target never jerks a straight leg, and at most
  // 2 cm longer (stretching a bent leg swings the knee forward by several times the stretch). Above `start`
  // the reach eases in exponentially, so the knee never kinks at the limit; `start` is never below
  // the raw reach, so the raw heel as its own goal is left where it is (no step where IK begins).
  const float raw_reach = (heel - hip).norm(), lo = std::abs(thigh - shin) + 1e-4f;
  const float hi =
      std::min(std::max(0.985f * (thigh + shin), std::min(raw_reach, thigh + shin - 1e-4f)), raw_reach + 0.02f);
  const float start = std::min(hi, std::max(hi - 0.02f * (thigh + shin), raw_reach)), soft = hi - start;
  const bool reachable = reach <= hi;
  if (reach > start) reach = soft > 1e-6f ? hi - soft * std::exp(-(reach - start) / soft) : hi;
  reach = std::max(reach, lo);
  heel_goal = hip + axis * reach;
  // Law of cosines: the knee's distance along the axis and away from it.
  const float along = (thigh * thigh - shin * shin + reach * reach) / (2.0f * reach);
  const float away = std::sqrt(std::max(thigh * thigh - along * along, 0.0f));
  // The raw knee's side of the raw leg (hip -> raw heel), turned with the leg onto the new axis.
  // Measured against the new axis instead, a knee near it (a straight leg reaching for a goal a
  // few cm off, as at heel strike) would flip sides between frames.
  const Vec3 raw_axis = (heel - hip).normalized();
  Vec3 bend = Eigen::Quaternionf::FromTwoVectors(raw_axis, axis) * ((knee - hip) - raw_axis * raw_axis.dot(knee - hip));
  bend -= axis * axis.dot(bend);
  if (bend.norm() < 1e-6f) bend = axis.unitOrthogonal();
  knee_out = hip + axis * along + bend.normalized() * away;
  return reachable;
}

}  // namespace flow
