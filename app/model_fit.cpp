// model_fit.cpp — see model_fit.h.
#include "app/model_fit.h"

#include "flow/motion/proportions.h"

#include <cstdio>

namespace app {

flow::Clip fit_to_model(flow::Clip clip, const flow::FlowModel& model, const std::string& clip_path) {
  const flow::ProportionCheck check = flow::compare_proportions(clip, model.bone_lengths);
  if (check.worst <= flow::kProportionTolerance) return clip;
  std::fprintf(stderr,
               "%s: %s, another skeleton: rescaled to the model's proportions, each bone along its own direction "
               "(its joints still sit elsewhere on the body than the model's data: expect lower scores and fills)\n",
               clip_path.c_str(), flow::describe(check).c_str());
  return flow::rescale_bones(clip, model.bone_lengths);
}

}  // namespace app
