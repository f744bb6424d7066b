// metrics.h — the paper's two motion-quality measures: footstep analysis and bone-length analysis.
//
// Footsteps (foot sliding / stepping regularity). A heel (LHeel, RHeel) is in contact while its
// horizontal speed is under a tolerance v_tol (m/s); a footstep is a maximal run of contact frames,
// for either heel. The tolerance is swept from vtol_min to vtol_max in vtol_step, by default to
// 4 m/s: past the plateau of recorded walks (Bandai, 20 fps: the count holds from ~0.1-0.8 m/s to
// ~3 m/s and falls from there as stances merge through the swing; filtered runs reach their count
// only at 1.5-3 m/s), so f_est is the plateau, not the sweep's end:
//   f(v_tol)  the footstep count at each tolerance (the curve)
//   f_est     the largest count over the sweep
//   vtol95    the first tolerance at which the count reaches 0.95 * f_est
//   mu, sigma the mean and standard deviation of footstep duration (seconds) at vtol95
// Heel speed at frame t is the central difference (t-1, t+1), one-sided at the ends.
// Taken literally, a stance whose heel jitters around the tolerance breaks into runs of 1-2 frames,
// and the maximum over the sweep counts those fragments (Bandai walks at 20 fps: 2.3-3.0 "steps"
// per second of 0.14-0.19 s). The default is therefore robust: the contact signal first goes through
// a median filter of median_s seconds (fills gaps and removes blips shorter than half the window),
// and contact runs shorter than min_step_s are not footsteps. A walking heel is down for 0.3-0.5 s
// between heel strike and heel-off, so 0.2 s separates stances from fragments (Bandai walks: 1.8-1.9
// steps per second of 0.33-0.45 s). Running heels touch for only 0.1-0.2 s: lower min_step_s (0.05)
// for runs. FootstepOptions::literal() turns both off.
//
// Bone lengths (rigidity). Per frame and bone b (marker b+1 to its parent), the length; per bone its
// mean, its standard deviation over time and its RMSE against a reference length (the ground
// truth's mean lengths, or the clip's own); overall RMSE over all frames and bones, and sigma = the
// per-bone standard deviations averaged over bones.
//
// FootstepWindow computes the footstep statistics over a ring of recent frames for the live viewer:
// push one pose per frame; analyze() reuses its buffers and allocates nothing once warm.
#pragma once
#include "flow/motion/clip.h"

#include <array>
#include <string>
#include <vector>

namespace flow {

// ---------------------------------------------------------------- footsteps

struct FootstepOptions {
  float vtol_min = 0.005f, vtol_max = 4.0f, vtol_step = 0.005f;  // the sweep, m/s
  float median_s = 0.25f;   // median filter on the contact signal: odd window nearest median_s * fps
  float min_step_s = 0.2f;  // shorter contact runs are not footsteps (0 = every run counts)
  static FootstepOptions literal() { return {0.005f, 4.0f, 0.005f, 0.0f, 0.0f}; }
};

struct FootstepCurvePoint {
  float vtol = 0;
  int count = 0;
};

struct FootstepStats {
  int f_est = 0;
  float vtol95 = 0;
  double mu = 0, sigma = 0;  // footstep duration at vtol95, seconds
  double seconds = 0;        // length of the analysed motion
  std::vector<FootstepCurvePoint> curve;
  double steps_per_second() const { return seconds > 0 ? f_est / seconds : 0; }
};

// Horizontal speed (m/s) of one marker per frame.
std::vector<float> horizontal_speed(const Eigen::MatrixXf& markers, int marker, float fps);

// Footstep statistics of a clip (its markers and fps). Throws flow::Error on bad options or input.
FootstepStats footstep_stats(const Clip& clip, const FootstepOptions& options = {});

// Why a clip cannot be read for footsteps, or "" when it can: shorter than min_seconds (a gait cycle
// is about 1 s), or too still: neither heel ever faster than still_mps, so there is no swing to
// separate stances and every tolerance counts the whole clip as one "footstep" per heel.
std::string footstep_problem(const Clip& clip, float min_seconds = 1.0f, float still_mps = 0.2f);

// The same from heel speeds already computed (left and right, the same length): the core the batch
// and windowed forms share. `out` keeps its buffers between calls.
void footstep_stats_from_speeds(const float* left, const float* right, int frames, float fps,
                                const FootstepOptions& options, FootstepStats& out);

// ---------------------------------------------------------------- bone lengths

std::array<float, kBones> bone_lengths_at(const Eigen::MatrixXf& markers, int frame);
Eigen::MatrixXf bone_lengths(const Eigen::MatrixXf& markers);  // kBones x T
Eigen::VectorXf mean_bone_lengths(const Clip& clip);           // kBones

struct BoneStat {
  std::string name;  // the child marker's name ("LKnee" for the thigh)
  double mean = 0, sigma = 0, rmse = 0;
};

struct BoneStats {
  double rmse = 0, sigma = 0;
  std::vector<BoneStat> per_bone;  // kBones
};

// Against reference lengths (kBones, metres); the clip's own mean lengths when reference is empty.
BoneStats bone_stats(const Clip& clip, const Eigen::VectorXf& reference = {});

// ---------------------------------------------------------------- windowed footsteps

struct FootstepWindow {
  int capacity = 0;  // frames kept
  float fps = 20.0f;
  int frames = 0;                           // frames pushed so far (the window holds min(frames, capacity))
  int head = 0;                             // next write slot
  std::vector<float> speed[2];              // doubled rings: slot i is also at i + capacity
  std::vector<Eigen::Vector2f> last_heels;  // (x, z) of the heels two frames and one frame back
  FootstepStats stats;                      // the last analysis
};

FootstepWindow make_footstep_window(float seconds, float fps);
void push_pose(FootstepWindow& window, const float* pose);  // one frame, kPoseDim floats, world space
const FootstepStats& analyze(FootstepWindow& window, const FootstepOptions& options = {});

}  // namespace flow
