// output_path.cpp — see output_path.h.
#include "flow/io/output_path.h"

#include "flow/core/error.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace flow {
namespace fs = std::filesystem;

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

std::string extension_list(const std::vector<std::string>& extensions) {
  std::string text;
  for (size_t i = 0; i < extensions.size(); ++i) {
    if (i > 0) text += i + 1 == extensions.size() ? " or " : ", ";
    text += extensions[i];
  }
  return text;
}

namespace {

bool has_write_bit(const fs::path& path) {
  std::error_code ec;
  const fs::perms p = fs::status(path, ec).permissions();
  return !ec && (p & (fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write)) != fs::perms::none;
}

// The folder a new file or folder at `path` goes into, and whether it must exist already: a file's
// folder must; a folder output is created with its parents, so its nearest existing ancestor counts.
void check_parent(const fs::path& path, const OutputRule& rule) {
  fs::path parent = path.parent_path();
  if (parent.empty()) parent = ".";
  std::error_code ec;
  if (rule.folder)
    while (!fs::exists(parent, ec) && parent.has_parent_path() && parent != parent.parent_path())
      parent = parent.parent_path();
  if (!fs::exists(parent, ec)) throw file_error(path.string(), 0, "the folder " + parent.string() + " does not exist");
  if (!fs::is_directory(parent, ec)) throw file_error(path.string(), 0, parent.string() + " is not a folder");
  if (::access(parent.c_str(), W_OK | X_OK) != 0 || !has_write_bit(parent))
    throw file_error(path.string(), 0, "the folder " + parent.string() + " is not writable");
}

}  // namespace

void check_output(const std::string& text, const OutputRule& rule) {
  if (text.empty()) throw Error(rule.what + ": an empty path");
  const fs::path path(text);
  std::error_code ec;
  const bool exists = fs::exists(path, ec);
  for (const std::string& input : rule.inputs)
    if (exists && !input.empty() && fs::equivalent(path, input, ec))
      throw file_error(text, 0, "is the input " + input + "; write the result to a new file");
  if (rule.folder) {
    if (exists && !fs::is_directory(path, ec))
      throw file_error(text, 0, "exists and is not a folder (" + rule.what + " names a folder to write into)");
    if (exists) {
      if (::access(path.c_str(), W_OK | X_OK) != 0 || !has_write_bit(path))
        throw file_error(text, 0, "the folder is not writable");
      return;
    }
    check_parent(path, rule);
    return;
  }
  if (exists && fs::is_directory(path, ec)) throw file_error(text, 0, "is a folder; " + rule.what + " names a file");
  if (!rule.extensions.empty()) {
    const std::string ext = lower_extension(text);
    if (std::find(rule.extensions.begin(), rule.extensions.end(), ext) == rule.extensions.end())
      throw file_error(text, 0,
                       (ext.empty() ? std::string("has no extension") : "unsupported output type '" + ext + "'") +
                           " (expected " + extension_list(rule.extensions) + ")");
  }
  if (exists && !has_write_bit(path))
    throw file_error(text, 0, "is read-only; make it writable or choose another " + rule.what);
  check_parent(path, rule);
}

}  // namespace flow
