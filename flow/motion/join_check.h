// join_check.h — is a join between two pieces of motion a pop? (for edits: a regenerated span, a splice)
//
// Whole-body acceleration of frame t: the median over the 21 markers of |p(t+1) - 2 p(t) + p(t-1)| fps²
// (m/s²): the median, so that a hand's flick is not a pop but the whole body jumping is. A join between
// frames j-1 and j is judged on the frames whose second difference reads across it (j-1 and j).
// Planted feet across a join: a foot marker in contact (foot_contact.h) on both frames j-1 and j must
// stay where it is (its horizontal step between them small).
#pragma once
#include "flow/motion/clip.h"

#include <vector>

namespace flow {

// Per frame (0 on the first and last).
std::vector<float> body_acceleration(const Clip& clip);

// The q-quantile (0..1) of the interior frames' body_acceleration over clips (skipping clips of fewer
// than 3 frames); 0 for none.
double body_acceleration_quantile(const std::vector<Clip>& clips, double q);

struct JoinCheck {
  int frame = 0;                 // j: the first frame after the join
  double acceleration_mps2 = 0;  // the larger of body_acceleration at j-1 and j
  int planted_feet = 0;          // foot markers in contact on both j-1 and j
  double planted_step_m = 0;     // the largest horizontal step of those feet from j-1 to j
};

// Needs 1 <= j < frames - 1.
JoinCheck check_join(const Clip& clip, int frame);

}  // namespace flow
