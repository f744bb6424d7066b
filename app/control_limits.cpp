// control_limits.cpp — see control_limits.h.
#include "app/control_limits.h"

#include "flow/core/error.h"
#include "flow/model/control_range.h"

#include <cstdio>

namespace app {

void refuse_rates_outside(const flow::FlowModel& model, const std::string& model_path, const Eigen::Vector3f& rates,
                          const std::string& option) {
  constexpr float kRadians = 0.017453292f;
  const flow::ControlRange range = flow::control_range(model);
  const Eigen::Vector3f per_second(rates[0], rates[1], rates[2] * kRadians);
  if (range.contains(per_second)) return;
  char asked[96];
  std::snprintf(asked, sizeof asked, "%g,%g,%g", rates[0], rates[1], rates[2]);
  throw flow::Error(option + " " + asked + ": beyond what " + model_path + " was trained on: " + flow::describe(range));
}

int clamp_controls(const flow::FlowModel& model, Eigen::MatrixXf& controls, const std::string& source) {
  const flow::ControlRange range = flow::control_range(model);
  int clamped = 0;
  for (Eigen::Index t = 0; t < controls.cols(); ++t) {
    const Eigen::Vector3f rates = flow::rates_of_controls(controls.col(t), model.fps);
    if (range.contains(rates)) continue;
    controls.block<3, 1>(0, t) = flow::controls_of_rates(range.clamp(rates), model.fps);  // fixed size: no wide packet
    ++clamped;
  }
  if (clamped > 0)
    std::fprintf(stderr, "%s: controls of %d of %lld frames held to the model's range: %s\n", source.c_str(), clamped,
                 static_cast<long long>(controls.cols()), flow::describe(range).c_str());
  return clamped;
}

}  // namespace app
