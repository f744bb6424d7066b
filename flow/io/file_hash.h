// file_hash.h — a file's fingerprint, so that a session can tell that a model file changed under it.
//
// FNV-1a, 64 bits, over the file's bytes: not cryptographic (nobody forges a model to fool a
// session), but any edit, re-export or truncation changes it.
#pragma once
#include <string>

namespace flow {

// "fnv1a64:<16 hex digits>"; throws flow::Error naming the file if it cannot be read.
std::string file_fingerprint(const std::string& path);

// The same over bytes in memory.
std::string bytes_fingerprint(const std::string& bytes);

}  // namespace flow
