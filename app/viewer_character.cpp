#include "app/viewer_character.h"

#include <cmath>
#include <memory>

namespace app {
namespace {

using Vec3 = Eigen::Vector3f;

void put(std::array<float, flow::kPoseDim>& pose, int marker, const Vec3& p) {
  pose[3 * marker] = p.x(), pose[3 * marker + 1] = p.y(), pose[3 * marker + 2] = p.z();
}

// Knee of a two-bone leg from hip to ankle (both bones `bone` long), bending forward (+z).
Vec3 knee_between(const Vec3& hip, const Vec3& ankle, float bone) {
  const Vec3 d = ankle - hip;
  const float reach = std::fmin(d.norm(), 2.0f * bone - 1e-4f);
  const float bend = std::sqrt(std::fmax(bone * bone - 0.25f * reach * reach, 0.0f));
  const Vec3 along = d.normalized();
  const Vec3 forward = (Vec3(0, 0, 1) - along * along.z()).normalized();
  return hip + along * (0.5f * reach) + forward * bend;
}

}  // namespace

std::array<float, flow::kPoseDim> synthetic_walk_pose(float phase, float stride_scale) {
  using namespace flow;
  std::array<float, kPoseDim> pose{};
  const float amplitude = 0.32f * stride_scale;  // foot travel either side of the hip, metres
  const float bob = 0.015f * stride_scale * std::cos(2.0f * phase);
  const Vec3 hip(0.0f, 0.93f + bob, 0.0f);
  put(pose, Hip, hip);
  for (int side = 0; side < 2; ++side) {  // 0 left (+x), 1 right
    const float p = phase + (side ? 3.14159265f : 0.0f);
    const float x = side ? -0.1f : 0.1f;
    const Vec3 hip_joint = hip + Vec3(x, -0.02f, 0.0f);
    const float lift = 0.09f * stride_scale * std::fmax(0.0f, -std::sin(p));  // swing when moving forward
    const Vec3 heel(x * 1.1f, 0.08f + lift, amplitude * std::cos(p) - 0.03f);
    const Vec3 toe = heel + Vec3(0.0f, -0.05f, 0.16f);
    put(pose, side ? RHipJoint : LHipJoint, hip_joint);
    put(pose, side ? RKnee : LKnee, knee_between(hip_joint, heel, 0.445f));
    put(pose, side ? RHeel : LHeel, heel);
    put(pose, side ? RToe : LToe, toe);
  }
  const float lean = 0.03f * stride_scale;
  put(pose, LowerBack, hip + Vec3(0.0f, 0.1f, 0.0f));
  put(pose, Spine, hip + Vec3(0.0f, 0.27f, lean * 0.5f));
  put(pose, Neck, hip + Vec3(0.0f, 0.52f, lean));
  put(pose, Head, hip + Vec3(0.0f, 0.68f, lean + 0.03f));
  for (int side = 0; side < 2; ++side) {  // arms swing against the legs
    const float swing = 0.35f * stride_scale * std::cos(phase + (side ? 0.0f : 3.14159265f));
    const float x = side ? -0.19f : 0.19f;
    const Vec3 shoulder = hip + Vec3(x, 0.48f, lean);
    const Vec3 elbow = shoulder + 0.28f * Vec3(x * 0.15f, -std::cos(swing), std::sin(swing));
    const Vec3 hand = elbow + 0.26f * Vec3(x * 0.1f, -std::cos(swing * 1.3f + 0.15f), std::sin(swing * 1.3f + 0.15f));
    put(pose, side ? RShoulder : LShoulder, shoulder);
    put(pose, side ? RElbow : LElbow, elbow);
    put(pose, side ? RHand : LHand, hand);
    put(pose, side ? RHandIndex : LHandIndex, hand + 0.08f * (hand - elbow).normalized());
  }
  return pose;
}

CharacterSource make_synthetic_source() {
  struct State { float phase = 0.0f, stride = 0.0f; };
  auto state = std::make_shared<State>();
  CharacterSource source;
  source.name = "playback (procedural walker)";
  source.reset = [state](std::uint64_t, const MarkerMask&) { *state = {}; };
  source.step = [state](const CharacterInput& in, CharacterFrame& out) {
    const float speed = std::hypot(in.control.x(), in.control.y()) * 20.0f;  // m/s at the model rate
    const float cycle_metres = 1.25f + 0.35f * speed;  // one left + one right step
    state->phase += 6.2831853f * speed / cycle_metres / 20.0f;
    state->stride += 0.25f * (std::fmin(speed / 1.4f, 1.6f) - state->stride);  // eases in and out
    const auto body = synthetic_walk_pose(state->phase, state->stride);
    flow::place_pose(body.data(), in.root, out.markers.data());
    out.missing = in.missing;
  };
  return source;
}

CharacterSource make_playback_source(Eigen::MatrixXf body_poses, float clip_speed, float fps) {
  struct State { double cursor = 0.0; };
  auto state = std::make_shared<State>();
  auto poses = std::make_shared<Eigen::MatrixXf>(std::move(body_poses));
  CharacterSource source;
  source.name = "playback (clip poses)";
  source.reset = [state](std::uint64_t, const MarkerMask&) { *state = {}; };
  source.step = [state, poses, clip_speed, fps](const CharacterInput& in, CharacterFrame& out) {
    const float speed = std::hypot(in.control.x(), in.control.y()) * fps;
    state->cursor += speed / std::fmax(clip_speed, 0.1f);  // frames of the clip per tick
    const int frames = static_cast<int>(poses->cols());
    const int frame = static_cast<int>(std::fmod(state->cursor, static_cast<double>(frames)));
    flow::place_pose(poses->col(frame).data(), in.root, out.markers.data());
    out.missing = in.missing;
  };
  return source;
}

flow::Clip make_synthetic_clip(int frames, float fps, float speed) {
  flow::Clip clip;
  clip.fps = fps;
  clip.markers.resize(flow::kPoseDim, frames);
  const float cycle_metres = 1.25f + 0.35f * speed;
  for (int t = 0; t < frames; ++t) {
    const float distance = speed * static_cast<float>(t) / fps;
    const auto body = synthetic_walk_pose(6.2831853f * distance / cycle_metres, std::fmin(speed / 1.4f, 1.6f));
    flow::RootState root;
    root.z = distance;
    flow::place_pose(body.data(), root, clip.markers.col(t).data());
  }
  return clip;
}

}  // namespace app
