// viewer_benchmark.cpp — the frame clock and the --benchmark report (see viewer_benchmark.h).
#include "app/viewer/viewer_benchmark.h"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <numeric>
#include <thread>

namespace app {
namespace {

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[static_cast<std::size_t>(q * static_cast<double>(values.size() - 1) + 0.5)];
}

}  // namespace

double measure_frame(FrameClock& clock, int rendered_frames) {
  const auto now = std::chrono::steady_clock::now();
  const double measured = std::chrono::duration<double>(now - clock.last).count();
  clock.last = now;
  if (rendered_frames > 0)
    clock.frame_ms.push_back(measured * 1000.0);
  else
    clock.cpu_at_first_frame = process_cpu_seconds();
  return measured;
}

void print_benchmark(const ViewerState& state, const FrameClock& clock, const BenchmarkSetting& setting) {
  const std::vector<double>& frame_times = clock.frame_ms;
  const ViewerOptions& options = state.options;
  const double frames = static_cast<double>(std::max<std::size_t>(frame_times.size(), 1));
  const double mean = std::accumulate(frame_times.begin(), frame_times.end(), 0.0) / frames;
  std::printf(
      "benchmark: %zu frames at %dx%d on %s, msaa %d, compare mode with plots: frame median %.2f ms, "
      "p99 %.2f ms, mean %.2f ms (%.0f fps median, %.0f fps mean)\n",
      frame_times.size(), options.width, options.height, setting.renderer.c_str(), setting.samples,
      percentile(frame_times, 0.5), percentile(frame_times, 0.99), mean,
      1000.0 / std::max(percentile(frame_times, 0.5), 1e-6), 1000.0 / std::max(mean, 1e-6));
  std::printf("benchmark: CPU %.2f ms per frame, all threads (%d cores)\n",
              1000.0 * (process_cpu_seconds() - clock.cpu_at_first_frame) / frames,
              int(std::thread::hardware_concurrency()));
  if (setting.ui_cached)
    std::printf("benchmark: panels redrawn: %.1f%% of their pixels per frame\n", 100.0 * setting.ui_redrawn);
  else
    std::printf("benchmark: panels drawn directly every frame (no UI layer)\n");
  for (int s = 0; s < slot_count(state); ++s)
    std::printf("benchmark: %s: engine %.2f ms per model frame%s\n", state.slots[s].source.name.c_str(),
                state.slots[s].engine_ms_average, state.slots[s].source.is_model ? "" : " (playback, not a model)");
}

}  // namespace app
