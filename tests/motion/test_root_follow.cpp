// test_root_follow.cpp — root motion: the character's root follows its planted heels near the
// simulated root, and the lag is fed back into the command.
#include "flow/motion/root_follow.h"

#include <catch2/catch.hpp>

#include <array>

namespace {

// A body-frame pose with every marker at the origin but the heels: the left one at (0.1, 0.05, heel_z),
// the right one lifted off the floor.
std::array<float, flow::kPoseDim> pose_with_left_heel_at(float heel_z) {
  std::array<float, flow::kPoseDim> pose{};
  pose[3 * flow::LHeel + 0] = 0.1f, pose[3 * flow::LHeel + 1] = 0.05f, pose[3 * flow::LHeel + 2] = heel_z;
  pose[3 * flow::RHeel + 0] = -0.1f, pose[3 * flow::RHeel + 1] = 0.3f, pose[3 * flow::RHeel + 2] = 0.0f;
  return pose;
}

}  // namespace

TEST_CASE("root follow: a planted heel moves the root, within the clamp, and the lag feeds the command",
          "[motion][root_follow]") {
  flow::RootFollowOptions options;
  options.clamp_m = 0.15f;
  options.feedback_per_frame = 0.5f;
  options.planted_mps = 2.0f;  // 10 cm a frame: the fed-back command steps the root past a 3.5 cm slip
  flow::RootFollow follow = flow::make_root_follow(20.0f, options);
  flow::reset(follow, {});
  const float command[3] = {0.07f, 0.0f, 0.0f};  // 1.4 m/s forward at 20 fps

  // Frame 0 plants the left heel 0.2 m ahead of the root; nothing to follow yet: the commanded step.
  auto pose = pose_with_left_heel_at(0.2f);
  flow::RootState root = flow::followed_root(follow, command, command, pose.data());
  CHECK(root.z == Approx(0.07));
  flow::commit(follow, command, root, pose.data());

  // A short stride: the heel moves back 0.04 m in the body frame where the command moves the root
  // 0.07 m. Integrated, the heel would slide 3 cm; followed, the root moves 0.04 m and the heel stays.
  for (int t = 1; t <= 3; ++t) {
    const Eigen::Vector3f fed = flow::command_for_model(follow, command);
    const double lag = follow.simulated.z - follow.character.z;
    CHECK(fed[0] == Approx(command[0] + 0.5 * lag).margin(1e-6));  // the lag, fed back
    CHECK(fed[2] == command[2]);
    pose = pose_with_left_heel_at(0.2f - 0.04f * float(t));
    const double heel_before = follow.character.z + (0.2f - 0.04f * float(t - 1));
    root = flow::followed_root(follow, command, fed.data(), pose.data());
    const double heel_after = root.z + pose[3 * flow::LHeel + 2];
    CHECK(heel_after == Approx(heel_before).margin(1e-6));  // planted: it has not moved in the world
    CHECK(root.x == Approx(0.0).margin(1e-9));
    flow::commit(follow, command, root, pose.data());
  }
  CHECK(follow.simulated.z == Approx(4 * 0.07));
  const double lag = follow.simulated.z - follow.character.z;
  CHECK(lag == Approx(3 * 0.03));  // three short strides behind

  // It never falls farther behind than the clamp: the heel is then dragged along.
  for (int t = 4; t <= 12; ++t) {
    const Eigen::Vector3f fed = flow::command_for_model(follow, command);
    pose = pose_with_left_heel_at(0.2f - 0.04f * float(t));
    root = flow::followed_root(follow, command, fed.data(), pose.data());
    const double asked = follow.simulated.z + command[0];
    CHECK(asked - root.z <= options.clamp_m + 1e-9);
    flow::commit(follow, command, root, pose.data());
  }

  // A lifted heel (higher than the ground + planted height) does not move the root.
  flow::reset(follow, {});
  auto lifted = pose_with_left_heel_at(0.2f);
  lifted[3 * flow::LHeel + 1] = 0.3f;  // both heels up: the ground is their height, so lift one more later
  flow::commit(follow, command, flow::followed_root(follow, command, command, lifted.data()), lifted.data());
  auto higher = lifted;
  higher[3 * flow::LHeel + 1] = 0.45f, higher[3 * flow::RHeel + 1] = 0.45f, higher[3 * flow::LHeel + 2] = 0.17f;
  root = flow::followed_root(follow, command, command, higher.data());
  CHECK(root.z == Approx(follow.character.z + command[0]));

  CHECK_THROWS_WITH(flow::make_root_follow(0.0f), Catch::Contains("frame rate"));
  options.clamp_m = -1;
  CHECK_THROWS_WITH(flow::make_root_follow(20.0f, options), Catch::Contains("out of range"));
}
