// synthetic_walk.h — a walking stick figure with a known root path and known footsteps: the motion
// of tests, benchmarks, the viewer's procedural walker and development models, none of which may
// depend on the shared motion data.
//
// The body walks at `speed` along a circular arc (`turn_dps`, 0 = straight) with a lateral hip sway.
// Each heel is planted (exactly still in world space) for 60% of a gait cycle of `cycle_s` seconds,
// the right foot half a cycle after the left, and swings to its next footprint in between; `contact`
// records the true stance of each heel per frame. On a straight path the body-frame poses repeat
// every cycle (a loop of cycle_s * fps frames when that is whole).
#pragma once
#include "flow/motion/features.h"

#include <vector>

namespace flow {

struct Walk {
  Clip clip;                     // world markers (no controls)
  std::vector<RootState> path;   // the exact (unsmoothed) root path per frame
  std::vector<bool> contact[2];  // left, right heel in stance
};

struct WalkOptions {
  float seconds = 6.0f, fps = 20.0f, speed = 1.3f, turn_dps = 0.0f;
  double x0 = 0.5, z0 = -1.0, heading0 = 0.3;  // start of the path
  float sway_m = 0.02f;                        // lateral hip sway amplitude
  float cycle_s = 1.1f;                        // gait cycle (two footsteps)
  float slide_mps = 0.0f;                      // heels (and toes) slide forward at this speed in stance
};

RootState walk_path_at(const WalkOptions& options, double time_s);
Walk synthetic_walk(const WalkOptions& options = {});

// The true footsteps of one heel: maximal runs of stance frames at least min_frames long.
int count_stances(const std::vector<bool>& contact, int min_frames = 1);

}  // namespace flow
