// take_edit.cpp — regenerate, splice, trim and delete (see take_edit.h).
#include "flow/model/take_edit.h"

#include "flow/core/error.h"
#include "flow/motion/features.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace flow {
namespace {

std::string seconds_text(int frames, float fps) { return number_text(double(frames) / fps) + " s"; }

Features features_of(const Clip& clip, const std::string& where) {
  if (clip.has_gaps()) throw Error(where + ": the take has gaps (unseen markers): reconstruct it first");
  try {
    return to_features(clip);
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
}

void check_rate(const FlowModel& model, const Clip& clip, const std::string& where) {
  if (std::abs(clip.fps - model.fps) > 1e-3f * model.fps)
    throw Error(where + ": the take is at " + number_text(clip.fps) + " fps and the model at " +
                number_text(model.fps) + " fps (resample it: flowstep import TAKE --fps " + number_text(model.fps) +
                " -o OUT.npz)");
}

// The history request of the frames before `begin`: T_h of them at least, up to kWarmUpSeconds more
// (teacher-forced, span_fill.h) where the take has them.
constexpr float kWarmUpSeconds = 2.0f;
SpanFillRequest history_before(const FlowModel& model, const Features& f, int begin) {
  const int frames = std::min(begin, model.history() + int(std::lround(kWarmUpSeconds * f.fps)));
  SpanFillRequest r;
  r.history_poses = f.poses.middleCols(begin - frames, frames);
  r.history_controls = f.controls.middleCols(begin - frames, frames);
  r.history_start = integrate_controls(f.start, f.controls.leftCols(begin - frames + 1)).back();
  return r;
}

// The markers moved rigidly on the floor (turned about y, shifted) so that the root `from` lands on
// `to`: each point into the body frame of `from`, then out of the body frame of `to`.
Eigen::MatrixXf moved_rigidly(const Eigen::MatrixXf& markers, const RootState& from, const RootState& to) {
  Eigen::MatrixXf out(markers.rows(), markers.cols());
  for (Eigen::Index t = 0; t < markers.cols(); ++t)
    for (int m = 0; m < kMarkers; ++m) {
      const Eigen::Vector3d p = markers.block<3, 1>(3 * m, t).cast<double>();
      out.block<3, 1>(3 * m, t) = world_from_body(to, body_from_world(from, p)).cast<float>();
    }
  return out;
}

}  // namespace

Eigen::MatrixXf take_controls(const Clip& clip) {
  if (clip.controls.rows() == kControlDim && clip.controls.cols() == clip.frames()) return clip.controls;
  return to_features(clip).controls;
}

FrameSpan span_frames(const Clip& clip, double a_s, double b_s, const std::string& where) {
  const double duration = clip.frames() / double(clip.fps), half = 0.5 / clip.fps;
  if (!std::isfinite(a_s) || !std::isfinite(b_s)) throw Error(where + ": the span is not finite");
  if (!(a_s < b_s))
    throw Error(where + ": the span " + number_text(a_s) + ":" + number_text(b_s) + " s is empty or reversed");
  if (a_s < -half || b_s > duration + half)
    throw Error(where + ": the span " + number_text(a_s) + ":" + number_text(b_s) +
                " s is outside the take (0:" + number_text(duration) + " s, " + std::to_string(clip.frames()) +
                " frames at " + number_text(clip.fps) + " fps)");
  FrameSpan span{int(std::lround(std::max(a_s, 0.0) * clip.fps)), int(std::lround(std::min(b_s, duration) * clip.fps))};
  span.end = std::min(span.end, clip.frames());
  if (span.end <= span.begin)
    throw Error(where + ": the span " + number_text(a_s) + ":" + number_text(b_s) + " s holds no whole frame");
  return span;
}

void parse_span(const std::string& text, const std::string& option, double& a_s, double& b_s) {
  const size_t colon = text.find(':');
  const auto number = [&](const std::string& part, double& out) {
    char* end = nullptr;
    errno = 0;
    out = std::strtod(part.c_str(), &end);
    return !part.empty() && end == part.c_str() + part.size() && errno == 0 && std::isfinite(out);
  };
  if (colon == std::string::npos || !number(text.substr(0, colon), a_s) || !number(text.substr(colon + 1), b_s))
    throw Error(option + ": expected A:B in seconds (e.g. 2.5:4), got " + quote_input(text));
}

Clip regenerate_span(const FlowModel& model, const Clip& take, FrameSpan span, const SpanFillOptions& options,
                     const std::string& where, EditInfo* info, const ControlEdit& edit) {
  if (!(edit.speed_scale >= 0.25f && edit.speed_scale <= 4.0f) || !(std::abs(edit.turn_dps) <= 180.0f))
    throw Error(where + ": a speed scale in [0.25, 4] and a turn in [-180, 180] degrees/s");
  check_rate(model, take, where);
  const int history = model.history(), frames = take.frames();
  if (span.begin < history)
    throw Error(where + ": the span starts at " + seconds_text(span.begin, take.fps) + "; it must start at least " +
                seconds_text(history, take.fps) + " in (the " + std::to_string(history) +
                " frames before it are the model's history)");
  const Features f = features_of(take, where);
  SpanFillRequest r = history_before(model, f, span.begin);
  r.controls = f.controls.middleCols(span.begin, span.end - span.begin);
  const int n = span.end - span.begin;
  if (edit.changes()) {
    const int ease = std::max(1, std::min(int(std::lround(kControlEaseSeconds * take.fps)), n / 2));
    for (int t = 0; t < n; ++t) {
      const float u = std::min({1.0f, float(t + 1) / float(ease), float(n - t) / float(ease)});
      const float w = u * u * (3 - 2 * u);
      r.controls(0, t) *= 1 + w * (edit.speed_scale - 1);
      r.controls(1, t) *= 1 + w * (edit.speed_scale - 1);
      r.controls(2, t) += w * float(edit.turn_dps * M_PI / 180.0) / take.fps;
    }
  }
  if (span.end < frames) {
    r.has_target = true;
    r.target_pose = f.poses.col(span.end);
    r.target_control = f.controls.col(span.end);
  }
  const SpanFill fill = fill_span(model, r, options);
  Clip out = take;
  out.controls = take_controls(take);
  out.markers.middleCols(span.begin, span.end - span.begin) = fill.world;
  out.controls.middleCols(span.begin, span.end - span.begin) = r.controls;
  if (edit.changes() && span.end < frames) {  // the rest continues from where the new span ends
    const RootState was = integrate_controls(f.start, f.controls.leftCols(span.end + 1)).back();
    out.markers.rightCols(frames - span.end) =
        moved_rigidly(take.markers.rightCols(frames - span.end), was, fill.after);
  }
  if (info) {
    info->fill = fill;
    info->generated = span;
  }
  return out;
}

Clip splice_takes(const FlowModel& model, const Clip& a, const Clip& b, int transition_frames,
                  const SpanFillOptions& options, const std::string& where_a, const std::string& where_b,
                  EditInfo* info) {
  if (std::abs(a.fps - b.fps) > 1e-3f * a.fps)
    throw Error(where_a + " is at " + number_text(a.fps) + " fps and " + where_b + " at " + number_text(b.fps) +
                " fps: a splice joins takes of one frame rate (resample one: flowstep import TAKE --fps N -o OUT.npz)");
  check_rate(model, a, where_a);
  const int history = model.history();
  if (a.frames() < history)
    throw Error(where_a + ": " + std::to_string(a.frames()) + " frames; a splice continues from its last " +
                std::to_string(history) + " (the model's history)");
  if (b.frames() < 2) throw Error(where_b + ": a take of at least 2 frames is needed");
  if (transition_frames < 1 || transition_frames > 60 * int(a.fps))
    throw Error("--transition must be between one frame and 60 s");
  const Features fa = features_of(a, where_a), fb = features_of(b, where_b);
  SpanFillRequest r = history_before(model, fa, a.frames());
  // The controls ease from a's last to b's first (a smoothstep), so the transition changes speed and
  // turn the way a walker would, not in a step.
  const Eigen::Vector3f from = fa.controls.col(a.frames() - 1), to = fb.controls.col(0);
  r.controls.resize(kControlDim, transition_frames);
  for (int t = 0; t < transition_frames; ++t) {
    const float u = float(t + 1) / float(transition_frames + 1), w = u * u * (3 - 2 * u);
    for (int k = 0; k < kControlDim; ++k) r.controls(k, t) = (1 - w) * from[k] + w * to[k];
  }
  r.has_target = true;
  r.target_pose = fb.poses.col(0);
  r.target_control = to;
  const SpanFill fill = fill_span(model, r, options);

  Clip out;
  out.fps = a.fps;
  const int n = a.frames() + transition_frames + b.frames();
  out.markers.resize(kPoseDim, n);
  out.controls.resize(kControlDim, n);
  out.markers.leftCols(a.frames()) = a.markers;
  out.controls.leftCols(a.frames()) = take_controls(a);
  out.markers.middleCols(a.frames(), transition_frames) = fill.world;
  out.controls.middleCols(a.frames(), transition_frames) = r.controls;
  out.markers.rightCols(b.frames()) = moved_rigidly(b.markers, fb.start, fill.after);
  out.controls.rightCols(b.frames()) = take_controls(b);
  if (info) {
    info->fill = fill;
    info->generated = {a.frames(), a.frames() + transition_frames};
  }
  return out;
}

Clip trim_take(const Clip& take, FrameSpan span) {
  if (span.begin < 0 || span.end > take.frames() || span.end <= span.begin)
    throw Error("trim: frames [" + std::to_string(span.begin) + ", " + std::to_string(span.end) +
                ") are not a span of a take of " + std::to_string(take.frames()) + " frames");
  Clip out = clip_span(take, span.begin, span.end);
  if (out.controls.cols() != out.frames())
    out.controls = take_controls(take).middleCols(span.begin, span.end - span.begin);
  return out;
}

Clip delete_span(const FlowModel& model, const Clip& take, FrameSpan span, const SpanFillOptions& options,
                 const std::string& where, EditInfo* info) {
  if (span.begin == 0 && span.end == take.frames()) throw Error(where + ": deleting every frame leaves no take");
  if (span.begin == 0) return trim_take(take, {span.end, take.frames()});
  if (span.end == take.frames()) return trim_take(take, {0, span.begin});
  const int transition = std::clamp(span.end - span.begin, 1, int(std::lround(take.fps)));
  return splice_takes(model, trim_take(take, {0, span.begin}), trim_take(take, {span.end, take.frames()}), transition,
                      options, where + " (before the span)", where + " (after the span)", info);
}

}  // namespace flow
