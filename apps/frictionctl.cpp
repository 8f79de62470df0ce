// frictionctl: command-line front end to the friction models, plants and closed loops.
//
// Exit codes: 0 success; 2 bad input (unknown name, bad value, unwritable output);
// 1 a failure while computing (e.g. the solver gave up). Errors are one line on stderr.

#include <cctype>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <new>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <CLI/CLI.hpp>

#include "frictionctl/friction.hpp"
#include "frictionctl/io/build_info.hpp"
#include "frictionctl/io/output.hpp"
#include "frictionctl/io/params_io.hpp"
#include "python_command.hpp"
#include "scenario_commands.hpp"

namespace fc = frictionctl;

namespace {

using frictionctl::cli::InputError;

struct CurveOptions {
  std::string model;
  double v_min = -0.01;
  double v_max = 0.01;
  int points = 201;
  std::vector<std::string> sets;
  std::string out;
  bool out_given = false;
};

template <typename Model>
typename Model::Params params_from_sets(const std::vector<std::string>& sets) {
  typename Model::Params p{};
  for (const auto& kv : sets) {
    const auto [key, value] = frictionctl::cli::key_value(kv, "--set", "key=value");
    try {
      fc::io::set_field_text(p, key, value);
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
  }
  try {
    fc::io::throw_if_invalid(p);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  return p;
}

template <typename Model>
void write_curve(const CurveOptions& o, const fc::io::OutputTarget& target) {
  const Model model(params_from_sets<Model>(o.sets));
  std::vector<double> v(static_cast<std::size_t>(o.points)), f(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double s = o.points == 1 ? 0.0 : static_cast<double>(i) / (o.points - 1);
    v[i] = o.v_min + s * (o.v_max - o.v_min);
    f[i] = model.steady_force(v[i]);
    if (!std::isfinite(f[i]))
      throw InputError("--v-min/--v-max: the steady force at v = " + fc::io::format_number(v[i]) + " is " +
                       fc::io::format_number(f[i]) + " (not finite); narrow the velocity range");
  }
  if (target.kind == fc::io::OutputTarget::Kind::none) {
    fc::io::write_csv(stdout, {"v", "F"}, {v, f});
    return;
  }
  fc::io::write_output(target, {"v", "F"}, {v, f});
  if (target.kind == fc::io::OutputTarget::Kind::file)
    std::cerr << "wrote " << o.out << " (" << v.size() << " rows)\n";
}

/// Every friction model the CLI knows, in the order `--help` lists them.
template <typename... Models>
struct ModelList {
  static std::string names() {
    std::string out;
    ((out += (out.empty() ? "" : ", ") + std::string(Models::name)), ...);
    return out;
  }
  /// Calls fn.template operator()<Model>() for the model called `name`; false if none is.
  template <typename Fn>
  static bool dispatch(const std::string& name, Fn&& fn) {
    return ((name == Models::name ? (fn(static_cast<Models*>(nullptr)), true) : false) || ...);
  }
};
using FrictionModels = ModelList<fc::Coulomb<double>, fc::Dahl<double>, fc::LuGre<double>, fc::StickSlip<double>,
                                 fc::Stribeck<double>, fc::ElastoPlastic<double>, fc::MaxwellSlipN<double>,
                                 fc::GmsN<double>>;

void run_curve(const CurveOptions& o) {
  if (!std::isfinite(o.v_min)) throw InputError("--v-min = " + fc::io::format_number(o.v_min) + ": must be finite");
  if (!std::isfinite(o.v_max)) throw InputError("--v-max = " + fc::io::format_number(o.v_max) + ": must be finite");
  if (!(o.v_max > o.v_min)) throw InputError("--v-max must be greater than --v-min");
  if (!std::isfinite(o.v_max - o.v_min))
    throw InputError("--v-max - --v-min = " + fc::io::format_number(o.v_max - o.v_min) +
                     ": the velocity range must have a finite width");
  if (o.points < 1 || o.points > 10000000) throw InputError("--points must be in [1, 10000000]");
  fc::io::OutputTarget target;
  try {
    target = fc::io::output_target(o.out, o.out_given, /*with_sidecar=*/false);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  const bool found = FrictionModels::dispatch(o.model, [&o, &target](auto* tag) {
    write_curve<std::remove_pointer_t<decltype(tag)>>(o, target);
  });
  if (!found) throw InputError("unknown friction model '" + o.model + "'; known: " + FrictionModels::names());
}

std::vector<std::string> command_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) names.push_back(sub->get_name());
  return names;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

/// The first word that is not an option must be a command; CLI11 would only say "A subcommand
/// is required" without naming it.
void check_command_name(const CLI::App& app, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "-h" || word == "--help" || word == "--help-all" || word == "--version") return;
    if (!word.empty() && word[0] == '-')  // the top level has no other options
      throw InputError("unknown option '" + word + "' (options go after the command; see frictionctl --help)");
    const auto names = command_names(app);
    for (const auto& n : names)
      if (word == n) return;
    const std::string guess = fc::io::closest_match(word, names);
    throw InputError("unknown command '" + word + "'" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
                     "; commands: " + joined(names));
  }
}

/// A CLI11 parse error as one line: the command it happened in, CLI11's reason, where to look.
std::string parse_error_line(const CLI::App& app, const CLI::ParseError& e) {
  std::string where = "frictionctl";
  std::string command;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    if (sub->parsed()) command = sub->get_name();
  if (!command.empty()) where += " " + command;
  std::string msg = e.what();
  if (command.empty() && dynamic_cast<const CLI::RequiredError*>(&e) != nullptr &&
      msg.find("subcommand") != std::string::npos)
    msg = "a command is required: " + joined(command_names(app));
  for (char& ch : msg)
    if (ch == '\n' || ch == '\r') ch = ' ';
  while (!msg.empty() && msg.back() == ' ') msg.pop_back();
  return (command.empty() ? "" : command + ": ") + msg + " (see " + where + " --help)";
}

/// Numbers on the command line are decimal, as in JSON and in --set: CLI11 would read 0x10 as 16
/// and 0x1p3 as 8, and an integer option's 010 as 8 (octal). Checked on every numeric option that
/// CLI11 parses (the others are strings our own parsers read decimal); call it after every option
/// is added, before any other check is (a check changes the type name it looks for).
void decimal_numbers_only(CLI::App& app) {
  const auto validator = [](bool integer) {
    return CLI::Validator(
        [integer](std::string& text) -> std::string {
          std::size_t i = 0;
          while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
          if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
          if (i + 1 >= text.size() || text[i] != '0') return {};
          const auto next = static_cast<unsigned char>(text[i + 1]);
          const bool prefixed = std::isalpha(next) && next != 'e' && next != 'E';  // 0x, 0b, 0o
          const bool octal = integer && std::isdigit(next);
          if (!prefixed && !octal) return {};
          return "expected a decimal number" + std::string(octal ? " without a leading 0" : "") + ", got '" + text + "'";
        },
        "", integer ? "decimal integer" : "decimal");
  };
  const CLI::Validator decimal = validator(false), decimal_integer = validator(true);
  for (CLI::Option* o : app.get_options()) {
    const std::string type = o->get_type_name();
    if (type == "FLOAT" || type == "NUMBER") o->check(decimal);
    if (type == "INT" || type == "UINT") o->check(decimal_integer);
  }
  for (CLI::App* sub : app.get_subcommands({})) decimal_numbers_only(*sub);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"frictionctl: friction models, plants and integral high-order sliding-mode control"};
  app.require_subcommand(1);
  app.set_version_flag("--version", fc::io::version() + " (SUNDIALS " + fc::io::sundials_version() + ")");

