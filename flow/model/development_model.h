// development_model.h — random-weight models that speak in body-shaped poses: the viewer's models
// when no trained file is at hand, and the models of the generator, reconstruction, CLI and viewer
// tests and of bench_generate.
//
// make_random_model's normalization is random, so its poses have random bone lengths; and random
// weights sample every coordinate independently, which tears limbs apart at a real pose's spread.
// Here the pose mean (and the bone lengths, and the seed) come from the synthetic walk and the pose
// standard deviation is a stiff 4 mm, so a generated pose is the walk's mean pose give or take a
// few centimetres (bone ratios stay within about [0.5, 1.8] over 10,000 frames) and the divergence
// guard only fires when something really blows up.
#pragma once
#include "flow/model/flow_model.h"
#include "flow/motion/features.h"

#include <cstdint>

namespace flow {

// Small sizes that keep tests fast; the structure (every block of every variant) is the shipped one.
Hyperparameters small_hyperparameters();

// The development models' motion: the synthetic walker turning at 15 degrees/s, as features.
Features development_walk(float seconds = 6.0f);

// Random weights (make_random_model, deterministic for a seed) on development_walk's normalization.
FlowModel make_development_model(Variant variant, uint64_t seed, const Hyperparameters& hyper);

}  // namespace flow
