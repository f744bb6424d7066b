// cmd_score.cpp — `flowstep score --model M --clip CLIP [--missing MARKERS]`: the model's
// log-likelihood of a clip under teacher forcing, as JSON on stdout:
//   {"mean", "per_frame": [null x T_h, ...], "first_scored_frame", "frames", "units", "model",
//    "variant", "clip"}
// per_frame[t] = log p(x_t | x_{t-T_h..t-1}, c_{t-T_h..t}); the first T_h frames are context (null).
// A model whose log-likelihood of any scored frame is not finite is refused (exit 1), not scored.
#include "app/commands.h"
#include "app/model_fit.h"
#include "flow/core/error.h"
#include "flow/exchange/clip_io.h"
#include "flow/model/generator.h"
#include "flow/model/model_file.h"
#include "flow/motion/features.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <memory>

namespace app {
namespace {

struct ScoreOptions {
  std::string model, clip, missing = "none";
  bool as_is = false;  // no rescaling to the model's proportions
};

void run_score(const ScoreOptions& o) {
  const flow::MarkerMask missing = flow::parse_markers(o.missing);
  const flow::FlowModel model = flow::load_model(o.model);
  flow::LoadOptions load;
  load.fps = model.fps;
  const flow::Clip loaded = flow::load_clip(o.clip, load);
  const flow::Features clip = flow::to_features(o.as_is ? loaded : fit_to_model(loaded, model, o.clip));
  if (clip.frames() <= model.history())
    throw flow::file_error(
        o.clip, 0,
        "has " + std::to_string(clip.frames()) + " frames; scoring needs more than " + std::to_string(model.history()));
  const Eigen::VectorXf scores = flow::score(model, {clip}, missing).front();
  // A model whose output is not finite has no score: a mean over the frames it could score, or a
  // null, would read as a result.
  for (int t = model.history(); t < scores.size(); ++t)
    if (!std::isfinite(scores[t]))
      throw flow::file_error(o.model, 0,
                             "its log-likelihood of frame " + std::to_string(t) + " of " + o.clip + " is " +
                                 flow::number_text(scores[t]) + ": the model's output is not finite (a broken model?)");

  nlohmann::json per_frame = nlohmann::json::array();
  double sum = 0;
  int scored = 0;
  for (int t = 0; t < scores.size(); ++t) {
    if (std::isnan(scores[t])) {
      per_frame.push_back(nullptr);
      continue;
    }
    per_frame.push_back(scores[t]);
    sum += scores[t];
    ++scored;
  }
  const nlohmann::json out = {{"mean", scored ? sum / scored : 0.0},
                              {"per_frame", per_frame},
                              {"first_scored_frame", model.history()},
                              {"frames", clip.frames()},
                              {"units", "nats per frame, standardized features"},
                              {"model", o.model},
                              {"variant", flow::variant_name(model.variant)},
                              {"clip", o.clip},
                              {"missing", flow::format_markers(missing)}};
  std::puts(out.dump(2).c_str());
}

}  // namespace

void add_score_command(CLI::App& root) {
  auto o = std::make_shared<ScoreOptions>();
  CLI::App* cmd = root.add_subcommand("score", "Per-frame log-likelihood of a clip under a model, as JSON on stdout");
  cmd->add_option("--model", o->model, "Model (.safetensors)")->required();
  cmd->add_option("--clip", o->clip, "Clip (.npz or .bvh)")->required();
  cmd->add_option("--missing", o->missing, "Markers missing from the history (as for generate)")->capture_default_str();
  cmd->add_flag("--as-is", o->as_is,
                "Score a clip of another build as it is (default: bones rescaled to the model's past "
                "a 15 % mismatch, with a note)");
  cmd->callback([o] { run_score(*o); });
}

}  // namespace app
