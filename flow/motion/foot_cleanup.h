// foot_cleanup.h — foot-contact cleanup for what leaves the studio: planted feet that stay planted.
//
// Optional, and labelled wherever it is used (`generate --clean-feet`, `export --clean-feet`, the
// viewer's "clean feet" toggle); the evaluation judges raw model output. Offline: the whole clip
// is known, so each stance is placed where the foot is over all of it, not where it touched down.
//   1. contacts of each heel and toe (foot_contact.h); a stance is a contact's planted frames,
//      first to last (planted: the step ahead slower than settle_mps);
//   2. its target is the mean of the raw marker over those frames: a foot sliding L is then moved at
//      most ~L/2 either way, so one still target holds a slide of up to twice unlock_radius_m;
//   3. no target is farther than unlock_radius_m from its raw marker: a stance that slid farther is
//      centred on the smallest ball around its raw positions and its target follows the raw marker on
//      a leash of the radius (still while inside it, dragged by the excess only; "followed" in the
//      report): a real foot that pivots or shuffles is followed, not dragged;
//   4. the correction (target - raw) is exact on the stance and handed, position and velocity, to a
//      critically damped spring (half-life halflife_s) at both ends: backward in time before the
//      first planted frame, forward after the last. Far from a stance the offset is zero, the foot
//      arrives at its target already still, and nothing jumps (inertialization, as the foot locking
//      of Holden's Motion-Matching demo, there only forward); the toe is cleaned on its own stances
//      and placed at the foot's own length from the heel, pointing at its track;
//   5. the leg follows by a two-bone IK, hip joint -> knee -> heel: the hip joint stays, the knee
//      stays in the plane the raw leg bent in (turned with the leg), and every bone keeps this
//      frame's length; a goal out of the leg's reach is approached softly (the knee kept slightly
//      bent), never snapped to.
// Only the legs' six markers below the hip joints move. Batch (allocates); not the real-time path.
// The bounds it keeps on mocap and generated walks are tests/motion/test_foot_cleanup.cpp's; what it
// measured there is in docs/measurements.md.
#pragma once
#include "flow/motion/clip.h"
#include "flow/motion/foot_contact.h"

namespace flow {

struct FootCleanupOptions {
  FootContactOptions contacts;  // what counts as a contact (foot_contact.h)
  // No target is farther than this from its raw marker. A planted heel of the mocap data rolls a few
  // cm over a stance, a generated one slides farther: placed at its middle, each stays within the radius of one target
  // within the radius, and a foot that really moves (a pivot, a shuffle) is followed beyond it.
  float unlock_radius_m = 0.1f;
  // Planted: a contact frame whose step ahead is slower than this. A landing heel still
  // decelerates from ~1 m/s on its first contact frames and a lifting one speeds up on its last:
  // those stay out of the stance and its mean (the springs ease them); a sliding generated stance,
  // slower than that, is in.
  float settle_mps = 0.7f;
  float halflife_s = 0.1f;  // of the offsets handed over at a stance's ends: 2 frames at 20 fps
};

struct FootCleanupReport {
  int heel_contacts = 0, toe_contacts = 0;  // stances cleaned (one target each)
  int followed = 0;            // of those, stances that slid too far for one still target within unlock_radius_m:
                               // their target followed the raw foot by the excess
  int unreachable_frames = 0;  // heel frames whose target lay beyond the leg's reach (placed as near as it goes)
  float max_shift_m = 0;       // the largest move of any marker
};

// The clip with its feet cleaned (markers only; controls, fps and gaps as given). Throws flow::Error
// for options out of range or a clip the contact detector refuses.
Clip clean_feet(const Clip& clip, const FootCleanupOptions& options = {}, FootCleanupReport* report = nullptr);

}  // namespace flow
