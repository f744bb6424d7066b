// commands.h — the flowstep subcommands, one file each (app/cmd_*.cpp).
//
// Each add_*_command registers a CLI11 subcommand whose callback does the work. A callback reports a
// user-caused failure by throwing flow::Error; main prints it on one line and exits 1.
#pragma once
#include <CLI/CLI.hpp>

namespace app {

void add_import_command(CLI::App& root);       // cmd_import.cpp
void add_metrics_command(CLI::App& root);      // cmd_metrics.cpp
void add_dataset_command(CLI::App& root);      // cmd_dataset.cpp
void add_export_command(CLI::App& root);       // cmd_export.cpp
void add_view_command(CLI::App& root);         // cmd_view.cpp
void add_eval_command(CLI::App& root);         // cmd_eval.cpp
void add_generate_command(CLI::App& root);     // cmd_generate.cpp
void add_reconstruct_command(CLI::App& root);  // cmd_reconstruct.cpp
void add_score_command(CLI::App& root);        // cmd_score.cpp
void add_convert_command(CLI::App& root);      // cmd_convert.cpp
void add_edit_command(CLI::App& root);         // cmd_edit.cpp
void run_default_view();                       // cmd_view.cpp: `flowstep` with no arguments

}  // namespace app
