// The subcommands of the frictionctl program that are written in Python (plot, identify).
#pragma once

#include <CLI/CLI.hpp>

namespace frictionctl::cli {

#include <string>

/// Adds subcommand `name` whose arguments all go to Python untouched (its --help too).
CLI::App* add_python_command(CLI::App& app, const std::string& name, const std::string& description);
/// Replaces this process with Python running frictionctl.<module>.main(ARGS...); throws if Python
/// cannot start.
int run_python_command(const CLI::App& cmd, const std::string& module);

}  // namespace frictionctl::cli
