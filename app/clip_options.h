// clip_options.h — what the commands that read a clip share: the --up option and telling the user
// what loading noticed (a Z-up BVH, a figure that is not upright, gaps).
#pragma once
#include "flow/exchange/clip_io.h"

#include <CLI/CLI.hpp>

#include <string>

namespace app {

// --up y|z|auto into `text` (validated by CLI11).
void add_up_option(CLI::App* cmd, std::string& text);
flow::UpAxis up_axis_option(const std::string& text);  // "" or "auto" -> Auto

// load_clip, then one stderr line per warning, one for a file read as Z up, one for gaps.
flow::Clip load_clip_verbose(const std::string& path, const flow::LoadOptions& options);

}  // namespace app
