#include "app/viewer/script.h"

#include "app/viewer/viewer_author.h"

#include "flow/core/error.h"
#include "flow/io/atomic_write.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace app {
namespace {

const char* kKinds[] = {"hold",     "missing",    "toggle", "mode", "compare", "camera",    "pause",
                        "lockfeet", "screenshot", "record", "quit", "author",  "rootmotion"};

bool needs_argument(ScriptAction::Kind kind) { return kind != ScriptAction::Quit; }

void check_choice(const std::string& value, std::initializer_list<const char*> choices, const std::string& path,
                  int line, const char* what) {
  for (const char* c : choices)
    if (value == c) return;
  std::string list;
  for (const char* c : choices) list += std::string(list.empty() ? "" : ", ") + c;
  throw flow::file_error(path, line,
                         std::string("unknown ") + what + " " + flow::quote_input(value) + " (expected " + list + ")");
}

}  // namespace

Script parse_script(const std::string& text, const std::string& path) {
  Script script;
  std::istringstream lines(text);
  std::string raw;
  for (int line = 1; std::getline(lines, raw); ++line) {
    raw = raw.substr(0, raw.find('#'));
    std::istringstream words(raw);
    std::string time_text, kind_text;
    if (!(words >> time_text)) continue;  // blank or comment
    ScriptAction a;
    a.line = line;
    try {
      std::size_t used = 0;
      a.time = std::stod(time_text, &used);
      // stod reads "nan" and "inf": a NaN time sorts anywhere and is never due, so every action after
      // it, quit included, would never run.
      if (used != time_text.size() || !std::isfinite(a.time) || a.time < 0.0) throw std::invalid_argument("");
    } catch (const std::exception&) {
      throw flow::file_error(path, line,
                             "expected a finite time in seconds, at least 0, got " + flow::quote_input(time_text));
    }
    if (!(words >> kind_text)) throw flow::file_error(path, line, "expected an action after the time");
    const auto* found = std::find(std::begin(kKinds), std::end(kKinds), kind_text);
    if (found == std::end(kKinds)) throw flow::file_error(path, line, "unknown action " + flow::quote_input(kind_text));
    a.kind = static_cast<ScriptAction::Kind>(found - std::begin(kKinds));
    if (needs_argument(a.kind) && !(words >> a.argument))
      throw flow::file_error(path, line, "'" + kind_text + "' needs an argument");
    switch (a.kind) {
      case ScriptAction::Hold:
        check_choice(a.argument, {"forward", "sideways", "turn", "run"}, path, line, "axis");
        if (!(words >> a.value >> a.duration) || !std::isfinite(a.duration) || !(a.duration >= 0.0) ||
            !(a.value >= -1.0f && a.value <= 1.0f))
          throw flow::file_error(path, line, "hold needs a value in [-1, 1] and a duration in seconds");
        break;
      case ScriptAction::Mode:
        check_choice(a.argument, {"drive", "playback", "reconstruct"}, path, line, "mode");
        break;
      case ScriptAction::Compare:
      case ScriptAction::Pause:
      case ScriptAction::LockFeet:
      case ScriptAction::RootMotion:
        check_choice(a.argument, {"on", "off"}, path, line, "switch");
        break;
      case ScriptAction::Camera:
        check_choice(a.argument, {"follow", "orbit", "free"}, path, line, "camera");
        break;
      case ScriptAction::Author: {  // the rest of the line is the action
        std::string rest;
        std::getline(words, rest);
        a.argument += rest;
        check_author_action(a.argument, path + ":" + std::to_string(line));
        break;
      }
      default:
        break;
    }
    std::string extra;
    if (words >> extra)
      throw flow::file_error(path, line, "unexpected " + flow::quote_input(extra) + " at the end of the line");
    script.actions.push_back(a);
  }
  std::stable_sort(script.actions.begin(), script.actions.end(),
                   [](const ScriptAction& x, const ScriptAction& y) { return x.time < y.time; });
  return script;
}

Script load_script(const std::string& path) { return parse_script(flow::read_file(path), path); }

std::vector<const ScriptAction*> due_actions(Script& script, double now) {
  std::vector<const ScriptAction*> due;
  while (script.next < script.actions.size() && script.actions[script.next].time <= now + 1e-9)
    due.push_back(&script.actions[script.next++]);
  return due;
}

std::optional<engine::DriveAxes> scripted_axes(const Script& script, double now) {
  std::optional<engine::DriveAxes> axes;
  for (const ScriptAction& a : script.actions) {
    if (a.kind != ScriptAction::Hold || a.time > now + 1e-9 || now >= a.time + a.duration) continue;
    if (!axes) axes.emplace();
    float& axis = a.argument == "forward"    ? axes->forward
                  : a.argument == "sideways" ? axes->sideways
                  : a.argument == "turn"     ? axes->turn
                                             : axes->run;
    axis = a.value;
  }
  return axes;
}

}  // namespace app
