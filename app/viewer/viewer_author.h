// viewer_author.h — authoring in the viewer: a path drawn on the floor, takes walked along it, a
// take list with an edit history, spans regenerated / trimmed / deleted / spliced, sessions.
//
// The takes are flow::Take clips in memory, one per entry of the session's take list
// (flow/exchange/session.h); every edit makes a new take (flow/model/take_edit.h) and selects it, undo
// and redo move along the session's history, nothing is ever replaced. The selected take plays in
// Playback mode, the timeline shows it with its contacts, controls and the selected span. Saving
// writes the takes not yet saved beside the session file (take-N.npz), then the session JSON, each
// atomically; loading reads them back and says which takes' models changed since.
// Script lines "author ..." (script.h) run the same actions, so tests and screenshots run headless:
//   author waypoint X Z SPEED [STOP]   append a waypoint (metres, m/s, s)
//   author click PX PY                 a click on the floor under a pixel of the first view
//   author clear                       empty the path
//   author walk                        slot 0's model walks the path: a new take
//   author select A B                  the span A..B seconds of the selected take
//   author regenerate SEED [SPEED TURN] | trim | delete | splice TAKE SECONDS
//   author take N | undo | redo | save FILE | load FILE | panel open|close
#pragma once
#include "engine/input.h"
#include "engine/viewport.h"
#include "flow/exchange/session.h"
#include "flow/exchange/take.h"
#include "flow/motion/path.h"

#include <optional>
#include <string>
#include <vector>

namespace app {

struct ViewerState;

struct AuthorState {
  flow::Path path;  // the path being drawn
  int selected_waypoint = -1;
  flow::Session session;             // the take list, history and selection
  std::vector<flow::Take> takes;     // parallel to session.takes
  std::vector<bool> saved;           // the take's file is written beside session_file
  std::string session_file;          // "" until saved or loaded
  std::vector<std::string> notices;  // what loading found (a model that changed)
  float transition_s = 1.0f;         // of a splice
  int splice_with = 0;               // the take spliced after the selected one
  int edit_seed = 1;
  float speed_scale = 1.0f, turn_dps = 0.0f;  // a regenerated span's controls changed (take_edit.h)
  bool placing = false;                       // the mouse edits the path on the floor (see author_mouse)
  int dragging = -1;                          // the waypoint being dragged
  std::optional<bool> panel_request;          // open (true) or collapse the Author window on the next frame
  engine::Viewport view;  // the first 3D view, as last drawn (where the mouse and "author click" land)
};

// Throws flow::Error naming `where` for a malformed "author ..." line (checked when a script loads).
void check_author_action(const std::string& text, const std::string& where);
// Runs one; an action that cannot be done (no model, no take, a bad span) throws flow::Error.
void run_author_action(ViewerState& state, const std::string& text, const std::string& where);

// The actions the panel and the script share; each throws flow::Error with the reason.
void author_walk_path(ViewerState& state);
void author_select_take(ViewerState& state, int take);  // and show it in Playback
void author_regenerate(ViewerState& state);
void author_trim(ViewerState& state);
void author_delete(ViewerState& state);
void author_splice(ViewerState& state, int second, float transition_s);
void author_undo(ViewerState& state);
void author_redo(ViewerState& state);
void author_save_session(ViewerState& state, const std::string& file);
void author_load_session(ViewerState& state, const std::string& file);

// With `placing` on, the mouse over the first 3D view edits the path on the floor: a click places a
// waypoint (at the last one's speed), a press on a waypoint drags it, a right click deletes it. Returns
// true when it took the mouse (the camera then does not orbit).
bool author_mouse(ViewerState& state, const std::vector<engine::Viewport>& views, const engine::MouseInput& mouse);

// The selected take, or null.
const flow::Take* selected_take(const ViewerState& state);

}  // namespace app
