// foot_cleanup.h — foot-contact cleanup for what leaves the studio: planted feet that stay planted.
//
// Optional, and labelled wherever it is used (`generate --clean-feet`, `export --clean-feet`, the
// viewer's "clean feet" toggle); the evaluation judges raw model output. The reference behaviour
// is the foot locking of Holden's Motion-Matching demo:
//   1. contacts of each heel and toe (foot_contact.h);
//   2. while a heel is in contact it is pinned where it touched down (the toe likewise, where the
//      toe touched down, at the foot's own length from the heel);
//   3. the leg follows by a two-bone IK, hip joint -> knee -> heel: the hip joint stays, the knee
//      stays in the plane the raw leg bent in, and every bone keeps this frame's length; a pin out
//      of the leg's reach is approached softly (the knee kept slightly bent), never snapped to;
//   4. pins fade in before touch-down and out after lift-off over blend_s with a smoothstep weight,
//      so the correction never jumps (its acceleration stays bounded, see the tests).
// Only the legs' six markers below the hip joints move. Batch (allocates); not the real-time path.
#pragma once
#include "flow/motion/clip.h"
#include "flow/motion/foot_contact.h"

namespace flow {

struct FootCleanupOptions {
  FootContactOptions contacts;  // what counts as a contact (foot_contact.h)
  float blend_s = 0.25f;        // fade in before touch-down and out after lift-off
};

struct FootCleanupReport {
  int heel_contacts = 0, toe_contacts = 0;  // pinned
  int unreachable_frames = 0;  // heel frames whose pin lay beyond the leg's reach (placed as near as it goes)
  float max_shift_m = 0;       // the largest move of any marker
};

// The clip with its feet cleaned (markers only; controls, fps and gaps as given). Throws flow::Error
// for options out of range or a clip the contact detector refuses.
Clip clean_feet(const Clip& clip, const FootCleanupOptions& options = {}, FootCleanupReport* report = nullptr);

}  // namespace flow
