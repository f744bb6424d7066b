// foot_contact.h — when each foot is on the ground, and how much it slides while it is (skating).
//
// A foot marker (LHeel, RHeel, LToe, RToe) is in contact on frame t when it is both
//   low      its height is under the foot's planted height + height_m, where the planted height
//            is a low percentile of that marker kind's heights over the clip (left and right pooled:
//            the clip's own ground as that marker sees it, so generated clips that float or sink are
//            measured against their own floor, and a foot held up all clip long stays out of contact);
//   not swinging  its horizontal speed is under swing_mps: height does most of the separating, the
//            speed keeps out the low, fast frames of touch-down (a heel decelerates from ~3 m/s over
//            2-3 frames at 20 fps). A slide at a third of walking speed (~0.45 m/s) stays in
//            contact; a foot dragged along faster than 1 m/s counts as swinging.
// Contact frames are then cleaned: gaps of at most max_gap_s are closed, runs shorter than
// min_contact_s are dropped. A contact is a maximal run: its frames [begin, end), where it was
// planted (the mean position over the run) and how far it slid (its speeds integrated over the run).
//
// Skating, per foot or pooled: over contact frames, the median and mean horizontal speed (m/s);
// over contacts, the mean sliding distance (cm).
// A frame's speed is the smaller of its backward and forward one-sided horizontal speeds: on the
// frame a foot lands or lifts, one side still sees the swing (a central difference smears it into
// the stance's ends); on a sliding foot both see the slide.
// Tuned on training-split Bandai walks at 20 fps (36 clips, 4.3k heel contact frames): planted
// heels read a median 0.045 m/s (mean 0.13: the ends of stances, heel strike and roll), 6.3 cm slid
// per contact, 1.95 heel contacts per second; toes 0.023 m/s. Running heels barely touch: 0.18 m/s.
// Everything here is batch (it allocates); the live viewer has its own windowed form.
//
// Contents:  options · contacts · skating · the live form
#pragma once
#include "flow/motion/clip.h"

#include <array>
#include <cstdint>
#include <vector>

namespace flow {

constexpr std::array<int, 4> kFootMarkers = {LHeel, RHeel, LToe, RToe};

// ---------------------------------------------------------------- options
struct FootContactOptions {
  float height_m = 0.02f;           // above the planted height
  float swing_mps = 1.0f;           // faster is swinging, whatever the height
  float ground_percentile = 0.05f;  // of the marker kind's heights over the clip: its planted height
  float max_gap_s = 0.1f;           // shorter breaks inside a contact are closed
  float min_contact_s = 0.1f;       // shorter runs are not contacts
};

// ---------------------------------------------------------------- contacts
struct FootContact {
  int begin = 0, end = 0;            // frames [begin, end)
  Eigen::Vector3f planted{0, 0, 0};  // mean position over the contact, world metres
  float slide_m = 0;                 // horizontal distance slid: the speeds integrated over the contact
  int frames() const { return end - begin; }
};

struct FootContacts {
  int marker = LHeel;
  float ground_y = 0;               // the planted height the test used
  std::vector<uint8_t> in_contact;  // per frame, 0/1 (after gap closing and the minimum length)
  std::vector<float> speed;         // horizontal speed per frame (the smaller one-sided), m/s
  std::vector<FootContact> contacts;
};

// A marker's horizontal speed over the step from each frame to the next, m/s (the last frame's: 0);
// contact speeds take the smaller of a frame's two steps, foot cleanup the step ahead.
std::vector<float> ahead_speed(const Eigen::MatrixXf& markers, int marker, float fps);

// The planted height of a marker kind: the percentile of the heights of `marker` and its mirror.
float planted_height(const Clip& clip, int marker, float percentile);

// Contacts of one foot marker. Throws flow::Error on bad options or markers (NaN, wrong shape).
FootContacts foot_contacts(const Clip& clip, int marker, const FootContactOptions& options = {});

// ---------------------------------------------------------------- skating
struct SkateStats {
  int contact_frames = 0, contacts = 0;
  double median_mps = 0, mean_mps = 0;  // horizontal speed over contact frames
  double slide_cm = 0;                  // mean sliding distance per contact
  bool valid() const { return contact_frames > 0; }
};

// Pools any number of feet (of one clip or many): call add() for each, then finish().
struct SkatePool {
  std::vector<float> speeds;  // contact frames' speeds
  double slide_m_sum = 0;
  int contacts = 0;
};
void add(SkatePool& pool, const FootContacts& foot);
void add(SkatePool& pool, const SkatePool& other);
SkateStats finish(SkatePool pool);

SkateStats skate_stats(const FootContacts& foot);

// Per foot marker (kFootMarkers' order) and pooled over the two heels: `heels` is what the
// evaluation calls foot_skate.
struct FootSkating {
  std::array<FootContacts, 4> feet;
  std::array<SkateStats, 4> per_foot;
  SkateStats heels, toes;
};
FootSkating foot_skating(const Clip& clip, const FootContactOptions& options = {});

// ---------------------------------------------------------------- the live form
// The heels' skating over a ring of recent frames, for the viewer: push one pose per frame,
// analyze() reads the median and mean speed over the window's contact frames (low against the
// window's own ground and under swing_mps, as above; no gap closing or minimum run: a live
// read-out of the last seconds). Allocates nothing once made.
struct SkateWindow {
  int capacity = 0;  // frames kept
  float fps = 20.0f;
  int frames = 0;                          // frames pushed so far
  int head = 0;                            // next write slot
  std::vector<float> height[2], speed[2];  // per heel: the height and speed of each kept frame
  std::vector<float> scratch;              // heights, then contact speeds, for the medians
  Eigen::Vector3f last[2][2];              // per heel: the two newest positions (older first)
  SkateStats stats;                        // the last analysis
  bool in_contact[2] = {false, false};     // the newest analysed frame, per heel
};

SkateWindow make_skate_window(float seconds, float fps);
void push_pose(SkateWindow& window, const float* pose);  // one frame, kPoseDim floats, world space
const SkateStats& analyze(SkateWindow& window, const FootContactOptions& options = {});

}  // namespace flow
