// cmd_metrics.cpp — `flowstep metrics CLIP [--reference GT] [--vtol-step S] [--literal] ...`:
// the paper's footstep and bone-length analysis of one clip, as JSON on stdout:
//   {"footsteps": {"f_est", "vtol95", "mu", "sigma", "steps_per_second", "curve": [[vtol, count], ...]},
//    "skating": {"heels": {...}, "toes": {...}, "LHeel": {...}, ...}  each {"median_mps", "mean_mps",
//               "slide_cm", "contacts", "contact_frames"} (foot_contact.h),
//    "bones": {"rmse", "sigma", "per_bone": [{"name", "mean", "sigma", "rmse"}, ...]},
//    "clip": {"path", "frames", "fps", "seconds"},
//    "gaps": {"count", "longest_frames", "longest_s", "longest_marker", "frames_with_gaps", "per_marker": {...}}}
// A clip too short or too still for footsteps gets {"footsteps": {"error": "too short: ..."}}, and a
// foot with no contact {"error": "no contact ..."}, instead of numbers (never NaN).
// Without --reference the bone RMSE is against the clip's own mean bone lengths. "gaps" counts the
// runs of frames on which a marker of a mocap take was not seen (flow/exchange/gaps.h; all 0 for none).
#include "app/commands.h"
#include "app/option_range.h"
#include "flow/core/error.h"
#include "flow/exchange/clip_io.h"
#include "flow/exchange/gaps.h"
#include "flow/motion/foot_contact.h"
#include "flow/motion/metrics.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

