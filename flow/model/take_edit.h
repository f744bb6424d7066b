// take_edit.h — the edits of a take: regenerate a span, splice two takes, trim, delete a span.
//
// Every edit makes a new clip and leaves its inputs alone. Frames an edit keeps are copied bit for bit
// (markers and controls); generated frames come from fill_span (span_fill.h), which starts from the
// frames before them and eases into the frame after them.
//   regenerate  frames [begin, end) generated again under the take's own controls (the root motion it
//               had, so the frames after the span stay where they were), from the T_h frames before
//               the span; the span must start at least T_h frames in.
//   splice      a's frames, a generated transition (controls eased from a's last to b's first), then
//               b's frames moved rigidly on the floor (turned about y and shifted) to continue from it.
//   trim        frames [begin, end) kept, the rest dropped.
//   delete      frames [begin, end) removed: the frames before, a transition of the deleted span's own
//               length at most 1 s, and the frames after moved rigidly to continue (a splice).
// Spans are given in seconds by the user (span_frames) and are frames [begin, end) here.
#pragma once
#include "flow/model/flow_model.h"
#include "flow/model/span_fill.h"
#include "flow/motion/clip.h"

#include <string>

namespace flow {

struct FrameSpan {
  int begin = 0, end = 0;  // [begin, end)
};

// Seconds [a, b] of a clip at its rate as frames [round(a fps), round(b fps)); throws flow::Error
// naming `where` for a span that is empty, reversed, not finite or outside the clip's duration.
FrameSpan span_frames(const Clip& clip, double a_s, double b_s, const std::string& where);
// "A:B" (seconds) parsed; throws flow::Error naming `option`.
void parse_span(const std::string& text, const std::string& option, double& a_s, double& b_s);

struct EditInfo {
  SpanFill fill;        // the generated frames' record (candidate, arrival error); empty for trim
  FrameSpan generated;  // the generated frames in the output clip ([0, 0) for trim)
};

// A change of a span's controls before it is regenerated: its speed scaled and a turn added, eased in
// and out over kControlEaseSeconds at the span's ends (within half the span) so the command never steps.
struct ControlEdit {
  float speed_scale = 1.0f;  // forward and sideways, x this
  float turn_dps = 0.0f;     // degrees per second added to the turn
  bool changes() const { return speed_scale != 1.0f || turn_dps != 0.0f; }
};
constexpr float kControlEaseSeconds = 0.5f;

// Throws flow::Error (naming `where`) for a take at another frame rate than the model, too short, or
// a span that starts before the model's history. With a ControlEdit that changes the controls the
// span ends elsewhere, so the frames after it are moved rigidly on the floor to continue from it (the
// frames before stay identical).
Clip regenerate_span(const FlowModel& model, const Clip& take, FrameSpan span, const SpanFillOptions& options,
                     const std::string& where, EditInfo* info = nullptr, const ControlEdit& edit = {});
Clip splice_takes(const FlowModel& model, const Clip& a, const Clip& b, int transition_frames,
                  const SpanFillOptions& options, const std::string& where_a, const std::string& where_b,
                  EditInfo* info = nullptr);
Clip trim_take(const Clip& take, FrameSpan span);
Clip delete_span(const FlowModel& model, const Clip& take, FrameSpan span, const SpanFillOptions& options,
                 const std::string& where, EditInfo* info = nullptr);

// The clip's controls as stored, or computed from its markers (features.h) when it has none.
Eigen::MatrixXf take_controls(const Clip& clip);

}  // namespace flow
