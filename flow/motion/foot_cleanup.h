// foot_cleanup.h — foot-contact cleanup for what leaves the studio: planted feet that stay planted.
//
// Optional, and labelled wherever it is used (`generate --clean-feet`, `export --clean-feet`, the
// viewer's "clean feet" toggle); the evaluation judges raw model output. The reference behaviour
// is the foot locking of Holden's Motion-Matching demo (controller.cpp's contact lock):
//   1. contacts of each heel and toe (foot_contact.h);
//   2. on touch-down a marker is locked where its corrected position is then (so the lock itself
//      moves nothing) and stays there while in contact; the toe is locked on its own contacts and
//      placed at the foot's own length from the heel, pointing at its track;
//   3. a lock is released at lift-off, or early when the raw marker gets farther than
//      unlock_radius_m from its pin: a real foot that pivots or shuffles is followed, not dragged,
//      and no marker is moved much more than the radius (the contact stays free until the next);
//   4. every switch (lock, release) hands the difference between pin and raw marker, position and
//      velocity, to an offset that decays as a critically damped spring with half-life halflife_s
//      (inertialization): position and velocity stay continuous, so the correction adds no pops;
//   5. the leg follows by a two-bone IK, hip joint -> knee -> heel: the hip joint stays, the knee
//      stays in the plane the raw leg bent in, and every bone keeps this frame's length; a goal out
//      of the leg's reach is approached softly (the knee kept slightly bent), never snapped to.
// Only the legs' six markers below the hip joints move. Batch (allocates); not the real-time path.
// Measured (defaults; tests/test_foot_cleanup.cpp): on the 46 test-split Bandai walks heel skating
// median / mean 0.048 / 0.133 -> 0.020 / 0.082 m/s, no marker moved more than 9.7 cm (the old
// pin-at-touch-down moved one 25.5 cm), added acceleration at most 23 m/s^2 against the raw legs'
// own 52 (old: 59), bones within 0.001 mm. On generated walks (MG, STMG x 2 seeds) 0.31 / 0.37 ->
// 0.065 / 0.27 m/s, shift at most 13.8 cm, added at most 18 m/s^2 (raw legs 46). Generated heels
// slide ~18 cm per stance, often faster than settle_mps: a bounded correction pins the slow part
// of each stance, not the whole slide, so their mean skating stays ~2.5x the data's (the old
// unbounded pins reached 0.04 m/s by moving feet up to 40 cm).
#pragma once
#include "flow/motion/clip.h"
#include "flow/motion/foot_contact.h"

namespace flow {

struct FootCleanupOptions {
  FootContactOptions contacts;  // what counts as a contact (foot_contact.h)
  // A planted heel of the mocap data rolls ~6 cm over a stance; generated feet slide more. 10 cm
  // pins the slides of generated stances and the roll of real ones, yet follows a foot that really
  // moves (a pivot, a shuffle) before the drag shows.
  float unlock_radius_m = 0.1f;
  // Planted: a contact frame whose step ahead is slower than this. A landing heel still
  // decelerates from ~1 m/s on its first contact frames (a pin there holds the foot short of where
  // it lands) and a lifting one speeds up on its last (a late release drags it); generated stances
  // slide at 0.3-0.6 m/s. 0.7 pins those and releases a lifting mocap foot within 10 cm.
  float settle_mps = 0.7f;
  float halflife_s = 0.1f;  // of the offsets left by a lock or release: 2 frames at 20 fps
};

struct FootCleanupReport {
  int heel_contacts = 0, toe_contacts = 0;  // stances pinned (one pin each)
  int followed = 0;            // of those, stances that slid too far for one pin within unlock_radius_m: the pin followed the foot for the excess
  int unreachable_frames = 0;  // heel frames whose pin lay beyond the leg's reach (placed as near as it goes)
  float max_shift_m = 0;       // the largest move of any marker
};

// The clip with its feet cleaned (markers only; controls, fps and gaps as given). Throws flow::Error
// for options out of range or a clip the contact detector refuses.
Clip clean_feet(const Clip& clip, const FootCleanupOptions& options = {}, FootCleanupReport* report = nullptr);

}  // namespace flow
