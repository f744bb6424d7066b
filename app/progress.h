// progress.h — one progress line on stderr for a long command: "generate  45%  1m12s left",
// redrawn in place. Silent for the first two seconds, so short runs print nothing extra.
#pragma once
#include <chrono>
#include <cstdint>
#include <string>
#include <utility>

namespace app {

struct ProgressLine {
  explicit ProgressLine(std::string label_text) : label(std::move(label_text)) {}
  std::string label;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now(), last_drawn{};
  bool shown = false;
};

// Thread-safe enough for one caller; `done` of `total` items.
void update_progress(ProgressLine& line, int64_t done, int64_t total);
void finish_progress(ProgressLine& line);  // ends the line (a newline) if it was drawn

// "1m12s", "3h05m".
std::string duration_text(double seconds);

}  // namespace app
