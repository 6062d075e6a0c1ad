// Subcommands beyond derive/eval, each in its own file under experiments/: they register
// themselves on the command line and run when chosen.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace ttgen::experiments {

// Adds the subcommand to app; returns the action to run when it was chosen (exit code).
using Command = std::pair<CLI::App*, std::function<int()>>;

Command add_simulate_command(CLI::App& app);  // experiments/simulate.cpp: the closed loops
Command add_compare_command(CLI::App& app);   // experiments/compare.cpp: validation against MuJoCo
Command add_mjcf_command(CLI::App& app);      // experiments/mjcf_command.cpp
Command add_cache_command(CLI::App& app);     // experiments/cache_command.cpp

}  // namespace ttgen::experiments
