// `frictionctl list | describe | run`: the chapter's scenarios from the command line.
#include "scenario_commands.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <system_error>

#include "frictionctl/io/output.hpp"
#include "frictionctl/io/params_io.hpp"
#include "frictionctl/io/trace.hpp"
#include "frictionctl/sim/scenario.hpp"

namespace frictionctl::cli {

namespace {

const char* const kOptionKeys[] = {"t_end", "integrator", "rtol", "atol", "dt", "dt_out",
                                   "sample_time", "max_step", "max_steps", "kernels", "stick_slip"};

bool is_option_key(const std::string& k) {
  for (const char* o : kOptionKeys)
    if (k == o) return true;
  return false;
}

nlohmann::json read_config(const std::string& path) {
  std::ifstream in(path);
  std::error_code ec;
  if (!in || std::filesystem::is_directory(path, ec)) throw InputError("--config: cannot read '" + path + "'");
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw InputError("--config: cannot read '" + path + "'");
  try {
    return io::parse_json(text);  // depth-bounded: later copies and dumps recurse
  } catch (const io::JsonTooDeep& e) {
    throw InputError("--config: '" + path + "': " + e.what());
  } catch (const nlohmann::json::exception& e) {
    std::string what = e.what();
    const auto colon = what.find("] ");
    throw InputError("--config: '" + path + "' is not valid JSON: " +
                     (colon == std::string::npos ? what : what.substr(colon + 2)));
  }
}

/// Applies a config file: either a flat object (options and parameter sections side by side) or
/// a sidecar written by `run` ({"parameters": ..., "options": ...}), which reproduces that run.
void apply_config(const nlohmann::json& cfg, const std::string& scenario, Scenario& s, RunOptions& opt) {
  if (!cfg.is_object()) throw InputError("--config: expected a JSON object at top level");
  if (cfg.contains("scenario") && cfg["scenario"] != scenario)
    throw InputError("--config: the file is for scenario " + cfg["scenario"].dump() + ", not '" + scenario + "'");
  nlohmann::json params = nlohmann::json::object(), options = nlohmann::json::object();
  if (cfg.contains("parameters")) {
    params = cfg["parameters"];
    if (cfg.contains("options")) options = cfg["options"];
  } else {
    for (auto it = cfg.begin(); it != cfg.end(); ++it) {
      if (it.key() == "scenario") continue;
      (is_option_key(it.key()) ? options : params)[it.key()] = it.value();
    }
  }
  try {
    s.update(params);
    const RunOptions o = options_from_json(options);
    // Config values fill what the command line did not set.
    if (opt.t_end == 0.0) opt.t_end = o.t_end;
    if (opt.integrator.empty()) opt.integrator = o.integrator;
    if (opt.rtol == 0.0) opt.rtol = o.rtol;
    if (opt.atol == 0.0) opt.atol = o.atol;
    if (opt.dt == 0.0) opt.dt = o.dt;
    if (opt.dt_out == 0.0) opt.dt_out = o.dt_out;
    if (opt.sample_time < 0.0) opt.sample_time = o.sample_time;
    if (opt.max_step < 0.0) opt.max_step = o.max_step;
    if (opt.max_steps == 0) opt.max_steps = o.max_steps;
    if (opt.kernels.empty()) opt.kernels = o.kernels;
    if (opt.stick_slip.empty()) opt.stick_slip = o.stick_slip;
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--config: ") + e.what());
  }
}

void print_summary(const Scenario& s, const RunResult& r, std::ostream& os) {
  const auto& m = r.metrics;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%s: t_end = %g s, %s (%s), %ld steps, %ld RHS evaluations, %.3f s wall\n"
                "  window [%g, %g]: IAE %.4g, RMS error %.4g, max |e| %.4g, chattering %.4g /s, "
                "saturated %.1f %%\n",
                s.name().c_str(), r.options["t_end"].get<double>(), r.solver["integrator"].get<std::string>().c_str(),
                r.solver["mode"].get<std::string>().c_str(), r.solver["steps"].get<long>(),
                r.solver["rhs_evals"].get<long>(), r.wall_seconds, m["window"][0].get<double>(),
                m["window"][1].get<double>(), m["iae"].get<double>(), m["rms_error"].get<double>(),
                m["max_abs_error"].get<double>(), m["chattering"].get<double>(),
                100.0 * m["saturated_fraction"].get<double>());
  os << buf;
}

}  // namespace

