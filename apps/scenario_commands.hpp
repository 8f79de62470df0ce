// The scenario subcommands of the frictionctl program.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "frictionctl/sim/scenario.hpp"

namespace frictionctl::cli {

/// Bad input from the user: reported in one line, exit code 2.
struct InputError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

struct ScenarioCommands {
  CLI::App* list = nullptr;
  CLI::App* describe = nullptr;
  CLI::App* run = nullptr;
  std::string name;
  bool json = false;
  bool quiet = false;
  RunOptions opt;
  std::vector<std::string> sets;
  std::string config;
  std::string out;
};

void add_scenario_commands(CLI::App& app, ScenarioCommands& cmd);
/// Runs whichever of list/describe/run was parsed; throws InputError or SolverFailure.
int run_scenario_command(const ScenarioCommands& cmd);

}  // namespace frictionctl::cli
