// recorded_path.cpp — paths in training records (see recorded_path.h).
#include "trainer/recorded_path.h"

#include "flow/core/error.h"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace flow::train {

namespace fs = std::filesystem;

std::string file_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot be read to hash it");
  uint64_t hash = 0xcbf29ce484222325ull;  // FNV-1a 64: offset basis, then xor and multiply per byte
  std::vector<char> buffer(1 << 16);
  while (in.read(buffer.data(), std::streamsize(buffer.size())) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      hash ^= static_cast<unsigned char>(buffer[size_t(i)]);
      hash *= 0x100000001b3ull;
    }
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

std::string recorded_path(const std::string& path) {
  const fs::path p(path);
  if (path.empty() || !p.is_absolute()) return path;
  std::error_code error;
  const fs::path cwd = fs::current_path(error);
  if (!error) {
    const fs::path relative = fs::weakly_canonical(p, error).lexically_relative(fs::weakly_canonical(cwd, error));
    if (!error && !relative.empty() && *relative.begin() != "..") return relative.string();
  }
  const std::string name = p.filename().string();
  if (fs::is_regular_file(p, error)) return name + "#fnv1a64=" + file_hash(path);
  return name;
}

std::string recorded_command(const std::string& command) {
  std::istringstream words(command);
  std::string word, out;
  while (words >> word) {
    const size_t equals = word.find('=');
    if (word.rfind("--", 0) == 0 && equals != std::string::npos)
      word = word.substr(0, equals + 1) + recorded_path(word.substr(equals + 1));
    else
      word = recorded_path(word);
    out += (out.empty() ? "" : " ") + word;
  }
  return out;
}

}  // namespace flow::train
