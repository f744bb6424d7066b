#include "app/viewer/viewer_character.h"

#include "flow/motion/synthetic_walk.h"

#include <cmath>
#include <memory>

namespace app {

CharacterSource make_playback_source(Eigen::MatrixXf body_poses, float clip_speed, float fps) {
  struct State {
    double cursor = 0.0;
  };
  auto state = std::make_shared<State>();
  auto poses = std::make_shared<Eigen::MatrixXf>(std::move(body_poses));
  CharacterSource source;
  source.name = "playback (clip poses)";
  source.reset = [state](std::uint64_t, const MarkerMask&) { *state = {}; };
  source.tick = [state, poses, clip_speed, fps](const CharacterInput& in, CharacterFrame& out) {
    const float speed = std::hypot(in.control.x(), in.control.y()) * fps;
    state->cursor += speed / std::fmax(clip_speed, 0.1f);  // frames of the clip per tick
    const int frames = static_cast<int>(poses->cols());
    const int frame = static_cast<int>(std::fmod(state->cursor, static_cast<double>(frames)));
    flow::place_pose(poses->col(frame).data(), in.root, out.markers.data());
    out.missing = in.missing;
  };
  return source;
}

CharacterSource make_synthetic_source() {
  flow::WalkOptions walk_options;
  walk_options.seconds = 2 * walk_options.cycle_s;  // straight ahead: two whole cycles loop seamlessly
  const flow::Walk walk = flow::synthetic_walk(walk_options);
  Eigen::MatrixXf body_poses(flow::kPoseDim, walk.clip.frames());
  for (int t = 0; t < walk.clip.frames(); ++t)
    flow::body_pose_of(walk.clip.markers.col(t).data(), walk.path[size_t(t)], body_poses.col(t).data());
  CharacterSource source = make_playback_source(std::move(body_poses), walk_options.speed, walk_options.fps);
  source.name = "playback (procedural walker)";
  return source;
}

}  // namespace app
