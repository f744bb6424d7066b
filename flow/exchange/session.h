// session.h — an authoring session: its takes, paths, the selection and the edit history, as JSON.
//
// The session file lies beside its takes (each take an NPZ, take.h), which it names relative to its
// own folder, so a session folder moves as a whole. Every edit adds a take and never replaces one:
// undo and redo move along the history of takes the edits made (redo is dropped by a new edit), so
// every take stays on disk and in the list. The models are recorded by file and fingerprint
// (file_hash.h); a session whose model file changed since it was saved says so (model_changes)
// instead of generating from another model unnoticed.
//   {"format": "flowstep-session", "version": 1,
//    "takes": [{"file": "take-0.npz", "name": "walk", "model": "...", "model_hash": "fnv1a64:...",
//               "parent": -1, "edit": "generate --path"}, ...],
//    "paths": [{"waypoints": [...]}, ...], "selected_take": 1, "selection_s": [2.0, 3.5],
//    "history": [0, 1], "history_position": 1}
// Loading checks everything (a take file that is missing, an index out of range, a path that is not
// valid) and throws flow::Error "<session file>: <problem>" on one line. Saving is atomic.
//
// Contents:  the session · takes and history · JSON and files · models
#pragma once
#include "flow/motion/path.h"

#include <string>
#include <vector>

namespace flow {

// ---------------------------------------------------------------- the session
struct SessionTake {
  std::string file;        // the NPZ, relative to the session's folder
  std::string name;        // shown in the take list
  std::string model;       // the model file that made it ("" for data), as given
  std::string model_hash;  // its fingerprint when the take was made
  int parent = -1;         // the take it was edited from (-1: none)
  std::string edit;        // what made it: "generate --path", "regenerate", "trim", ...
};

struct Session {
  std::vector<SessionTake> takes;
  std::vector<Path> paths;
  int selected_take = -1;
  double selection_begin_s = 0, selection_end_s = 0;  // the selected span (empty when equal)
  std::vector<int> history;  // takes in the order the edits made them; undo walks back along it
  int history_position = -1;
};

// ---------------------------------------------------------------- takes and history
// Adds a take made by an edit (or a new recording), selects it and makes it the newest in the
// history (dropping what undo had stepped back over). Returns its index.
int add_take(Session& session, const SessionTake& take);
bool can_undo(const Session& session);
bool can_redo(const Session& session);
void undo(Session& session);  // selects the take before in the history; nothing when there is none
void redo(Session& session);

// ---------------------------------------------------------------- JSON and files
std::string session_to_json(const Session& session);
Session parse_session(const std::string& json_text, const std::string& where);  // checked, see above
// Also checks that every take's file exists beside the session.
Session load_session(const std::string& file);
void save_session(const std::string& file, const Session& session);
// The folder takes are named relative to.
std::string session_folder(const std::string& session_file);

// ---------------------------------------------------------------- models
// One line per take whose model file is missing or no longer has the recorded fingerprint; a model
// named by a relative path is looked for as given (the working directory), then beside the session.
std::vector<std::string> model_changes(const Session& session, const std::string& session_file);

}  // namespace flow
