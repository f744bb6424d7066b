// control_range.h — the commands a model was trained on, so that a request beyond them is refused or
// held to them instead of generating a figure that slides with frozen legs.
//
// Rates per second: forward and sideways in m/s, turn in rad/s (features.h's per-frame controls
// times the model's fps). A file exported by flowstep-train from now on records the range of its
// training controls in its `training` JSON:
//   "control_range": {"forward_m_s": [lo, hi], "sideways_m_s": [lo, hi], "turn_rad_s": [lo, hi],
//                     "source": "training controls, 0.1 to 99.9 percentile"}
// A file without one (the shipped assets/models, written before) gets a range derived from what it
// carries: its control normalization, mean ± kDerivedSigmas standard deviations per axis. A file
// that records no training (training.train_steps, or steps in older files, absent or 0: random or development weights)
// is unbounded.
#pragma once
#include "flow/model/flow_model.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <string>

namespace flow {

constexpr float kDerivedSigmas = 4.0f;

struct ControlRange {
  Eigen::Vector3f low = Eigen::Vector3f::Constant(-1e30f), high = Eigen::Vector3f::Constant(1e30f);
  std::string source = "unbounded";
  bool contains(const Eigen::Vector3f& rates) const;
  Eigen::Vector3f clamp(const Eigen::Vector3f& rates) const;
};

// The model's recorded range, else the one derived from its normalization.
ControlRange control_range(const FlowModel& model);
// The two ranges' overlap (what both of two compared models were trained on).
ControlRange intersect(const ControlRange& a, const ControlRange& b);

// The JSON record above from per-frame controls (3 x N) at `fps`, 0.1 to 99.9 percentile per axis.
nlohmann::json control_range_json(const Eigen::MatrixXf& controls, float fps);

// "forward -6.8..6.8 m/s, sideways -0.68..0.68 m/s, turn -115..115 degrees/s (derived: ...)".
std::string describe(const ControlRange& range);

// Per-second rates <-> per-frame controls (features.h) at fps; turn in rad.
Eigen::Vector3f rates_of_controls(const Eigen::Vector3f& controls, float fps);
Eigen::Vector3f controls_of_rates(const Eigen::Vector3f& rates, float fps);

}  // namespace flow
