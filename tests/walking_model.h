// walking_model.h — random-weight models that speak in body-shaped poses, for the generator,
// reconstruction and CLI tests until trained models exist.
//
// make_random_model's normalization is random, so its poses have random bone lengths; and random
// weights sample every coordinate independently, which tears limbs apart at a real pose's spread.
// Here the pose mean (and the bone lengths, and the seed) come from the synthetic walk and the pose
// standard deviation is a stiff 4 mm, so a generated pose is the walk's mean pose give or take a
// few centimetres (bone ratios stay within about [0.5, 1.8] over 10,000 frames) and the divergence
// guard only fires when something really blows up.
#pragma once
#include "flow/motion/features.h"
#include "flow/motion/metrics.h"
#include "flow/model/model_file.h"
#include "tests/synthetic_walk.h"

namespace testmodel {

// Small sizes keep the tests fast; the structure (every block of every variant) is the same.
inline flow::Hyperparameters small_hyperparameters() {
  flow::Hyperparameters h;
  h.steps = 4;
  h.hidden = 24;
  h.history = 6;
  h.sgcn_layers = 2;
  h.sgcn_channels = 6;
  h.stgcn_layers = 1;
  h.stgcn_channels = 4;
  return h;
}

inline flow::Features walk_features(float seconds = 6.0f) {
  testwalk::WalkOptions o;
  o.seconds = seconds;
  o.turn_dps = 15.0f;
  return flow::to_features(testwalk::synthetic_walk(o).clip);
}

inline flow::FlowModel walking_model(flow::Variant variant, uint64_t seed,
                                     const flow::Hyperparameters& hyper = small_hyperparameters()) {
  flow::FlowModel model = flow::make_random_model(variant, hyper, seed);
  const flow::Features walk = walk_features();
  const auto stats = [](const Eigen::MatrixXf& m, float floor, Eigen::VectorXf& mean, Eigen::VectorXf& std) {
    mean = m.rowwise().mean();
    std = ((m.colwise() - mean).array().square().rowwise().mean().sqrt()).max(floor).matrix();
  };
  stats(walk.controls, 0.002f, model.norm.control_mean, model.norm.control_std);
  model.norm.pose_mean = walk.poses.rowwise().mean();
  model.norm.pose_std = Eigen::VectorXf::Constant(flow::kPoseDim, 0.004f);
  model.bone_lengths = flow::bone_lengths(model.norm.pose_mean);
  model.seed_poses = walk.poses.leftCols(hyper.history + 10);
  model.seed_controls = walk.controls.leftCols(hyper.history + 10);
  model.fps = walk.fps;
  return model;
}

}  // namespace testmodel
