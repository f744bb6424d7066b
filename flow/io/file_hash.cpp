// file_hash.cpp — see file_hash.h.
#include "flow/io/file_hash.h"

#include "flow/io/atomic_write.h"
#include "flow/io/limits.h"

#include <cstdint>
#include <cstdio>

namespace flow {

std::string bytes_fingerprint(const std::string& bytes) {
  uint64_t hash = 0xcbf29ce484222325ull;
  for (const char c : bytes) {
    hash ^= uint64_t(static_cast<unsigned char>(c));
    hash *= 0x100000001b3ull;
  }
  char text[40];
  std::snprintf(text, sizeof text, "fnv1a64:%016llx", static_cast<unsigned long long>(hash));
  return text;
}

std::string file_fingerprint(const std::string& path) {
  return bytes_fingerprint(read_file(path, limits::kMaxModelFileBytes));
}

}  // namespace flow
