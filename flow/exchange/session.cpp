// session.cpp — authoring sessions (see session.h).
#include "flow/exchange/session.h"

#include "flow/core/error.h"
#include "flow/io/atomic_write.h"
#include "flow/io/file_hash.h"

#include <nlohmann/json.hpp>

#include <filesystem>

namespace flow {
namespace {

namespace fs = std::filesystem;

std::string text_field(const nlohmann::json& object, const char* key, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end()) return "";
  if (!it->is_string()) throw Error(where + ": \"" + key + "\" must be a string");
  return it->get<std::string>();
}

int index_field(const nlohmann::json& object, const char* key, int low, int high, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end()) return low;
  if (!it->is_number_integer()) throw Error(where + ": \"" + key + "\" must be an integer");
  const int64_t v = it->get<int64_t>();
  if (v < low || v >= high)
    throw Error(where + ": \"" + key + "\" is " + std::to_string(v) + ", outside [" + std::to_string(low) + ", " +
                std::to_string(high) + ")");
  return int(v);
}

// A take file may not leave the session's folder: a session names only its own takes.
void check_take_file(const std::string& file, const std::string& where) {
  const fs::path p(file);
  if (file.empty() || p.is_absolute()) throw Error(where + ": \"file\" must be a path relative to the session");
  for (const auto& part : p)
    if (part == "..") throw Error(where + ": \"file\" " + quote_input(file) + " leaves the session's folder");
}

}  // namespace

// ---------------------------------------------------------------- takes and history
int add_take(Session& s, const SessionTake& take) {
  s.takes.push_back(take);
  const int index = int(s.takes.size()) - 1;
  s.history.resize(size_t(s.history_position + 1));
  s.history.push_back(index);
  s.history_position = int(s.history.size()) - 1;
  s.selected_take = index;
  return index;
}

bool can_undo(const Session& s) { return s.history_position > 0; }
bool can_redo(const Session& s) { return s.history_position + 1 < int(s.history.size()); }

void undo(Session& s) {
  if (!can_undo(s)) return;
  s.selected_take = s.history[size_t(--s.history_position)];
}

void redo(Session& s) {
  if (!can_redo(s)) return;
  s.selected_take = s.history[size_t(++s.history_position)];
}

// ---------------------------------------------------------------- JSON and files
std::string session_to_json(const Session& s) {
  nlohmann::json takes = nlohmann::json::array(), paths = nlohmann::json::array();
  for (const SessionTake& t : s.takes)
    takes.push_back({{"file", t.file},
                     {"name", t.name},
                     {"model", t.model},
                     {"model_hash", t.model_hash},
                     {"parent", t.parent},
                     {"edit", t.edit}});
  for (const Path& p : s.paths) paths.push_back(nlohmann::json::parse(path_to_json(p)));
  const nlohmann::json json = {{"format", "flowstep-session"},
                               {"version", 1},
                               {"takes", takes},
                               {"paths", paths},
                               {"selected_take", s.selected_take},
                               {"selection_s", {s.selection_begin_s, s.selection_end_s}},
                               {"history", s.history},
                               {"history_position", s.history_position}};
  return json.dump(2) + "\n";
}

