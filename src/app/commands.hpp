#pragma once
#include <CLI/CLI.hpp>

namespace tnm {

// Adds the subcommands (run, validate, info, export) and their options to app.
void register_commands(CLI::App& app);
// Runs the subcommand that was parsed; returns the exit code.
int run_selected_command(CLI::App& app);

}  // namespace tnm
