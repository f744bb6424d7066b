// gaps.h — markers a mocap take did not see: from NaN to a per-frame mask, and what the gaps are.
//
// Real takes lose a marker for a while (occlusion) and the exporter writes NaN there (an empty cell
// in a CSV). flowstep keeps such frames: Clip::unseen marks the marker on those frames and the
// coordinates get a placeholder, the straight line between the seen frames either side (held at the
// ends), so that everything downstream (features, plots, the viewer) sees finite numbers.
// `flowstep reconstruct --missing auto` replaces the placeholders with the model's fill.
#pragma once
#include "flow/motion/clip.h"

#include <string>

namespace flow {

// A marker is unseen on a frame where any of its three coordinates is NaN. Sets clip.unseen (left
// empty when nothing is missing) and fills the placeholders. Throws flow::Error "<where>: ..." for
// infinity (naming frame and marker) or a marker that is never seen at all.
void mark_gaps_from_nan(Clip& clip, const std::string& where);

// The mask at another frame rate (as resample.h resamples the markers): an output frame is unseen
// where either source frame it blends from with a non-zero weight is.
std::vector<std::array<bool, kMarkers>> resample_unseen(const std::vector<std::array<bool, kMarkers>>& unseen,
                                                        double from_fps, double to_fps);

struct GapStats {
  int gaps = 0;              // maximal runs of unseen frames, over all markers
  int longest_frames = 0;    // the longest run
  int longest_marker = -1;   // whose (-1 when there are no gaps)
  int frames_with_gaps = 0;  // frames on which at least one marker is unseen
  int unseen_values = 0;     // marker-frames unseen
  std::array<int, kMarkers> gaps_per_marker{};
};
GapStats gap_stats(const Clip& clip);

}  // namespace flow
