// progress.cpp — see progress.h.
#include "app/progress.h"

#include <cstdio>

namespace app {

std::string duration_text(double seconds) {
  const long s = long(seconds + 0.5);
  char text[32];
  if (s >= 3600)
    std::snprintf(text, sizeof text, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  else
    std::snprintf(text, sizeof text, "%ldm%02lds", s / 60, s % 60);
  return text;
}

void update_progress(ProgressLine& line, int64_t done, int64_t total) {
  using namespace std::chrono;
  const auto now = steady_clock::now();
  const double elapsed = duration<double>(now - line.start).count();
  if (elapsed < 2.0 || (line.shown && now - line.last_drawn < milliseconds(500))) return;
  line.last_drawn = now;
  line.shown = true;
  const double fraction = total > 0 ? double(done) / double(total) : 1.0;
  if (fraction > 0.0)
    std::fprintf(stderr, "\r%s %3d%%  %s left  ", line.label.c_str(), int(100 * fraction),
                 duration_text(elapsed * (1.0 - fraction) / fraction).c_str());
  else
    std::fprintf(stderr, "\r%s %3d%%  ", line.label.c_str(), 0);
  std::fflush(stderr);
}

void finish_progress(ProgressLine& line) {
  if (line.shown) std::fputc('\n', stderr);
  line.shown = false;
}

}  // namespace app
