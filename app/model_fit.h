// model_fit.h — a clip of another build fed to a model: measured against the model's bone lengths
// (flow/motion/proportions.h) and, past kProportionTolerance, rescaled to the model's proportions
// with a note on stderr, rather than scored or filled as a skeleton the model never saw.
#pragma once
#include "flow/model/flow_model.h"
#include "flow/motion/clip.h"

#include <string>

namespace app {

flow::Clip fit_to_model(flow::Clip clip, const flow::FlowModel& model, const std::string& clip_path);

}  // namespace app
