// error.h — the one error type of flowstep.
//
// Every failure that a user can cause (a malformed file, a bad option, a model that does not load)
// throws flow::Error with a message that names the file, where in it, and the problem:
//     "walk.bvh:12: expected 6 channel values, got 3"
// The CLI prints it on one line and exits non-zero; the viewer shows it. Programming errors use assert.
#pragma once
#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>

namespace flow {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// "path:line: what" (line <= 0 leaves the line out).
inline Error file_error(const std::string& path, int line, const std::string& what) {
  return Error(line > 0 ? path + ":" + std::to_string(line) + ": " + what : path + ": " + what);
}

// How much of an offending input a message may quote: a 10 MB BVH line must not become a 10 MB
// error line, nor may raw control bytes reach the terminal.
constexpr size_t kMaxQuotedBytes = 80;

// `text` safe for one terminal line: control and non-ASCII bytes escaped (\n, \t, \xNN). A
// backslash stays itself, so escaping twice changes nothing.
inline std::string escape_bytes(std::string_view text) {
  std::string out;
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '\n')
      out += "\\n";
    else if (c == '\t')
      out += "\\t";
    else if (c == '\r')
      out += "\\r";
    else if (c < 0x20 || c >= 0x7f) {
      char hex[5];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    } else
      out += ch;
  }
  return out;
}

// The offending input quoted for a message: 'abc', or its first max_bytes and its length when
// longer: 'abcd...' (10485760 bytes).
inline std::string quote_input(std::string_view text, size_t max_bytes = kMaxQuotedBytes) {
  if (text.size() <= max_bytes) return "'" + escape_bytes(text) + "'";
  return "'" + escape_bytes(text.substr(0, max_bytes)) + "...' (" + std::to_string(text.size()) + " bytes)";
}

// A library's own text for a message (an exception's what(), libzip's error string): it may quote
// the input itself (nlohmann's parse_error does, "last read: '...'"), so it is escaped and cut like a
// quoted input, at twice the length for the library's own words; nlohmann's "[json.exception.x.N] "
// prefix is left out.
constexpr size_t kMaxLibraryTextBytes = 2 * kMaxQuotedBytes;

inline std::string library_text(std::string_view text) {
  if (text.size() > 16 && text.compare(0, 16, "[json.exception.") == 0) {
    const size_t close = text.find("] ");
    if (close != std::string_view::npos) text.remove_prefix(close + 2);
  }
  if (text.size() <= kMaxLibraryTextBytes) return escape_bytes(text);
  return escape_bytes(text.substr(0, kMaxLibraryTextBytes)) + "... (" + std::to_string(text.size()) + " bytes)";
}

// A number for a message in its shortest exact-enough form (%g): a frame time of 4.9e-324 must not
// read "0.000000" as std::to_string prints it.
inline std::string number_text(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

}  // namespace flow
