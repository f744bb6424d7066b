// atomic_write.h — write a file so that a failure never leaves a half-written file over a good one.
//
// The bytes go to "<path>.tmp-<pid>" beside the target, are flushed, and the temporary is renamed over
// the target (rename is atomic within a file system). On any error the temporary is removed and
// flow::Error is thrown; the old file, if any, is untouched. A writer killed before its rename (SIGKILL,
// power loss) cannot clean up, so every write first removes the temporaries of the same target whose
// process is gone: a dead writer's file lives at most until the next write to that target.
#pragma once
#include <cstdint>
#include <functional>
#include <limits>
#include <ostream>
#include <string>

namespace flow {

// Calls write(stream) on a temporary file, then renames it to path.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// Renames an already written temporary file into place (for writers such as libzip that want a path;
// a file such a writer makes beside the temporary, "<tmp>.<suffix>", is cleaned up the same way).
// Returns the temporary path to write to (removing dead writers' leftovers first); call
// commit_temporary(tmp, path) when it is complete.
std::string temporary_path_for(const std::string& path);
void commit_temporary(const std::string& tmp, const std::string& path);
void discard_temporary(const std::string& tmp) noexcept;
// Removes "<path>.tmp-<pid>" files whose process no longer exists, and "<path>.tmp-<pid>.<suffix>"
// (what libzip, given "<path>.tmp-<pid>", writes first); returns how many.
int remove_stale_temporaries(const std::string& path) noexcept;

// Whole file as bytes; Error if it cannot be read or is larger than max_bytes (checked before reading).
std::string read_file(const std::string& path, uint64_t max_bytes = std::numeric_limits<uint64_t>::max());

}  // namespace flow
