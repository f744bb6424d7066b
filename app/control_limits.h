// control_limits.h — the commands of `generate` held to what the model was trained on
// (flow/model/control_range.h): constant rates outside the range are refused, per-frame controls
// from a clip are clamped to it with a note on stderr.
#pragma once
#include "flow/model/flow_model.h"

#include <Eigen/Core>

#include <string>

namespace app {

// `rates`: forward m/s, sideways m/s, turn degrees/s, as --constant takes them. Throws flow::Error
// naming `option`, the model and its range when they lie outside it.
void refuse_rates_outside(const flow::FlowModel& model, const std::string& model_path, const Eigen::Vector3f& rates,
                          const std::string& option);

// Per-frame controls (3 x N) clamped in place; one stderr line naming `source`, how many frames
// and the range when any was. Returns the frames clamped.
int clamp_controls(const flow::FlowModel& model, Eigen::MatrixXf& controls, const std::string& source);

}  // namespace app
