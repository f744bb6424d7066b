// held_feet.h — targets in which a planted foot stays where the history put it (beyond the paper).
//
// Trained with drift (data.h's Augmentation::drift), the history and the anchor carry an error that the
// target does not: from a history whose planted heel stands a centimetre off, the data's frame asks
// the flow to move that heel the centimetre back, in one frame. The model learns to pull its own
// errors back, which is the point of drift, but for a planted foot that pull is a slide, and the feet
// skate. An animator corrects a foot while it swings and leaves it where it stands. Held, each heel or
// toe that the data keeps planted in frame t (moved less than `tolerance_m` from frame t−1, carried
// into frame t's body frame by the controls) gets the anchor's error at t−1, carried the same way, on
// its target, weighted by how still it stands: it stays where the anchor stood; the body and every
// swinging foot keep the data's target and are pulled back. A foot the anchor misses keeps the data's.
// Measured on stmg-robust (README): it skates more, not less.
#pragma once
#include "trainer/data.h"
#include "trainer/flow.h"

namespace flow::train {

// `batch.x` with the planted feet held (needs an augmented batch: its anchor, and `previous`). Returns
// the held weight summed over the foot markers of the real frames.
double hold_planted_feet(Batch& batch, const Normalization& norm, double tolerance_m);

}  // namespace flow::train
