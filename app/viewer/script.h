// script.h — scripted viewer runs, so the viewer can be driven and tested without a human.
//
// A text file, one timed action per line; `#` starts a comment; times are seconds of viewer time
// (which advances exactly 1/60 s per frame in scripted runs, so a script is deterministic):
//     0    hold forward 1 5        # axis value seconds; axes: forward sideways turn run
//     0.5  missing left-arm        # MARKERS (flow/model/marker_set.h)
//     1    toggle LHand            # flip one marker
//     2    mode playback           # drive | playback | reconstruct
//     2    compare on              # on | off
//     2    camera orbit            # follow | orbit | free
//     3    pause on                # on | off
//     3    lockfeet off            # on | off: live foot locking of the driven models
//     3    rootmotion off          # on | off: the driven models' roots follow their planted feet
//     4    screenshot /tmp/a.png
//     4    record /tmp/a.mp4          # start a video (ffmpeg; a path ending in '/' records PNG frames)
//     5    record stop                # finish it
//     6    quit
//     7    author waypoint 3 0 1.2    # authoring: the rest of the line is an action of viewer_author.h
// Malformed lines throw flow::Error "file:line: problem".
#pragma once
#include "engine/input.h"

#include <optional>
#include <string>
#include <vector>

namespace app {

struct ScriptAction {
  enum Kind {
    Hold,
    Missing,
    Toggle,
    Mode,
    Compare,
    Camera,
    Pause,
    LockFeet,
    Screenshot,
    Record,
    Quit,
    Author,
    RootMotion
  };
  double time = 0.0;
  Kind kind = Quit;
  std::string argument;   // axis, preset / marker list, marker, mode, on/off, camera, path
  float value = 0.0f;     // Hold: the axis value
  double duration = 0.0;  // Hold: seconds
  int line = 0;
};

struct Script {
  std::vector<ScriptAction> actions;  // sorted by time (stable: same-time actions keep file order)
  std::size_t next = 0;               // first action not yet run
};

Script parse_script(const std::string& text, const std::string& path);
Script load_script(const std::string& path);

// The actions that became due at `now` (advances script.next).
std::vector<const ScriptAction*> due_actions(Script& script, double now);

// The axes held by the script at `now`, or nullopt when the script holds none (live input rules).
std::optional<engine::DriveAxes> scripted_axes(const Script& script, double now);

}  // namespace app