void add_scenario_commands(CLI::App& app, ScenarioCommands& cmd) {
  cmd.list = app.add_subcommand("list", "List the built-in scenarios (the chapter's section 4)");

  cmd.describe = app.add_subcommand("describe", "Every parameter of a scenario: value, unit, allowed range");
  cmd.describe->add_option("name", cmd.name, "Scenario name (see `frictionctl list`)")->required();
  cmd.describe->add_flag("--json", cmd.json, "Print the description as JSON");

  cmd.run = app.add_subcommand("run", "Simulate a scenario; write the trace as CSV with a JSON sidecar");
  auto* r = cmd.run;
  r->add_option("name", cmd.name, "Scenario name (see `frictionctl list`)")->required();
  r->add_option("--t-end", cmd.opt.t_end, "End time [s] (default: the scenario's)");
  r->add_option("--set", cmd.sets, "Parameter override section.key=value (repeatable), e.g. controller.delta1=25,10");
  r->add_option("--config", cmd.config, "JSON file with parameters and options (a sidecar of an earlier run works)");
  r->add_option("--integrator", cmd.opt.integrator, "cvode or rk4");
  r->add_option("--rtol", cmd.opt.rtol, "CVODE relative tolerance");
  r->add_option("--atol", cmd.opt.atol, "CVODE absolute tolerance");
  r->add_option("--dt", cmd.opt.dt, "RK4 step [s]");
  r->add_option("--dt-out", cmd.opt.dt_out, "Trace output spacing [s]");
  r->add_option("--sample-time", cmd.opt.sample_time, "Controller sample time Ts [s]; 0 = continuous controller");
  r->add_option("--max-step", cmd.opt.max_step, "CVODE largest step [s]; 0 = unlimited");
  r->add_option("--max-steps", cmd.opt.max_steps, "CVODE internal steps allowed per output interval");
  r->add_option("--kernels", cmd.opt.kernels,
                "CVODE vector and dense-LU code: eigen (default) or sundials (the linked library's own)");
  r->add_option("--stick-slip", cmd.opt.stick_slip,
                "Stiction: band (Karnopp band, default) or events (exact stick/slip by root finding; CVODE)");
  r->add_option("--out,-o", cmd.out,
                "Trace CSV file; the sidecar goes beside it as .json. '-': CSV to standard output, /dev/null: "
                "discard (neither writes a sidecar)");
  r->add_flag("--quiet,-q", cmd.quiet, "Print nothing on success");
}

int run_scenario_command(const ScenarioCommands& cmd) {
  if (cmd.list->parsed()) {
    for (const auto& n : scenario_names()) std::cout << n << "  " << make_scenario(n)->summary() << '\n';
    return 0;
  }
  std::unique_ptr<Scenario> s;
  try {
    s = make_scenario(cmd.name);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  if (cmd.describe->parsed()) {
    const nlohmann::json d = s->describe();
    if (cmd.json) {
      std::cout << d.dump(2) << '\n';
      return 0;
    }
    std::cout << d["name"].get<std::string>() << ": " << d["summary"].get<std::string>() << "\n";
    for (auto it = d["parameters"].begin(); it != d["parameters"].end(); ++it) {
      std::cout << "\n[" << it.key() << "]\n";
      for (const auto& p : it.value()) {
        std::string unit = p["unit"].get<std::string>();
        std::printf("  %-16s = %-22s %-10s %-14s %s\n", p["name"].get<std::string>().c_str(), p["value"].dump().c_str(),
                    unit.empty() || unit == "-" ? "" : ("[" + unit + "]").c_str(), p["range"].get<std::string>().c_str(),
                    p["doc"].get<std::string>().c_str());
      }
    }
    std::cout << "\n[run defaults]\n";
    for (auto it = d["run_defaults"].begin(); it != d["run_defaults"].end(); ++it)
      std::printf("  %-16s = %s\n", it.key().c_str(), it.value().dump().c_str());
    std::fflush(stdout);
    return 0;
  }

  // run
  RunOptions opt = cmd.opt;
  // In RunOptions 0 means "the scenario's default"; typed on the command line, 0 is a bad value.
  const std::pair<const char*, double> must_be_positive[] = {
      {"t_end", opt.t_end}, {"rtol", opt.rtol}, {"atol", opt.atol}, {"dt", opt.dt}, {"dt_out", opt.dt_out},
      {"max_steps", static_cast<double>(opt.max_steps)}};
  for (const auto& [key, value] : must_be_positive) {
    std::string flag = std::string("--") + key;
    for (auto& c : flag) c = c == '_' ? '-' : c;
    if (cmd.run->count(flag) > 0 && value == 0.0)  // other bad values get the full range below
      throw InputError(std::string(key) + " = " + io::format_number(value) + ": must be > 0");
  }
  // Precedence: scenario defaults < config file < --set and the command-line options.
  if (!cmd.config.empty()) apply_config(read_config(cmd.config), cmd.name, *s, opt);
  for (const auto& kv : cmd.sets) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError("--set expects section.key=value, got '" + kv + "'");
    try {
      s->set(kv.substr(0, eq), kv.substr(eq + 1));
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
  }
  RunOptions resolved;
  try {
    s->validate();
    resolved = resolve_options(opt, s->defaults());
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  io::OutputTarget target;
  try {  // every output target is checked before computing anything
    target = io::output_target(cmd.out, cmd.run->count("--out") > 0, /*with_sidecar=*/true);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  RunResult res;
  try {
    res = s->run(resolved);  // SolverFailure propagates: exit 1, nothing final written
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());  // an option this scenario cannot honour
  }
  // CSV and sidecar are committed together: a failure leaves the previous pair as it was
  io::write_output(target, res.trace, target.sidecar.empty() ? std::string() : sidecar(*s, res).dump(2) + "\n");
  if (!cmd.quiet) {
    std::ostream& os = target.to_stdout() ? std::cerr : std::cout;  // -o -: standard output is the CSV
    print_summary(*s, res, os);
    if (target.kind == io::OutputTarget::Kind::file)
      os << "  wrote " << target.csv << " (" << res.trace.rows() << " rows) and " << target.sidecar << '\n';
  }
  return 0;
}

}  // namespace frictionctl::cli