Session parse_session(const std::string& text, const std::string& where) {
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": not valid JSON (" + escape_bytes(e.what()) + ")");
  }
  if (!json.is_object() || json.value("format", "") != "flowstep-session")
    throw Error(where + ": not a flowstep session (\"format\": \"flowstep-session\")");
  if (json.value("version", 0) != 1)
    throw Error(where + ": session version " + json.value("version", nlohmann::json()).dump() +
                "; this flowstep reads version 1");
  Session s;
  const nlohmann::json takes = json.value("takes", nlohmann::json::array());
  if (!takes.is_array()) throw Error(where + ": \"takes\" must be an array");
  for (size_t i = 0; i < takes.size(); ++i) {
    const std::string at = where + ": take " + std::to_string(i);
    if (!takes[i].is_object()) throw Error(at + ": expected an object");
    SessionTake t;
    t.file = text_field(takes[i], "file", at);
    check_take_file(t.file, at);
    t.name = text_field(takes[i], "name", at);
    t.model = text_field(takes[i], "model", at);
    t.model_hash = text_field(takes[i], "model_hash", at);
    t.edit = text_field(takes[i], "edit", at);
    t.parent = index_field(takes[i], "parent", -1, int(i), at);  // a parent is always an earlier take
    s.takes.push_back(t);
  }
  const nlohmann::json paths = json.value("paths", nlohmann::json::array());
  if (!paths.is_array()) throw Error(where + ": \"paths\" must be an array");
  for (size_t i = 0; i < paths.size(); ++i)
    s.paths.push_back(parse_path(paths[i].dump(), where + ": path " + std::to_string(i)));
  const int n = int(s.takes.size());
  s.selected_take = index_field(json, "selected_take", -1, n, where);
  if (const auto it = json.find("selection_s"); it != json.end()) {
    if (!it->is_array() || it->size() != 2 || !(*it)[0].is_number() || !(*it)[1].is_number())
      throw Error(where + ": \"selection_s\" must be [begin, end] in seconds");
    s.selection_begin_s = (*it)[0].get<double>();
    s.selection_end_s = (*it)[1].get<double>();
    if (!(s.selection_begin_s >= 0 && s.selection_begin_s <= s.selection_end_s && s.selection_end_s < 1e7))
      throw Error(where + ": \"selection_s\" must be 0 <= begin <= end");
  }
  const nlohmann::json history = json.value("history", nlohmann::json::array());
  if (!history.is_array()) throw Error(where + ": \"history\" must be an array of take indices");
  for (const auto& h : history) {
    if (!h.is_number_integer() || h.get<int64_t>() < 0 || h.get<int64_t>() >= n)
      throw Error(where + ": \"history\" holds " + h.dump() + ", not a take index");
    s.history.push_back(int(h.get<int64_t>()));
  }
  s.history_position = index_field(json, "history_position", -1, int(s.history.size()), where);
  if (s.history_position < 0 && !s.history.empty()) s.history_position = int(s.history.size()) - 1;
  return s;
}

std::string session_folder(const std::string& session_file) {
  const fs::path parent = fs::path(session_file).parent_path();
  return parent.empty() ? "." : parent.string();
}

Session load_session(const std::string& file) {
  Session s = parse_session(read_file(file, uint64_t(64) << 20), file);
  const fs::path folder = session_folder(file);
  for (size_t i = 0; i < s.takes.size(); ++i)
    if (!fs::exists(folder / s.takes[i].file))
      throw Error(file + ": take " + std::to_string(i) + " (" + s.takes[i].name + "): its file " +
                  (folder / s.takes[i].file).string() + " is missing");
  return s;
}

void save_session(const std::string& file, const Session& s) {
  const std::string text = session_to_json(s);
  parse_session(text, file);  // never write what would not load back
  write_file_atomically(file, [&](std::ostream& out) { out << text; });
}

// ---------------------------------------------------------------- models
std::vector<std::string> model_changes(const Session& s, const std::string& session_file) {
  std::vector<std::string> out;
  for (size_t i = 0; i < s.takes.size(); ++i) {
    const SessionTake& t = s.takes[i];
    if (t.model.empty() || t.model_hash.empty()) continue;
    fs::path model = t.model;
    if (!fs::exists(model) && model.is_relative()) model = fs::path(session_folder(session_file)) / t.model;
    const std::string at = session_file + ": take " + std::to_string(i) + " (" + t.name + "): its model " + t.model;
    if (!fs::exists(model)) {
      out.push_back(at + " is missing");
      continue;
    }
    const std::string now = file_fingerprint(model.string());
    if (now != t.model_hash)
      out.push_back(at + " changed since the take was made (" + t.model_hash + ", now " + now +
                    "): edits would use another model");
  }
  return out;
}

}  // namespace flow
