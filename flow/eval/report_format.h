// report_format.h — the number formatting and row lookup that the report's writers share (internal to
// flow/eval: report.cpp, report_compare.cpp, report_json.cpp, walk_check_report.cpp).
#pragma once
#include "flow/eval/evaluation.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <string>

namespace flow::report_format {

// The row of `task` for that model and input (and fill, for reconstruction); the ground truth's for
// Task::GroundTruth; null if the evaluation has no such row.
inline const Row* find_row(const Evaluation& eval, Task task, int model, int config, FillMode fill = FillMode::Reverse,
                           bool anchor = false) {
  for (const Row& row : eval.rows)
    if (row.spec.task == task &&
        (task == Task::GroundTruth ||
         (row.spec.model == model && row.spec.config == config &&
          (task != Task::Reconstruction || (row.spec.fill == fill && row.spec.anchor == anchor)))))
      return &row;
  return nullptr;
}

inline std::string fixed(double v, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

inline bool has_number(const nlohmann::json& object, const char* key) {
  return object.is_object() && object.contains(key) && object[key].is_number();
}

// JSON has no NaN: a measure that does not apply is null.
inline nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

inline double rounded(double v, int decimals) {
  return std::round(v * std::pow(10.0, decimals)) / std::pow(10.0, decimals);
}

// "12.3 ± 0.4" over several seeds, "12.3" over one, "—" when not applicable.
inline std::string format_spread(const Spread& s, int decimals, double scale) {
  if (!std::isfinite(s.mean)) return "—";
  std::string text = fixed(s.mean * scale, decimals);
  if (s.per_seed.size() > 1) text += " ± " + fixed(s.std * scale, decimals);
  return text;
}

}  // namespace flow::report_format
