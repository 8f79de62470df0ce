// The loop subcommands of the frictionctl program: list, describe, new, run.
#pragma once

#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "frictionctl/sim/scenario.hpp"

namespace frictionctl::cli {

/// Bad input from the user: reported in one line, exit code 2.
struct InputError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// KEY=VALUE of a command-line flag split at the first '='; InputError "FLAG expects FORM, got '...'"
/// without one or with an empty key.
std::pair<std::string, std::string> key_value(const std::string& a, const char* flag, const char* form);

/// An integer flag as typed: an optional sign and digits, within [lo, hi]; otherwise InputError
/// "WHAT = TEXT: must be an integer in RANGE".
long long integer_arg(const std::string& text, const char* what, long long lo, long long hi, const std::string& range);

/// Run options as typed on the command line; only those given (count() > 0) are used.
struct OptionArgs {
  double t_end = 0, rtol = 0, atol = 0, dt = 0, dt_out = 0, sample_time = 0,
         max_step = std::numeric_limits<double>::infinity();
  std::string max_steps;  ///< an integer, parsed by integer_arg (CLI11 would wrap or clamp it)
  std::string integrator, kernels, stick_slip, saturation, window;
  std::vector<std::string> atol_states;  ///< --atol-state NAME=VALUE, repeatable
};

struct ScenarioCommands {
  CLI::App* sweep = nullptr;
  std::vector<std::string> grids, draws;
  // integers as typed, parsed by integer_arg: CLI11 would wrap a negative seed and clamp a large n
  std::string n = "1", seed = "0", jobs;
  std::string spec;
  CLI::App* list = nullptr;
  CLI::App* describe = nullptr;
  CLI::App* make_new = nullptr;
  CLI::App* run = nullptr;
  std::string name;
  bool json = false;
  bool quiet = false;
  OptionArgs args;
  std::vector<std::string> sets;
  std::string config;
  std::string out;
};

void add_scenario_commands(CLI::App& app, ScenarioCommands& cmd);
/// Runs whichever of list/describe/new/run was parsed; throws InputError or SolverFailure.
int run_scenario_command(const ScenarioCommands& cmd);

}  // namespace frictionctl::cli
