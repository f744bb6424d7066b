// error.h — the one error type of flowstep.
//
// Every failure that a user can cause (a malformed file, a bad option, a model that does not load)
// throws flow::Error with a message that names the file, where in it, and the problem:
//     "walk.bvh:12: expected 6 channel values, got 3"
// The CLI prints it on one line and exits non-zero; the viewer shows it. Programming errors use assert.
#pragma once
#include <stdexcept>
#include <string>

namespace flow {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// "path:line: what" (line <= 0 leaves the line out).
inline Error file_error(const std::string& path, int line, const std::string& what) {
  return Error(line > 0 ? path + ":" + std::to_string(line) + ": " + what : path + ": " + what);
}

}  // namespace flow