  CurveOptions curve;
  auto* c = app.add_subcommand("curve",
                                "Steady-state friction force against velocity (steady sliding at each v), as CSV (v,F)");
  const std::string model_help = "Friction model: " + FrictionModels::names();
  c->add_option("model", curve.model, model_help)->required();
  c->add_option("--v-min", curve.v_min, "Lowest velocity [m/s]")->capture_default_str();
  c->add_option("--v-max", curve.v_max, "Highest velocity [m/s]")->capture_default_str();
  c->add_option("--points", curve.points, "Number of velocities")->capture_default_str();
  c->add_option("--set", curve.sets, "Parameter override key=value (repeatable)");
  auto* curve_out =
      c->add_option("--out,-o", curve.out, "Output CSV file (default or '-': standard output; /dev/null: discard)");

  fc::cli::ScenarioCommands scenario_cmd;
  fc::cli::add_scenario_commands(app, scenario_cmd);
  CLI::App* plot_cmd = fc::cli::add_python_command(
      app, "plot", "Draw the figure of a trace CSV (output and reference, tracking error, input): frictionctl plot TRACE.csv -o FIG.png");
  CLI::App* identify_cmd = fc::cli::add_python_command(
      app, "identify", "Fit a friction model to measured data: frictionctl identify DATA.csv --model lugre --out fit.json");

  decimal_numbers_only(app);
  try {
    check_command_name(app, argc, argv);
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);  // --help, --version: CLI11 prints them, exit 0
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "frictionctl: error: " << parse_error_line(app, e) << '\n';
    return 2;
  } catch (const InputError& e) {
    std::cerr << "frictionctl: error: " << e.what() << '\n';
    return 2;
  }

  curve.out_given = curve_out->count() > 0;
  try {
    if (app.got_subcommand(c)) run_curve(curve);
    else if (app.got_subcommand(plot_cmd)) return fc::cli::run_python_command(*plot_cmd, "plot_cli");
    else if (app.got_subcommand(identify_cmd)) return fc::cli::run_python_command(*identify_cmd, "identify_cli");
    else return fc::cli::run_scenario_command(scenario_cmd);
  } catch (const InputError& e) {
    std::cerr << "frictionctl: error: " << e.what() << '\n';
    return 2;
  } catch (const fc::SolverFailure& e) {
    std::cerr << "frictionctl: solver failed: " << e.what() << '\n';
    return 1;
  } catch (const std::bad_alloc&) {
    // The trace is held in memory until it is written (with the CSV text of a row at a time):
    // what runs out first for a very long run.
    std::cerr << "frictionctl: failed: out of memory (std::bad_alloc); a long run's trace is held in memory: raise "
                 "--dt-out or shorten --t-end\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "frictionctl: failed: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
