// The plot subcommand of the frictionctl program.
#pragma once

#include <CLI/CLI.hpp>

namespace frictionctl::cli {

CLI::App* add_plot_command(CLI::App& app);
/// Replaces this process with `python -m frictionctl.plot ARGS...`; throws if Python cannot start.
int run_plot_command(const CLI::App& plot);

}  // namespace frictionctl::cli
