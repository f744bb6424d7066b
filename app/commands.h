// commands.h — the flowstep subcommands, one file each (app/cmd_*.cpp).
//
// Each add_*_command registers a CLI11 subcommand whose callback does the work. A callback reports a
// user-caused failure by throwing flow::Error; main prints it on one line and exits 1.
#pragma once
#include <CLI/CLI.hpp>

namespace app {

void add_import_command(CLI::App& root);    // cmd_import.cpp
void add_metrics_command(CLI::App& root);   // cmd_metrics.cpp
void add_dataset_command(CLI::App& root);   // cmd_dataset.cpp

}  // namespace app
