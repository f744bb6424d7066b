// gaps.cpp — NaN to the unseen mask and placeholders; the mask under resampling; gap statistics.
#include "flow/exchange/gaps.h"

#include "flow/core/error.h"
#include "flow/exchange/resample.h"

#include <algorithm>
#include <cmath>

namespace flow {

void mark_gaps_from_nan(Clip& clip, const std::string& where) {
  const int frames = clip.frames();
  std::vector<std::array<bool, kMarkers>> unseen(static_cast<size_t>(frames));
  bool any = false;
  for (int t = 0; t < frames; ++t)
    for (int m = 0; m < kMarkers; ++m) {
      bool nan = false;
      for (int a = 0; a < 3; ++a) {
        const float v = clip.markers(3 * m + a, t);
        if (std::isinf(v))
          throw file_error(where, 0,
                           "markers[" + std::to_string(t) + ", " + std::to_string(m) + ", " + std::to_string(a) +
                               "] (" + std::string(kMarkerNames[m]) + " on frame " + std::to_string(t) +
                               ") is infinite");
        nan = nan || std::isnan(v);
      }
      unseen[t][m] = nan;
      any = any || nan;
    }
  clip.unseen.clear();
  if (!any) return;
  for (int m = 0; m < kMarkers; ++m) {
    int previous = -1;  // last seen frame
    for (int t = 0; t <= frames; ++t) {
      if (t < frames && unseen[t][m]) continue;
      if (t == frames && previous < 0)
        throw file_error(where, 0, "marker " + std::string(kMarkerNames[m]) + " is never seen (NaN on every frame)");
      for (int g = previous + 1; g < t; ++g) {  // the gap (previous, t): a line, held past either end
        const int a = previous >= 0 ? previous : t, b = t < frames ? t : previous;
        const float w = a == b ? 0.0f : float(g - a) / float(b - a);
        clip.markers.block<3, 1>(3 * m, g) =
            (1 - w) * clip.markers.block<3, 1>(3 * m, a) + w * clip.markers.block<3, 1>(3 * m, b);
      }
      previous = t;
    }
  }
  clip.unseen = std::move(unseen);
}

std::vector<std::array<bool, kMarkers>> resample_unseen(const std::vector<std::array<bool, kMarkers>>& unseen,
                                                        double from_fps, double to_fps) {
  if (unseen.empty()) return {};
  const int n = static_cast<int>(unseen.size());
  const int count = resampled_frame_count(n, from_fps, to_fps);
  std::vector<std::array<bool, kMarkers>> out(static_cast<size_t>(count));
  for (int k = 0; k < count; ++k) {
    const double s = std::min(k * from_fps / to_fps, double(n - 1));
    const int i = static_cast<int>(std::floor(s));
    const bool blends_next = s - i > 1e-6 && i + 1 < n;
    for (int m = 0; m < kMarkers; ++m) out[k][m] = unseen[i][m] || (blends_next && unseen[i + 1][m]);
  }
  return out;
}

GapStats gap_stats(const Clip& clip) {
  GapStats stats;
  const int frames = static_cast<int>(clip.unseen.size());
  for (int m = 0; m < kMarkers; ++m) {
    int run = 0;
    for (int t = 0; t <= frames; ++t) {
      if (t < frames && clip.unseen[t][m]) {
        ++run;
        ++stats.unseen_values;
        continue;
      }
      if (run > 0) {
        ++stats.gaps;
        ++stats.gaps_per_marker[m];
        if (run > stats.longest_frames) stats.longest_frames = run, stats.longest_marker = m;
      }
      run = 0;
    }
  }
  for (const auto& frame : clip.unseen)
    stats.frames_with_gaps += std::any_of(frame.begin(), frame.end(), [](bool u) { return u; });
  return stats;
}

}  // namespace flow
