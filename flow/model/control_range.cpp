// control_range.cpp — see control_range.h.
#include "flow/model/control_range.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace flow {
namespace {

constexpr const char* kAxes[3] = {"forward_m_s", "sideways_m_s", "turn_rad_s"};

bool read_recorded(const std::string& training, ControlRange& range) {
  const nlohmann::json t = nlohmann::json::parse(training, nullptr, false);
  if (!t.is_object() || !t.contains("control_range") || !t["control_range"].is_object()) return false;
  const nlohmann::json& r = t["control_range"];
  for (int i = 0; i < 3; ++i) {
    if (!r.contains(kAxes[i]) || !r[kAxes[i]].is_array() || r[kAxes[i]].size() != 2) return false;
    const nlohmann::json& pair = r[kAxes[i]];
    if (!pair[0].is_number() || !pair[1].is_number()) return false;
    range.low[i] = pair[0].get<float>();
    range.high[i] = pair[1].get<float>();
    if (!(range.low[i] <= range.high[i])) return false;
  }
  range.source = r.value("source", std::string("recorded in the model file"));
  return true;
}

}  // namespace

bool ControlRange::contains(const Eigen::Vector3f& rates) const {
  return (rates.array() >= low.array()).all() && (rates.array() <= high.array()).all();
}

Eigen::Vector3f ControlRange::clamp(const Eigen::Vector3f& rates) const { return rates.cwiseMax(low).cwiseMin(high); }

Eigen::Vector3f rates_of_controls(const Eigen::Vector3f& controls, float fps) { return controls * fps; }
Eigen::Vector3f controls_of_rates(const Eigen::Vector3f& rates, float fps) { return rates / fps; }

ControlRange control_range(const FlowModel& model) {
  ControlRange range;
  if (read_recorded(model.training, range)) return range;
  const nlohmann::json t = nlohmann::json::parse(model.training, nullptr, false);
  bool trained = false;  // "train_steps"; files written before the rename say "steps"
  for (const char* key : {"train_steps", "steps"})
    trained = trained || (t.is_object() && t.contains(key) && t[key].is_number() && t[key].get<double>() > 0);
  if (!trained) return range;  // random or development weights: trained on nothing, held to nothing
  const Normalization& n = model.norm;
  if (n.control_mean.size() != 3 || n.control_std.size() != 3) return range;
  for (int i = 0; i < 3; ++i) {
    range.low[i] = (n.control_mean[i] - kDerivedSigmas * n.control_std[i]) * model.fps;
    range.high[i] = (n.control_mean[i] + kDerivedSigmas * n.control_std[i]) * model.fps;
  }
  char text[96];
  std::snprintf(text, sizeof text, "derived from the file's control normalization, mean +- %g sd", kDerivedSigmas);
  range.source = text;
  return range;
}

ControlRange intersect(const ControlRange& a, const ControlRange& b) {
  ControlRange r;
  r.low = a.low.cwiseMax(b.low);
  r.high = a.high.cwiseMin(b.high);
  r.high = r.high.cwiseMax(r.low);  // disjoint ranges meet at a point rather than invert
  r.source = a.source == b.source ? a.source : a.source + "; " + b.source;
  return r;
}

nlohmann::json control_range_json(const Eigen::MatrixXf& controls, float fps) {
  nlohmann::json r = nlohmann::json::object();
  for (int i = 0; i < 3; ++i) {
    std::vector<float> v;
    v.reserve(size_t(controls.cols()));
    for (Eigen::Index t = 0; t < controls.cols(); ++t)
      if (std::isfinite(controls(i, t))) v.push_back(controls(i, t) * fps);
    if (v.empty()) return nlohmann::json();
    auto at = [&v](double q) {
      const size_t k = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
      std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
      return v[k];
    };
    const float lo = at(0.001), hi = at(0.999);
    r[kAxes[i]] = {std::round(lo * 1e4f) / 1e4f, std::round(hi * 1e4f) / 1e4f};
  }
  r["source"] = "training controls, 0.1 to 99.9 percentile";
  return r;
}

std::string describe(const ControlRange& range) {
  char text[256];
  constexpr float kDegrees = 57.29578f;
  std::snprintf(text, sizeof text, "forward %.2f..%.2f m/s, sideways %.2f..%.2f m/s, turn %.0f..%.0f degrees/s (%s)",
                range.low[0], range.high[0], range.low[1], range.high[1], range.low[2] * kDegrees,
                range.high[2] * kDegrees, range.source.c_str());
  return text;
}

}  // namespace flow
