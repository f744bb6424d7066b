// csv.h — a motion clip as CSV, the columns `flowstep export` writes (clip_export.h), read back.
//
// The header names the columns; rows are numbers. Recognized columns, in any order:
//   time or time_s                          seconds (the frame rate is taken from it)
//   <Name>_x <Name>_y <Name>_z              one marker, three adjacent columns; each may end in "_m"
//   forward sideways turn                   controls (optionally "_m_per_frame" / "_rad_per_frame")
// Anything else ("frame", "log_likelihood", a viewer take's "missing") is skipped unread. An empty
// cell (or "nan") in a marker column is a gap: that marker was not seen on that row (NaN below).
// Refused with "where:line: problem": no header, a row with the wrong number of cells, a cell that
// is not a number, infinity anywhere, a marker or control value over limits::kMaxClipValue, an empty
// cell outside the marker columns, more than limits::kMaxClipFrames rows. Lines starting with '#' and
// blank lines are skipped; "\r\n" line ends, a UTF-8 byte order mark and double-quoted header names
// are accepted. Times are read in double precision, so that a long take's CSV re-imports.
// The entry point is a plain function of the bytes, so it can be fuzzed.
#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace flow {

struct CsvClip {
  std::vector<std::string> marker_names;  // in column order
  int frames = 0;
  std::vector<double> time;     // seconds, one per row (empty without a time column)
  std::vector<float> markers;   // frames x (3 * marker_names.size()), row-major; NaN = not seen
  std::vector<float> controls;  // frames x 3, row-major, or empty
};

CsvClip parse_clip_csv(std::string_view text, const std::string& where);

}  // namespace flow
