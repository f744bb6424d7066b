// report_format.h — the number formatting and row lookup that flow/eval's report writers share
// (internal to flow/eval: report*.cpp, walk_check_report.cpp, claims.cpp, gaps.cpp, protocol.cpp).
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

// JSON has no NaN: a measure that does not apply is null.
inline nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace flow::report_format
