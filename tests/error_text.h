// error_text.h — what a refusal said, for the hostile-input tests: the flow::Error text of a call
// ("" when it did not throw), and whether that text is one clean line of reasonable length.
#pragma once
#include "flow/core/error.h"

#include <string>

namespace testdata {

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const flow::Error& e) {
    return e.what();
  }
  return "";
}

inline bool one_clean_line(const std::string& message) {
  for (const char c : message)
    if (static_cast<unsigned char>(c) < 0x20) return false;
  return !message.empty() && message.size() < 400;
}

}  // namespace testdata
