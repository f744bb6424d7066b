// development_model.cpp — random weights on a walking body's normalization (see development_model.h).
#include "flow/model/development_model.h"

#include "flow/core/stats.h"
#include "flow/model/model_file.h"
#include "flow/motion/metrics.h"
#include "flow/motion/synthetic_walk.h"

namespace flow {

Hyperparameters small_hyperparameters() {
  Hyperparameters h;
  h.flow_steps = 4;
  h.hidden = 24;
  h.history = 6;
  h.sgcn_layers = 2;
  h.sgcn_channels = 6;
  h.stgcn_layers = 1;
  h.stgcn_channels = 4;
  return h;
}

Features development_walk(float seconds) {
  WalkOptions o;
  o.seconds = seconds;
  o.turn_dps = 15.0f;
  return to_features(synthetic_walk(o).clip);
}

FlowModel make_development_model(Variant variant, uint64_t seed, const Hyperparameters& hyper) {
  FlowModel model = make_random_model(variant, hyper, seed);
  const Features walk = development_walk();
  RowStats control = floored_stats(walk.controls, 0.002f);
  model.norm.control_mean = std::move(control.mean);
  model.norm.control_std = std::move(control.std);
  model.norm.pose_mean = walk.poses.rowwise().mean();
  model.norm.pose_std = Eigen::VectorXf::Constant(kPoseDim, 0.004f);
  model.bone_lengths = bone_lengths(model.norm.pose_mean);
  model.seed_poses = walk.poses.leftCols(hyper.history + 10);
  model.seed_controls = walk.controls.leftCols(hyper.history + 10);
  model.fps = walk.fps;
  return model;
}

}  // namespace flow
