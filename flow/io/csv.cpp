// csv.cpp — parse_clip_csv: header → column roles, then one row at a time.
#include "flow/io/csv.h"

#include "flow/core/error.h"
#include "flow/io/limits.h"

#include <charconv>
#include <cmath>
#include <limits>

namespace flow {
namespace {

// What a column holds.
struct Role {
  enum Kind { Skip, Time, Marker, Control } kind = Skip;
  int index = 0;  // Marker: 3 * marker + axis; Control: 0..2
};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  return s;
}

std::vector<std::string_view> split_cells(std::string_view line) {
  std::vector<std::string_view> cells;
  size_t start = 0;
  for (;;) {
    const size_t comma = line.find(',', start);
    cells.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) return cells;
    start = comma + 1;
  }
}

bool strip_suffix(std::string_view& s, std::string_view suffix) {
  if (s.size() < suffix.size() || s.substr(s.size() - suffix.size()) != suffix) return false;
  s.remove_suffix(suffix.size());
  return true;
}

int control_index(std::string_view name) {
  strip_suffix(name, "_m_per_frame") || strip_suffix(name, "_rad_per_frame");
  if (name == "forward") return 0;
  if (name == "sideways") return 1;
  if (name == "turn") return 2;
  return -1;
}

// Roles of every column; fills clip.marker_names.
std::vector<Role> read_header(const std::vector<std::string_view>& names, CsvClip& clip, const std::string& where,
                              int line) {
  std::vector<Role> roles(names.size());
  bool have_time = false, control_seen[3] = {false, false, false};
  for (size_t c = 0; c < names.size(); ++c) {
    std::string_view name = names[c];
    if (name == "time" || name == "time_s") {
      if (have_time) throw file_error(where, line, "two time columns");
      roles[c] = {Role::Time, 0};
      have_time = true;
      continue;
    }
    if (const int k = control_index(name); k >= 0) {
      if (control_seen[k]) throw file_error(where, line, "column " + quote_input(name) + " appears twice");
      roles[c] = {Role::Control, k};
      control_seen[k] = true;
      continue;
    }
    strip_suffix(name, "_m");
    if (!strip_suffix(name, "_x") || name.empty() || c + 2 >= names.size()) continue;
    // <Name>_x must be followed by <Name>_y and <Name>_z.
    std::string_view y = names[c + 1], z = names[c + 2];
    strip_suffix(y, "_m"), strip_suffix(z, "_m");
    if (!strip_suffix(y, "_y") || !strip_suffix(z, "_z") || y != name || z != name) {
      const std::string base = name.size() <= kMaxQuotedBytes ? escape_bytes(name) : quote_input(name);
      throw file_error(where, line,
                       "column " + quote_input(names[c]) + " is not followed by " + base + "_y and " + base + "_z");
    }
    for (const std::string& known : clip.marker_names)
      if (known == name) throw file_error(where, line, "marker " + quote_input(name) + " appears twice");
    const int marker = static_cast<int>(clip.marker_names.size());
    clip.marker_names.emplace_back(name);
    for (int a = 0; a < 3; ++a) roles[c + a] = {Role::Marker, 3 * marker + a};
    c += 2;
  }
  const int controls = control_seen[0] + control_seen[1] + control_seen[2];
  if (controls != 0 && controls != 3) throw file_error(where, line, "controls need all of forward, sideways, turn");
  if (clip.marker_names.empty())
    throw file_error(where, line, "no marker columns (<Name>_x,<Name>_y,<Name>_z) in the header");
  return roles;
}

// A cell's number; NaN for an empty cell or "nan" (allowed in marker columns only). Times are
// kept in double (a float's step at an hour is a quarter of a millisecond); markers and controls
// are at most limits::kMaxClipValue.
double parse_cell(std::string_view cell, const Role& role, std::string_view column, const std::string& where,
                  int line) {
  const auto fail = [&](const std::string& what) {
    return file_error(where, line, "column " + quote_input(column) + ": " + what);
  };
  const bool empty = cell.empty() || cell == "nan" || cell == "NaN";
  if (empty) {
    if (role.kind != Role::Marker) throw fail(cell.empty() ? "empty cell" : "NaN");
    return std::numeric_limits<double>::quiet_NaN();
  }
  double value = 0;
  const char* end = cell.data() + cell.size();
  const char* begin = cell.data() + (cell.front() == '+' ? 1 : 0);
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end) throw fail(quote_input(cell) + " is not a number");
  if (!std::isfinite(value)) throw fail("infinite value");
  if (role.kind != Role::Time && std::abs(value) > limits::kMaxClipValue)
    throw fail("value " + number_text(value) + " is out of range (at most " + number_text(limits::kMaxClipValue) +
               " in size)");
  return value;
}

}  // namespace

CsvClip parse_clip_csv(std::string_view text, const std::string& where) {
  CsvClip clip;
  std::vector<Role> roles;
  std::vector<std::string_view> header;
  int line = 0;
  size_t start = 0;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") start = 3;  // a UTF-8 byte order mark, as spreadsheets write
  while (start < text.size()) {
    const size_t newline = text.find('\n', start);
    const std::string_view raw =
        text.substr(start, newline == std::string_view::npos ? std::string_view::npos : newline - start);
    start = newline == std::string_view::npos ? text.size() : newline + 1;
    ++line;
    if (trim(raw).empty() || raw.front() == '#') continue;
    const std::vector<std::string_view> cells = split_cells(raw);
    if (header.empty()) {
      header = cells;
      roles = read_header(header, clip, where, line);
      continue;
    }
    if (cells.size() != header.size())
      throw file_error(where, line,
                       "expected " + std::to_string(header.size()) + " cells, got " + std::to_string(cells.size()));
    if (clip.frames >= limits::kMaxClipFrames)
      throw file_error(where, line,
                       "more than " + std::to_string(limits::kMaxClipFrames) + " rows (the limit: 10 h at 240 fps)");
    const size_t row = clip.markers.size();
    clip.markers.resize(row + 3 * clip.marker_names.size());
    float control[3] = {0, 0, 0};
    bool has_controls = false;
    for (size_t c = 0; c < cells.size(); ++c) {
      const Role& role = roles[c];
      if (role.kind == Role::Skip) continue;
      const double value = parse_cell(cells[c], role, header[c], where, line);
      if (role.kind == Role::Time)
        clip.time.push_back(value);
      else if (role.kind == Role::Marker)
        clip.markers[row + role.index] = static_cast<float>(value);
      else {
        control[role.index] = static_cast<float>(value);
        has_controls = true;
      }
    }
    if (has_controls) clip.controls.insert(clip.controls.end(), control, control + 3);
    ++clip.frames;
  }
  if (header.empty()) throw file_error(where, 0, "empty file (no header line)");
  if (clip.frames == 0) throw file_error(where, 0, "no rows after the header");
  return clip;
}

}  // namespace flow
