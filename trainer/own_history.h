// own_history.h — training on the model's own frames (beyond the paper): each scored frame's history
// gets, in place of the data's frames inside the window, the model's one-step predictions of them.
//
// Teacher-forced, the flow only ever sees true histories; generating, it sees its own frames, each a
// centimetre or so off where the data would have been (a planted foot nudged forward), and it goes on
// from there: the slide builds up. Here one extra inverse pass (no gradient) samples every scored
// frame at temperature τ from its true history; frame t's history then holds those samples for the
// window's frames t−1, t−2, … while the target stays the data's x_t, so the model learns to pull a
// foot that its own last frame let slip back to where the older frames put it. The markers that the
// window's history lacks stay missing. A first-order stand-in for full rollouts: the samples come from
// true histories, so their errors do not compound, but it runs every frame of the window in parallel.
#pragma once
#include "trainer/data.h"
#include "trainer/flow.h"

namespace flow::train {

// `batch.context.history` with the window's own frames replaced by the model's samples of them.
// Needs the anchor (an augmented batch: make_batch with augmentation) for the missing markers.
torch::Tensor own_history(FlowNetImpl& model, const Batch& batch, const torch::Tensor& masked_pose, double temperature);

}  // namespace flow::train
