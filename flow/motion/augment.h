// augment.h — the data augmentations of training: lateral mirroring and time reversal.
//
// Both act on features (features.h) and are exact for its conventions, so to_world of an augmented
// clip is the correspondingly transformed world clip:
//   mirror        swaps left and right markers (kMirror) and negates the body-frame lateral x, the
//                 sideways and the turn controls; the start state is kept, so the world motion is
//                 reflected about the vertical plane through the initial root along its heading.
//   time_reverse  plays the clip backwards: frame k is the original frame T-1-k, and the reversed
//                 clip starts at the original's last root state. Control k >= 1 is the original
//                 c_{T-k} = (v, dtheta), v = (sideways, forward), as (-R(-dtheta) v, -dtheta), R the
//                 floor rotation of features.h; c_0 = c_1.
// Applying either twice gives the input back (to float rounding).
// The world-level versions act on clips: mirror_x reflects about the x = 0 plane.
#pragma once
#include "flow/motion/features.h"

namespace flow {

Features mirror(const Features& features);
Features time_reverse(const Features& features);

Clip mirror_x(const Clip& clip);      // markers: swap sides, negate x; controls (if any) as above
Clip time_reverse(const Clip& clip);  // markers reversed; controls (if any) transformed as above

}  // namespace flow
