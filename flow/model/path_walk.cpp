// path_walk.cpp — walking a path with the generator (see path_walk.h).
#include "flow/model/path_walk.h"

#include "flow/model/generator.h"
#include "flow/motion/foot_lock.h"

#include <vector>

namespace flow {

PathWalk walk_path(const FlowModel& model, const Path& path, const PathWalkOptions& options) {
  PathFollower follower = make_follower(path, options.follow);
  GeneratorOptions generator_options;
  generator_options.temperature = options.temperature;
  Generator gen = make_generator(model, 1, generator_options);
  start_from_model_seed(gen, 0, options.seed);

  // The seed moved rigidly: its last root (where generation starts) onto the path's start.
  const int history = model.history();
  const RootState seed_end = gen.root[0], target = path_start(path);
  RootState moved;
  moved.heading = target.heading - seed_end.heading;
  const Eigen::Vector3d offset = world_from_body(moved, {seed_end.x, 0, seed_end.z});
  moved.x = target.x - offset.x();
  moved.z = target.z - offset.z();
  const Eigen::MatrixXf poses = Eigen::Map<const Eigen::MatrixXf>(gen.seed_poses.col(0).data(), kPoseDim, history);
  const Eigen::MatrixXf controls =
      Eigen::Map<const Eigen::MatrixXf>(gen.seed_controls.col(0).data(), kControlDim, history);
  start(gen, 0, poses, controls, moved, options.seed);

  // The controller starts at the seed's own last velocity, so the first frames do not jerk.
  const Eigen::Vector3f last = controls.col(history - 1);
  const Eigen::Vector3d seed_step = world_from_body(RootState{0, 0, gen.root[0].heading}, {last[1], 0, last[0]});
  follower.velocity = Eigen::Vector2d(seed_step.x(), seed_step.z()) * model.fps;

  const int budget = options.max_frames > 0 ? options.max_frames : follow_frame_budget(path, model.fps);
  std::vector<FootLock> locks(options.lock_feet ? 1 : 0, make_foot_lock(model.fps));
  std::vector<Eigen::VectorXf> frames, commanded;
  std::vector<float> log_likelihood;
  while (!follower.done && int(frames.size()) < budget && !gen.diverged(0)) {
    const Eigen::Vector3f control = follow_step(follower, gen.root[0], model.fps);
    step(gen, control, locks);
    frames.push_back(gen.world.col(0));
    commanded.push_back(control);
    log_likelihood.push_back(gen.log_likelihood[0]);
  }
  PathWalk walk;
  walk.arrived = follower.done;
  walk.diverged_at = gen.diverged_at[0];
  walk.locked_frames = locks.empty() ? 0 : locks[0].locked_frames;
  walk.clip.fps = model.fps;
  const Eigen::Index n = Eigen::Index(frames.size());
  walk.clip.markers.resize(kPoseDim, n);
  walk.clip.controls.resize(kControlDim, n);
  walk.log_likelihood.resize(n);
  for (Eigen::Index t = 0; t < n; ++t) {
    walk.clip.markers.col(t) = frames[size_t(t)];
    walk.clip.controls.col(t) = commanded[size_t(t)];
    walk.log_likelihood[t] = log_likelihood[size_t(t)];
  }
  return walk;
}

Eigen::Matrix2Xd hip_track(const Clip& clip) {
  Eigen::Matrix2Xd hips(2, clip.frames());
  for (int t = 0; t < clip.frames(); ++t)
    hips.col(t) = Eigen::Vector2d(clip.markers(3 * Hip, t), clip.markers(3 * Hip + 2, t));
  return hips;
}

}  // namespace flow
