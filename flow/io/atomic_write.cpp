#include "flow/io/atomic_write.h"

#include "flow/core/error.h"

#include <sys/stat.h>
#include <unistd.h>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace flow {
namespace {

constexpr char kTempInfix[] = ".tmp-";

// A pid is gone when signalling it says "no such process"; EPERM means alive, someone else's.
bool process_gone(long pid) { return pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH; }

// The pid of "<name>.tmp-<digits>" or "<name>.tmp-<digits>.<anything>", or -1 for any other file
// name. The second form is what a library that is handed our temporary path makes beside it: libzip
// writes "<path>.XXXXXX" (mkstemp) and renames it to <path> only when the archive is complete.
long temporary_owner(const std::string& file, const std::string& target_name) {
  const std::string prefix = target_name + kTempInfix;
  if (file.size() <= prefix.size() || file.compare(0, prefix.size(), prefix) != 0) return -1;
  long pid = 0;
  size_t i = prefix.size();
  for (; i < file.size() && file[i] != '.'; ++i) {
    if (file[i] < '0' || file[i] > '9' || pid > 100000000) return -1;
    pid = pid * 10 + (file[i] - '0');
  }
  if (i == prefix.size() || (i < file.size() && i + 1 == file.size())) return -1;  // no digits, or a bare '.'
  return pid;
}

}  // namespace

int remove_stale_temporaries(const std::string& path) noexcept {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string name = target.filename().string();
  int removed = 0;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const long pid = temporary_owner(it->path().filename().string(), name);
    if (pid > 0 && pid != ::getpid() && process_gone(pid) && fs::remove(it->path(), ec)) ++removed;
  }
  return removed;
}

std::string temporary_path_for(const std::string& path) {
  remove_stale_temporaries(path);
  return path + kTempInfix + std::to_string(::getpid());
}

void discard_temporary(const std::string& tmp) noexcept {
  namespace fs = std::filesystem;
  std::remove(tmp.c_str());
  std::error_code ec;  // and what a library made beside it ("<tmp>.<suffix>")
  const fs::path path(tmp);
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  const std::string prefix = path.filename().string() + ".";
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() > prefix.size() && name.compare(0, prefix.size(), prefix) == 0) fs::remove(it->path(), ec);
  }
}

void commit_temporary(const std::string& tmp, const std::string& path) {
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    discard_temporary(tmp);
    throw file_error(path, 0, "cannot move the finished file into place: " + why);
  }
}

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::string tmp = temporary_path_for(path);
  try {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw file_error(path, 0, std::string("cannot open for writing: ") + std::strerror(errno));
    errno = 0;
    write(out);
    out.flush();
    out.close();  // the last block may fail only here
    // errno is the failed write's: "No space left on device" for a full disk, said as such.
    if (out.fail())
      throw file_error(path, 0, std::string("write failed: ") + (errno ? std::strerror(errno) : "disk full?"));
  } catch (...) {
    discard_temporary(tmp);
    throw;
  }
  commit_temporary(tmp, path);
}

std::string read_file(const std::string& path, uint64_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw file_error(path, 0, std::string("cannot open: ") + std::strerror(errno));
  const auto too_large = [&] {
    return file_error(path, 0, "is over the limit of " + std::to_string(max_bytes) + " bytes for this kind of file");
  };
  std::string bytes;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode)) {
    if (uint64_t(st.st_size) > max_bytes) throw too_large();  // refused before a byte is read
    bytes.reserve(size_t(st.st_size));
  }
  // In chunks, so that a pipe or a file growing meanwhile is cut off at the limit too.
  char chunk[1 << 16];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    bytes.append(chunk, size_t(in.gcount()));
    if (bytes.size() > max_bytes) throw too_large();
  }
  if (in.bad()) throw file_error(path, 0, "read failed");
  return bytes;
}

}  // namespace flow
