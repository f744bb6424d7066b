// recorded_path.h — how a training record names a file: so that the record means the same on
// another machine, never by an absolute path.
//   under the working directory    relative to it ("build/train/bandai.npz")
//   elsewhere, a file              its name and the FNV-1a 64-bit hash of its bytes
//                                  ("bandai.npz#fnv1a64=0123456789abcdef")
//   elsewhere, a folder or none    its name
// A relative path is kept as given (it is relative to the working directory already).
#pragma once
#include <string>

namespace flow::train {

std::string recorded_path(const std::string& path);

// A command line with every absolute path in it recorded so (arguments, and the value of
// --option=VALUE); the rest as given.
std::string recorded_command(const std::string& command);

// FNV-1a 64-bit over a file's bytes, as 16 hex digits; throws flow::Error if it cannot be read.
std::string file_hash(const std::string& path);

}  // namespace flow::train
