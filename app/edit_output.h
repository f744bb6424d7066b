// edit_output.h — the checks an authoring command makes on its output before any work: an .npz
// that is none of its inputs, so that an edit never overwrites the take it read.
#pragma once
#include "flow/core/error.h"

#include <cctype>
#include <filesystem>
#include <string>
#include <vector>

namespace app {

inline void check_take_output(const std::string& output, const std::vector<std::string>& inputs) {
  std::string ext = std::filesystem::path(output).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".npz") throw flow::Error("-o " + output + ": a take is written as .npz");
  std::error_code error;
  for (const std::string& input : inputs) {
    if (input.empty()) continue;
    if (std::filesystem::equivalent(output, input, error) || output == input)
      throw flow::Error("-o " + output + ": is the input " + input +
                        "; an edit writes a new take, never over its input");
  }
  const std::filesystem::path folder = std::filesystem::absolute(output).parent_path();
  if (!std::filesystem::is_directory(folder, error))
    throw flow::Error("-o " + output + ": the folder " + folder.string() + " does not exist");
}

}  // namespace app
