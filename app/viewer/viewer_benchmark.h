// viewer_benchmark.h — the viewer loop's frame clock, and what `flowstep view --benchmark` prints
// from it when the loop ends: frame times (median, p99, mean), CPU time per frame over every
// thread, how much of the panels the UI layer redrew, and each slot's engine time per model frame.
#pragma once
#include "app/viewer/viewer_state.h"

#include <chrono>
#include <string>
#include <vector>

namespace app {

struct FrameClock {
  std::chrono::steady_clock::time_point last = std::chrono::steady_clock::now();
  std::vector<double> frame_ms;     // every frame but the first
  double cpu_at_first_frame = 0.0;  // process CPU seconds (every thread: the rasterizer's too)
};

// Seconds since the last call: the frame `rendered_frames` took (the first call starts the CPU clock).
double measure_frame(FrameClock& clock, int rendered_frames);

// What the benchmark says of the window and the UI layer, read before they close.
struct BenchmarkSetting {
  std::string renderer;
  int samples = 0;
  bool ui_cached = false;
  double ui_redrawn = 1.0;  // the fraction of the panels' pixels redrawn per frame
};

void print_benchmark(const ViewerState& state, const FrameClock& clock, const BenchmarkSetting& setting);

}  // namespace app
