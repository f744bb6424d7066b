// option_range.h — the bounds of the options that size work (rates, lengths, windows), checked
// before any work starts, with a message that names the option and its range:
//     "--median-s must be in [0, 5] s, got 1e+07"
#pragma once
#include "flow/core/error.h"
#include "flow/io/limits.h"

#include <string>

namespace app {

// Throws unless lo <= value <= hi (NaN fails). `unit` follows the range ("s", "fps"), if any.
inline void check_range(const std::string& option, double value, double lo, double hi, const std::string& unit = "") {
  if (value >= lo && value <= hi) return;
  throw flow::Error(option + " must be in [" + flow::number_text(lo) + ", " + flow::number_text(hi) + "]" +
                    (unit.empty() ? "" : " " + unit) + ", got " + flow::number_text(value));
}

// A frame rate option: within limits::kMinFps and kMaxFps, or exactly 0 where 0 means "the file's".
inline void check_fps_option(const std::string& option, double fps, bool zero_keeps = false) {
  if (zero_keeps && fps == 0) return;
  if (fps >= flow::limits::kMinFps && fps <= flow::limits::kMaxFps) return;
  throw flow::Error(option + " must be " + (zero_keeps ? "0 (the file's rate) or " : "") + "in [" +
                    flow::number_text(flow::limits::kMinFps) + ", " + flow::number_text(flow::limits::kMaxFps) +
                    "] fps, got " + flow::number_text(fps));
}

}  // namespace app
