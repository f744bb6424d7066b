// output_path.h — an output checked before any work is done, so that a long run never ends in "cannot
// write" and never overwrites what it read.
//
// check_output refuses, with a flow::Error naming the path and the reason: an output that is one of
// the command's inputs (the same file by filesystem::equivalent, so a link or "./x" counts too); an
// extension the format does not have; a folder where a file is wanted (or a file where a folder is);
// a folder to write into that does not exist or cannot be written; an existing target without write
// permission (mode 0444: the user protected it, even though a rename could replace it).
#pragma once
#include <string>
#include <vector>

namespace flow {

struct OutputRule {
  std::vector<std::string> extensions;  // accepted, lower case with the dot (".npz"); empty: any
  std::vector<std::string> inputs;      // files the command reads; the output may be none of them
  bool folder = false;                  // the output is a folder the command creates (or reuses)
  std::string what = "output";          // names the option in messages ("--record", "-o")
};

void check_output(const std::string& path, const OutputRule& rule);

// ".bvh" of "take.BVH"; "" when the file name has no dot.
std::string lower_extension(const std::string& path);

// ".a, .b or .c" for messages.
std::string extension_list(const std::vector<std::string>& extensions);

}  // namespace flow