namespace app {
namespace {

struct MetricsOptions {
  std::string input, reference;
  float fps = 0.0f;
  bool literal = false;
  flow::FootstepOptions footsteps;
};

double rounded(double v) { return std::round(v * 1e6) / 1e6; }  // 0.05, not 0.049999999999999996

nlohmann::json footsteps_json(const flow::FootstepStats& s) {
  nlohmann::json curve = nlohmann::json::array();
  for (const auto& p : s.curve) curve.push_back({rounded(p.vtol), p.count});
  return {{"f_est", s.f_est},
          {"vtol95", rounded(s.vtol95)},
          {"mu", s.mu},
          {"sigma", s.sigma},
          {"steps_per_second", s.steps_per_second()},
          {"curve", curve}};
}

nlohmann::json skate_json(const flow::SkateStats& s) {
  if (!s.valid()) return {{"error", "no contact: the foot is never within the clip's ground and slow"}};
  return {{"median_mps", s.median_mps},
          {"mean_mps", s.mean_mps},
          {"slide_cm", s.slide_cm},
          {"contacts", s.contacts},
          {"contact_frames", s.contact_frames}};
}

nlohmann::json skating_json(const flow::FootSkating& s) {
  nlohmann::json j = {{"heels", skate_json(s.heels)}, {"toes", skate_json(s.toes)}};
  for (size_t i = 0; i < flow::kFootMarkers.size(); ++i)
    j[std::string(flow::kMarkerNames[flow::kFootMarkers[i]])] = skate_json(s.per_foot[i]);
  return j;
}

nlohmann::json bones_json(const flow::BoneStats& s) {
  nlohmann::json per_bone = nlohmann::json::array();
  for (const auto& b : s.per_bone)
    per_bone.push_back({{"name", b.name}, {"mean", b.mean}, {"sigma", b.sigma}, {"rmse", b.rmse}});
  return {{"rmse", s.rmse}, {"sigma", s.sigma}, {"per_bone", per_bone}};
}

nlohmann::json gaps_json(const flow::Clip& clip) {
  const flow::GapStats g = flow::gap_stats(clip);
  nlohmann::json per_marker = nlohmann::json::object();
  for (int m = 0; m < flow::kMarkers; ++m)
    if (g.gaps_per_marker[m] > 0) per_marker[std::string(flow::kMarkerNames[m])] = g.gaps_per_marker[m];
  return {{"count", g.gaps},
          {"longest_frames", g.longest_frames},
          {"longest_s", rounded(g.longest_frames / clip.fps)},
          {"longest_marker", g.longest_marker >= 0 ? std::string(flow::kMarkerNames[g.longest_marker]) : ""},
          {"frames_with_gaps", g.frames_with_gaps},
          {"per_marker", per_marker}};
}

// The options that size the analysis: a median window of 1e7 s ran for minutes on a 9 s clip.
void check_metrics_options(const MetricsOptions& o) {
  check_fps_option("--fps", o.fps, true);
  check_range("--median-s", o.footsteps.median_s, 0, 5, "s");
  check_range("--min-step-s", o.footsteps.min_step_s, 0, 5, "s");
  check_range("--vtol-min", o.footsteps.vtol_min, 1e-4, 10, "m/s");
  check_range("--vtol-max", o.footsteps.vtol_max, o.footsteps.vtol_min, 10, "m/s");
  const double widest = o.footsteps.vtol_max - o.footsteps.vtol_min;
  check_range("--vtol-step", o.footsteps.vtol_step, std::max(widest / 10000, 1e-6), 10, "m/s (10,000 steps at most)");
}

void run_metrics(MetricsOptions o) {
  check_metrics_options(o);
  flow::LoadOptions load;
  load.fps = o.fps;
  const flow::Clip clip = flow::load_clip(o.input, load);
  if (o.literal) {
    o.footsteps.median_s = 0;
    o.footsteps.min_step_s = 0;
  }
  const std::string problem = flow::footstep_problem(clip);
  const nlohmann::json steps =
      problem.empty() ? footsteps_json(flow::footstep_stats(clip, o.footsteps)) : nlohmann::json{{"error", problem}};
  Eigen::VectorXf reference;
  if (!o.reference.empty()) reference = flow::mean_bone_lengths(flow::load_clip(o.reference, load));
  const flow::BoneStats bones = flow::bone_stats(clip, reference);

  const nlohmann::json out = {
      {"footsteps", steps},
      {"skating", skating_json(flow::foot_skating(clip))},
      {"bones", bones_json(bones)},
      {"clip",
       {{"path", o.input}, {"frames", clip.frames()}, {"fps", clip.fps}, {"seconds", clip.frames() / clip.fps}}},
      {"gaps", gaps_json(clip)}};
  std::puts(out.dump(2).c_str());
}

}  // namespace

void add_metrics_command(CLI::App& root) {
  auto o = std::make_shared<MetricsOptions>();
  CLI::App* cmd = root.add_subcommand("metrics", "Footstep and bone-length analysis of a clip, as JSON on stdout");
  cmd->add_option("clip", o->input, "Clip to analyse (.npz, .csv or .bvh)")->required();
  cmd->add_option("--reference", o->reference, "Ground-truth clip: bone RMSE against its mean bone lengths");
  cmd->add_option("--fps", o->fps, "Resample to this rate first (0 keeps the file's rate)")->capture_default_str();
  cmd->add_option("--vtol-min", o->footsteps.vtol_min, "Smallest heel-speed tolerance, m/s")->capture_default_str();
  cmd->add_option("--vtol-max", o->footsteps.vtol_max, "Largest tolerance, m/s")->capture_default_str();
  cmd->add_option("--vtol-step", o->footsteps.vtol_step, "Tolerance sweep step, m/s")->capture_default_str();
  cmd->add_option("--median-s", o->footsteps.median_s, "Median filter on the contact signal, seconds (0 = off)")
      ->capture_default_str();
  cmd->add_option("--min-step-s", o->footsteps.min_step_s, "Shortest footstep, seconds (0 = any run)")
      ->capture_default_str();
  cmd->add_flag("--literal", o->literal, "The paper's literal definition: no median filter, no minimum duration");
  cmd->callback([o] { run_metrics(*o); });
}

}  // namespace app
