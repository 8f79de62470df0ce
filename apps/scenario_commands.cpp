// `frictionctl list | describe | new | run`: loops from the command line, by preset name or as a
// loop description file (JSON; a sidecar of an earlier run works too).
#include "scenario_commands.hpp"

#include <algorithm>
#include <charconv>
#include <limits>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <system_error>

#include "frictionctl/io/output.hpp"
#include "frictionctl/io/params_io.hpp"
#include "frictionctl/io/trace.hpp"
#include "frictionctl/sim/loop.hpp"
#include "frictionctl/sim/scenario.hpp"
#include "frictionctl/sim/sweep.hpp"
#include "frictionctl/io/build_info.hpp"
#include "frictionctl/io/description_files.hpp"

#include <atomic>
#include <future>
#include <thread>

namespace frictionctl::cli {

std::pair<std::string, std::string> key_value(const std::string& a, const char* flag, const char* form) {
  const auto eq = a.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError(std::string(flag) + " expects " + form + ", got '" + a + "'");
  return {a.substr(0, eq), a.substr(eq + 1)};
}

namespace {

bool is_option_key(const std::string& k) {
  const auto& keys = option_keys();
  return std::find(keys.begin(), keys.end(), k) != keys.end();
}

nlohmann::json read_json_file(const std::string& path, const char* what) {
  std::ifstream in(path);
  std::error_code ec;
  if (!in || std::filesystem::is_directory(path, ec)) throw InputError(std::string(what) + ": cannot read '" + path + "'");
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw InputError(std::string(what) + ": cannot read '" + path + "'");
  try {
    return io::parse_json(text);  // depth-bounded: later copies and dumps recurse
  } catch (const io::JsonRefused& e) {  // too deep, or a key given twice
    throw InputError(std::string(what) + ": '" + path + "': " + e.what());
  } catch (const nlohmann::json::exception& e) {
    std::string msg = e.what();
    const auto colon = msg.find("] ");
    throw InputError(std::string(what) + ": '" + path + "' is not valid JSON: " +
                     (colon == std::string::npos ? msg : msg.substr(colon + 2)));
  }
}

/// A NAME that is a file: anything ending in .json or containing a path separator.
bool names_a_file(const std::string& name) {
  return name.find('/') != std::string::npos ||
         (name.size() > 5 && name.compare(name.size() - 5, 5, ".json") == 0);
}

/// A sidecar written by `run` ({"scenario", "parameters", "options", ...}) as a description.
nlohmann::json description_of_sidecar(const nlohmann::json& side) {
  if (!side["parameters"].is_object()) throw std::invalid_argument("parameters: expected the loop description (an object)");
  nlohmann::json d = side["parameters"];
  if (side.contains("scenario") && side["scenario"].is_string()) d["name"] = side["scenario"];
  if (side.contains("summary") && side["summary"].is_string()) d["summary"] = side["summary"];
  if (side.contains("options") && side["options"].is_object()) {
    nlohmann::json o = side["options"];
    o.erase("window_note");
    o.erase("saturation_note");
    d["options"] = o;
  }
  return d;
}

std::unique_ptr<Scenario> load(const std::string& name) {
  nlohmann::json j;
  if (names_a_file(name)) {  // its errors name the file already
    j = read_json_file(name, "loop");
    io::resolve_table_files(j, io::description_directory(name));
  }
  try {
    if (!names_a_file(name)) return make_scenario(name);
    if (j.is_object() && j.contains("parameters")) return make_loop(description_of_sidecar(j));
    return make_loop(j);
  } catch (const std::invalid_argument& e) {
    if (names_a_file(name)) throw InputError(name + ": " + e.what());
    throw InputError(e.what());
  }
}

/// --set key=value in order, except that type/model changes go first (they reset their section).
void apply_sets(Scenario& s, const std::vector<std::string>& sets) {
  std::vector<std::pair<std::string, std::string>> kv;
  for (const auto& a : sets) {
    auto item = key_value(a, "--set", "section.key=value");
    for (const auto& [k, v] : kv)
      if (k == item.first)
        throw InputError("--set " + k + ": given twice (" + v + " and " + item.second + "); drop one of them");
    kv.push_back(std::move(item));
  }
  {  // a key inside another (controller.lambda and controller.lambda.1)
    std::vector<std::pair<std::string, nlohmann::json>> changes;
    for (const auto& [k, v] : kv) changes.emplace_back(k, v);
    try {
      refuse_repeated_changes(changes);
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("--set ") + e.what());
    }
  }
  order_changes(kv);
  for (const auto& [key, value] : kv) {
    try {
      s.set(key, value);
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
  }
}

long long integer_arg(const std::string& text, const char* what, long long lo, long long hi, const std::string& range) {
  long long v = 0;
  const char* b = text.data();
  const char* e = b + text.size();
  if (b != e && *b == '+' && b + 1 != e && b[1] != '-') ++b;  // from_chars takes '-' but not '+'
  const auto [end, ec] = std::from_chars(b, e, v);
  if (b == e || ec == std::errc::invalid_argument || end != e)
    throw InputError(std::string(what) + ": expected an integer, got '" + text + "'");
  if (ec == std::errc::result_out_of_range || v < lo || v > hi)
    throw InputError(std::string(what) + " = " + text + ": must be an integer " + range);
  return v;
}

/// Refuses an output (the CSV or its sidecar) that is one of the run's input files: `run my.json
/// -o my.csv` would write the sidecar over the description being run, `--config c.json -o c.csv`
/// over the config.
void spare_inputs(const ScenarioCommands& cmd, const io::OutputTarget& target, const char* verb) {
  auto same = [](const std::string& a, const std::string& b) {
    std::error_code ec;
    return !a.empty() && !b.empty() && std::filesystem::equivalent(a, b, ec);
  };
  for (const auto& [out, what] : {std::pair<std::string, const char*>{target.csv, "the CSV"}, {target.sidecar, "its sidecar"}}) {
    if (names_a_file(cmd.name) && same(cmd.name, out))
      throw InputError("-o " + cmd.out + ": " + what + " " + out + " is the loop description being " + verb +
                       "; choose another output name");
    if (same(cmd.config, out))
      throw InputError("-o " + cmd.out + ": " + what + " " + out + " is the --config file; choose another output name");
  }
}

/// The keys of --set key=value, in order.
std::vector<std::string> set_keys(const std::vector<std::string>& sets) {
  std::vector<std::string> keys;
  for (const auto& a : sets) keys.push_back(key_value(a, "--set", "section.key=value").first);
  return keys;
}

/// Applies a config file: a flat object (options and parameter sections side by side) or a sidecar
/// of an earlier run ({"parameters": ..., "options": ...}), which reproduces that run.
RunOptions apply_config(const nlohmann::json& cfg, Scenario& s, std::vector<std::string>* option_keys) {
  if (!cfg.is_object()) throw InputError("--config: expected a JSON object at top level");
  if (cfg.contains("scenario") && cfg["scenario"] != s.name())
    throw InputError("--config: the file is for scenario " + cfg["scenario"].dump() + ", not '" + s.name() + "'");
  nlohmann::json params = nlohmann::json::object(), options = nlohmann::json::object();
  if (cfg.contains("parameters")) {
    params = cfg["parameters"];
    if (cfg.contains("options")) options = cfg["options"];
    options.erase("window_note");
    options.erase("saturation_note");
    // A sidecar of an earlier version records every option, also those its integrator did not use
    // (rtol of an RK4 run): they had no effect on that run, and asking for them now would be refused.
    if (options.is_object() && options.contains("integrator") && options["integrator"].is_string()) {
      const std::string integ = options["integrator"].get<std::string>();
      const bool sampled = options.contains("sample_time") && options["sample_time"].is_number() &&
                           options["sample_time"].get<double>() > 0.0;
      for (const auto& k : integrator_option_keys())
        if (!option_used_by(k, integ, sampled)) options.erase(k);
    }
  } else {
    for (auto it = cfg.begin(); it != cfg.end(); ++it) {
      if (it.key() == "scenario") continue;
      // An option at the top level and in "options" both: which one to use is not for us to guess.
      auto option = [&options](const std::string& key, const nlohmann::json& v) {
        if (options.contains(key))
          throw InputError("--config: " + key + " given twice, at the top level and in \"options\"; drop one of them");
        options[key] = v;
      };
      if (it.key() == "options" && it.value().is_object()) {
        for (auto jt = it.value().begin(); jt != it.value().end(); ++jt) option(jt.key(), jt.value());
        continue;
      }
      if (is_option_key(it.key())) {
        option(it.key(), it.value());
      } else {
        params[it.key()] = it.value();
        // "options.rtol" beside the run options: a change of the loop's options, asked for here
        if (option_keys && it.key().rfind("options.", 0) == 0) option_keys->push_back(it.key());
      }
    }
  }
  try {
    std::vector<std::pair<std::string, nlohmann::json>> changes;
    for (auto it = params.begin(); it != params.end(); ++it) changes.emplace_back(it.key(), it.value());
    refuse_repeated_changes(changes);
    s.update(params);
    return options_from_json(options, true);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--config: ") + e.what());
  }
}

/// "55:100", "55:" (to t_end), ":100".
void parse_window(const std::string& text, RunOptions& o) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) throw InputError("--window: expected T0:T1 (either may be empty), got '" + text + "'");
  try {
    const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
    if (!a.empty()) o.window_t0 = io::parse_number(a, "window");
    if (!b.empty()) o.window_t1 = io::parse_number(b, "window");
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
}

RunOptions options_given(const ScenarioCommands& cmd, const CLI::App& r) {
  const auto& a = cmd.args;
  RunOptions o;
  auto given = [&r](const char* flag) { return r.count(flag) > 0; };
  if (given("--t-end")) o.t_end = a.t_end;
  if (given("--rtol")) o.rtol = a.rtol;
  if (given("--atol")) o.atol = a.atol;
  if (given("--dt")) o.dt = a.dt;
  if (given("--dt-out")) o.dt_out = a.dt_out;
  if (given("--sample-time")) o.sample_time = a.sample_time;
  if (given("--max-step")) o.max_step = a.max_step;
  if (given("--max-steps"))
    o.max_steps = static_cast<long>(integer_arg(a.max_steps, "max_steps", 1, std::numeric_limits<long>::max(), "> 0"));
  if (given("--integrator")) o.integrator = a.integrator;
  if (given("--kernels")) o.kernels = a.kernels;
  if (given("--stick-slip")) o.stick_slip = a.stick_slip;
  if (given("--saturation")) o.saturation = a.saturation;
  if (given("--window")) parse_window(a.window, o);
  if (given("--atol-state")) {
    std::map<std::string, double> m;
    for (const auto& item : a.atol_states) {
      const auto [state, value] = key_value(item, "--atol-state", "NAME=VALUE (e.g. x2=1e-6)");
      if (m.count(state)) throw InputError("--atol-state: state '" + state + "' given twice");
      try {
        m[state] = io::parse_number(value, ("atol_states." + state).c_str());
      } catch (const std::invalid_argument& e) {
        throw InputError(e.what());
      }
    }
    o.atol_states = std::move(m);
  }
  return o;
}

void print_summary(const Scenario& s, const RunResult& r, double write_seconds, std::ostream& os) {
  const auto& m = r.metrics;
  char buf[768];
  std::snprintf(buf, sizeof buf,
                "%s: t_end = %g s, %s (%s), %ld steps, %ld RHS evaluations, %.3f s simulating, %.3f s writing\n"
                "  window [%g, %g]: IAE %.4g, RMS error %.4g, max |e| %.4g, chattering %.4g /s, "
                "saturated %.1f %%\n",
                s.name().c_str(), r.options["t_end"].get<double>(), r.solver["integrator"].get<std::string>().c_str(),
                r.solver["mode"].get<std::string>().c_str(), r.solver["steps"].get<long>(),
                r.solver["rhs_evals"].get<long>(), r.wall_seconds, write_seconds, m["window"][0].get<double>(),
                m["window"][1].get<double>(), m["iae"].get<double>(), m["rms_error"].get<double>(),
                m["max_abs_error"].get<double>(), m["chattering"].get<double>(),
                100.0 * m["saturated_fraction"].get<double>());
  os << buf;
  if (r.options.contains("window_note")) os << "  (" << r.options["window_note"].get<std::string>() << ")\n";
  if (r.options.contains("saturation_note")) os << "  (" << r.options["saturation_note"].get<std::string>() << ")\n";
  if (r.solver.contains("auto")) os << "  (" << r.solver["auto"]["note"].get<std::string>() << ")\n";
}

void print_describe(const nlohmann::json& d) {
  std::cout << d["name"].get<std::string>() << ": " << d["summary"].get<std::string>() << "\n";
  // In the order of the loop: plant, friction, controllers, schedule, signals.
  const auto& params = d["parameters"];
  std::vector<std::string> order{"plant", "friction"};
  for (auto it = params.begin(); it != params.end(); ++it)
    if (it.key() != "plant" && it.key() != "friction" && it.key() != "schedule" && it.key() != "reference" &&
        it.key() != "disturbance")
      order.push_back(it.key());
  for (const char* k : {"schedule", "reference", "disturbance"}) order.emplace_back(k);
  for (const auto& key : order) {
    if (!params.contains(key)) continue;
    std::cout << "\n[" << key << "]\n";
    for (const auto& p : params[key]) {
      const std::string unit = p["unit"].get<std::string>();
      // an absent limit (u_max, LuGre's vd) is inf in memory (null in JSON); the command line writes
      // it as it takes it
      const auto& pv = p["value"];
      const std::string value = pv.is_string()                                       ? pv.get<std::string>()
                                : pv.is_number_float() && std::isinf(pv.get<double>()) ? (pv.get<double>() > 0 ? "inf" : "-inf")
                                                                                       : pv.dump();
      std::printf("  %-16s = %-22s %-12s %-14s %s\n", p["name"].get<std::string>().c_str(), value.c_str(),
                  unit.empty() || unit == "-" ? "" : ("[" + unit + "]").c_str(), p["range"].get<std::string>().c_str(),
                  p["doc"].get<std::string>().c_str());
    }
  }
  std::cout << "\n[run defaults]\n";
  for (auto it = d["run_defaults"].begin(); it != d["run_defaults"].end(); ++it) {
    // no limit on the step: inf in memory, null in JSON; the command line writes it inf
    const auto& v = it.value();
    const bool no_limit = it.key() == "max_step" && (v.is_null() || (v.is_number_float() && std::isinf(v.get<double>())));
    std::printf("  %-16s = %s\n", it.key().c_str(), no_limit ? "inf (no limit)" : v.dump().c_str());
  }
  std::fflush(stdout);
}

std::vector<SweepResult> fc_run_sweep(const nlohmann::json& d, const std::vector<SweepRow>& rows, const RunOptions& o,
                                      int jobs, std::atomic<long>* done, int* threads) {
  return frictionctl::run_sweep(d, rows, o, jobs, done, nullptr, threads);
}

/// `frictionctl sweep`: the rows of fc.sweep as a numeric CSV (status 0 ok, 1 solver failed,
/// 2 invalid; the failures' reasons and the sweep's definition in the sidecar).
int run_sweep_command(const ScenarioCommands& cmd, Scenario& s) {
  RunOptions opt;
  std::vector<std::string> overridden = set_keys(cmd.sets);  // the loop's options this command changes
  if (!cmd.config.empty()) {
    opt = apply_config(read_json_file(cmd.config, "--config"), s, &overridden);
    apply_sets(s, cmd.sets);
  }
  opt.merge(options_given(cmd, *cmd.sweep));
  SweepSpec spec;
  SweepCondition cond;
  std::vector<SweepRow> rows;
  nlohmann::json desc;
  const int jobs = cmd.sweep->count("--jobs")
                       ? static_cast<int>(integer_arg(cmd.jobs, "jobs", 1, 1024, "in [1, 1024]"))
                       : static_cast<int>(std::min(1024u, std::max(1u, std::thread::hardware_concurrency())));
  try {
    s.validate();
    const RunSettings resolved = resolve_options(opt, s);
    (void)atol_state_indices(resolved.atol_states, s.state_names());
    check_option_overrides(overridden, opt, resolved);
    desc = loop_description(s);
    for (const auto& g : cmd.grids) {
      const auto [k, v] = key_value(g, "--grid", "key=spec");
      spec.grid.emplace_back(k, parse_grid(k, v));
    }
    for (const auto& d : cmd.draws) {
      const auto [k, v] = key_value(d, "--draw", "key=spec");
      spec.draws.push_back(parse_draw(k, v));
    }
    spec.n = static_cast<long>(integer_arg(cmd.n, "n", 1, 100000000, "in [1, 1e8]"));
    // The CSV holds the seed in a column of doubles, exact up to 2^53.
    spec.seed = static_cast<std::uint64_t>(
        integer_arg(cmd.seed, "seed", 0, 9007199254740992LL, "in [0, 2^53 = 9007199254740992] (the CSV's seed column holds doubles)"));
    if (!cmd.spec.empty()) cond = parse_condition(cmd.spec);
    rows = expand_sweep(desc, spec);
    check_varied_options(s, spec, opt);
    // a varied key that --set also sets: every row would replace the --set value
    std::vector<std::string> varied;
    for (const auto& g : spec.grid) varied.push_back(g.first);
    for (const auto& d : spec.draws) varied.push_back(d.key);
    for (const auto& v : varied)
      for (const auto& k : set_keys(cmd.sets))
        if (v == k || v.rfind(k + ".", 0) == 0 || k.rfind(v + ".", 0) == 0)
          throw InputError(v + ": varied by the sweep and set by --set " + k + ", which every row would replace; "
                           "drop one of them");
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  io::OutputTarget target;
  try {  // every output target is checked before computing anything
    target = io::output_target(cmd.out, true, /*with_sidecar=*/true);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  spare_inputs(cmd, target, "swept");
  std::atomic<long> done{0};
  const auto t0 = std::chrono::steady_clock::now();
  int threads = 0;
  auto fut = std::async(std::launch::async, [&] { return fc_run_sweep(desc, rows, opt, jobs, &done, &threads); });
  bool shown = false;
  while (fut.wait_for(std::chrono::seconds(1)) != std::future_status::ready) {
    if (cmd.quiet) continue;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const long k = done.load();
    const double rate = static_cast<double>(k) / std::max(el, 1e-9);
    std::fprintf(stderr, "\rsweep: %ld/%zu runs, %.1f runs/s, %.0f s to go   ", k, rows.size(), rate,
                 rate > 0 ? (static_cast<double>(rows.size()) - static_cast<double>(k)) / rate : 0.0);
    shown = true;
  }
  const std::vector<SweepResult> res = fut.get();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (shown) std::fprintf(stderr, "\n");

  const std::vector<std::string>& metrics = metric_names();
  std::vector<std::string> names{"index", "seed"};
  if (!rows.empty())
    for (const auto& kv : rows[0].values) names.push_back(kv.first);
  for (const char* c : {"status", "steps", "wall_seconds"}) names.emplace_back(c);
  for (const auto& m : metrics) names.push_back(m);
  if (!cmd.spec.empty()) names.emplace_back("passed");
  io::Trace table(names);
  nlohmann::json failures = nlohmann::json::array(), notes = nlohmann::json::array();
  long failed = 0, passed = 0;
  std::vector<double> row(names.size());
  for (const auto& r : res) {
    std::size_t j = 0;
    row[j++] = static_cast<double>(r.index);
    row[j++] = static_cast<double>(r.seed);
    for (const auto& kv : r.values) row[j++] = kv.second;
    row[j++] = r.status == "ok" ? 0.0 : r.status == "solver failed" ? 1.0 : 2.0;
    row[j++] = r.status == "ok" ? static_cast<double>(r.steps) : std::nan("");  // a failed run has no count
    row[j++] = r.wall_seconds;
    for (const auto& m : metrics)
      row[j++] = r.metrics.contains(m) && r.metrics[m].is_number() ? r.metrics[m].get<double>() : std::nan("");
    if (!cmd.spec.empty()) {
      const bool ok = r.status == "ok" && cond.holds(r.metrics);
      passed += ok ? 1 : 0;
      row[j++] = ok ? 1.0 : 0.0;
    }
    table.add_row(row.data());
    if (r.status != "ok") {
      ++failed;
      failures.push_back({{"index", r.index}, {"status", r.status}, {"error", r.error}});
    }
    if (!r.note.empty()) notes.push_back({{"index", r.index}, {"note", r.note}});
  }
  nlohmann::json grid = nlohmann::json::object(), draws = nlohmann::json::object();
  for (const auto& g : spec.grid) grid[g.first] = g.second;
  for (const auto& d : spec.draws) draws[d.key] = {{"kind", d.kind}, {"a", d.a}, {"b", d.b}};
  const nlohmann::json side = {{"sweep", {{"grid", grid}, {"draws", draws}, {"n", spec.n}, {"seed", spec.seed},
                                          {"jobs", jobs}, {"threads", threads},
                                          {"spec", cmd.spec.empty() ? nlohmann::json() : nlohmann::json(cmd.spec)},
                                          {"runs", rows.size()}}},
                               {"description", desc},
                               {"options", options_to_json(opt)},
                               {"status_codes", {{"0", "ok"}, {"1", "solver failed"}, {"2", "invalid"}}},
                               {"failures", failures},
                               {"notes", notes},
                               {"wall_seconds", wall},
                               {"frictionctl_version", io::version()},
                               {"sundials_version", io::sundials_version()},
                               {"columns", names}};
  io::write_output(target, table, target.sidecar.empty() ? std::string() : side.dump(2) + "\n");
  if (!cmd.quiet) {
    std::FILE* os = target.to_stdout() ? stderr : stdout;  // -o -: standard output is the CSV
    std::fprintf(os, "%s: %zu runs in %.2f s on %d threads, %ld failed", s.name().c_str(), res.size(), wall, jobs,
                 failed);
    if (!cmd.spec.empty()) std::fprintf(os, ", %ld of %zu pass '%s'", passed, res.size(), cmd.spec.c_str());
    std::fprintf(os, "\n");
    if (target.kind == io::OutputTarget::Kind::file)
      std::fprintf(os, "  wrote %s and %s\n", target.csv.c_str(), target.sidecar.c_str());
  }
  return 0;
}

}  // namespace

/// The loop and run options that `run` and `sweep` share.
void add_loop_options(CLI::App& r, ScenarioCommands& cmd, const char* what) {
  auto& a = cmd.args;
  r.add_option("name", cmd.name, what)->required();
  r.add_option("--t-end", a.t_end, "End time [s] (default: the loop's)");
  r.add_option("--set", cmd.sets,
               "Parameter override section.key=value (repeatable), e.g. controller.delta1=25,10 or friction.model=lugre")
      ->allow_extra_args(false);
  r.add_option("--config", cmd.config, "JSON file with parameters and options (a sidecar of an earlier run works)");
  r.add_option("--integrator", a.integrator, "auto (dopri5, and where dopri5 finds the loop stiff or fails, the whole run again under cvode, or rodas4 for a sampled loop), cvode (BDF, stiff loops), dop853 (explicit order 8, non-stiff loops), dopri5 (explicit order 5, non-stiff loops with kinks), rodas4 (Rosenbrock order 4, stiff loops, sampled ones above all) or rk4 (fixed step)");
  r.add_option("--rtol", a.rtol, "Relative tolerance of auto, cvode, dop853, dopri5 and rodas4 (refused with rk4)");
  r.add_option("--atol", a.atol, "Absolute tolerance of auto, cvode, dop853, dopri5 and rodas4 (refused with rk4)");
  r.add_option("--atol-state", a.atol_states,
               "Absolute tolerance of one plant state NAME=VALUE (repeatable; auto, cvode, dop853, dopri5, rodas4), e.g. x2=1e-6, "
               "used as given in place of atol")
      ->allow_extra_args(false);
  r.add_option("--dt", a.dt, "RK4 step [s] (at most dt_out; rk4 only)");
  r.add_option("--dt-out", a.dt_out, "Trace output spacing [s]");
  r.add_option("--sample-time", a.sample_time, "Controller sample time Ts [s]; 0 = continuous controller");
  r.add_option("--max-step", a.max_step, "Largest step [s] of auto, cvode, dop853, dopri5 and rodas4, > 0; inf = unlimited");
  r.add_option("--max-steps", a.max_steps, "Steps allowed per output interval (auto, cvode, dop853, dopri5, rodas4)");
  r.add_option("--kernels", a.kernels,
               "CVODE vector and dense-LU code: eigen (default) or sundials (the linked library's own); cvode, and auto on a continuous loop (where it runs cvode)");
  r.add_option("--stick-slip", a.stick_slip,
               "Stiction: band (Karnopp band, default), events (exact stick/slip by root finding) or band-events (the "
               "band's phases by root finding); the events need CVODE, DOP853, DOPRI5 or RODAS");
  r.add_option("--saturation", a.saturation,
               "Actuator limits: switch (by the sign of u_unsat - limit) or events (located crossings, Filippov "
               "sliding along a limit; CVODE, DOP853, DOPRI5 or RODAS); default: the loop's (events for maglev, else switch)");
  r.add_option("--window", a.window, "Metrics window T0:T1 [s] (either end may be left out), e.g. 55:100");
  r.add_flag("--quiet,-q", cmd.quiet, "Print nothing on success");
}

void add_scenario_commands(CLI::App& app, ScenarioCommands& cmd) {
  cmd.list = app.add_subcommand("list", "List the presets (the chapter's section 4) and the parts a loop can use");

  const char* what = "Preset name (see `frictionctl list`) or a loop description file (.json)";
  cmd.describe = app.add_subcommand("describe", "Every parameter of a loop: value, unit, allowed range");
  cmd.describe->add_option("name", cmd.name, what)->required();
  cmd.describe->add_option("--set", cmd.sets, "Parameter override section.key=value (repeatable)")->allow_extra_args(false);
  cmd.describe->add_flag("--json", cmd.json, "Print the description as JSON");

  cmd.make_new = app.add_subcommand("new", "Print a preset (or a description file) as a loop description to start from");
  cmd.make_new->add_option("name", cmd.name, what)->required();
  cmd.make_new->add_option("--set", cmd.sets, "Parameter override section.key=value (repeatable)")->allow_extra_args(false);

  cmd.run = app.add_subcommand("run", "Simulate a loop; write the trace as CSV with a JSON sidecar");
  add_loop_options(*cmd.run, cmd, what);
  auto* r = cmd.run;
  r->add_option("--out,-o", cmd.out,
                "Trace CSV file; the sidecar goes beside it as .json. '-': CSV to standard output, /dev/null: "
                "discard (neither writes a sidecar)");

  cmd.sweep = app.add_subcommand("sweep", "Run a loop over grids and random draws of its parameters; one CSV row per run");
  auto* w = cmd.sweep;
  add_loop_options(*w, cmd, what);
  w->add_option("--grid", cmd.grids, "Grid axis key=FROM:TO:N, key=log:FROM:TO:N or key=a,b,c (repeatable; their product)")
      ->allow_extra_args(false);
  w->add_option("--draw", cmd.draws,
                "Random parameter key=uniform:A:B | normal:MEAN:SD | lognormal:MEAN:SD | rel:F | relnormal:F (repeatable)")
      ->allow_extra_args(false);
  w->add_option("-n", cmd.n, "Runs per grid point (a Monte Carlo of n runs without --grid)");
  w->add_option("--seed", cmd.seed, "Seed of the draws, 0 to 2^53 (row i draws from the stream (seed, i))");
  w->add_option("--jobs,-j", cmd.jobs, "Worker threads, 1 to 1024 (default: all cores, at most 1024)");
  w->add_option("--spec", cmd.spec, "Pass/fail condition on a metric, e.g. 'max_abs_error < 0.01' (adds a column passed)");
  w->add_option("--out,-o", cmd.out, "Sweep CSV file (one row per run); the sidecar goes beside it as .json")->required();
}

int run_scenario_command(const ScenarioCommands& cmd) {
  if (cmd.list->parsed()) {
    for (const auto& n : scenario_names()) std::cout << n << "  " << make_scenario(n)->summary() << '\n';
    auto line = [](const char* what, const std::vector<std::string>& v) {
      std::cout << what;
      for (std::size_t i = 0; i < v.size(); ++i) std::cout << (i ? ", " : " ") << v[i];
      std::cout << '\n';
    };
    std::cout << '\n';
    line("plant types:", plant_types());
    line("friction models:", friction_models());
    line("controller types:", controller_types());
    line("signal terms:", signal_term_types());
    return 0;
  }
  std::unique_ptr<Scenario> s = load(cmd.name);
  apply_sets(*s, cmd.sets);
  if (cmd.describe->parsed() || cmd.make_new->parsed()) {
    try {  // a bad description is bad input here as in `run`
      s->validate();
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
  }
  if (cmd.describe->parsed()) {
    const nlohmann::json d = s->describe();
    if (cmd.json) {
      std::cout << d.dump(2) << '\n';
      return 0;
    }
    print_describe(d);
    return 0;
  }
  if (cmd.make_new->parsed()) {
    std::cout << loop_description(*s).dump(2) << '\n';
    return 0;
  }

  if (cmd.sweep->parsed()) return run_sweep_command(cmd, *s);

  // run. Precedence: the loop's defaults < config file < --set and the command-line options.
  RunOptions opt;
  std::vector<std::string> overridden = set_keys(cmd.sets);  // the loop's options this command changes
  if (!cmd.config.empty()) {
    opt = apply_config(read_json_file(cmd.config, "--config"), *s, &overridden);
    apply_sets(*s, cmd.sets);  // --set wins over the config's parameters
  }
  opt.merge(options_given(cmd, *cmd.run));
  RunSettings resolved;
  try {
    s->validate();
    resolved = resolve_options(opt, *s);
    check_option_overrides(overridden, opt, resolved);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  io::OutputTarget target;
  try {  // every output target is checked before computing anything
    target = io::output_target(cmd.out, cmd.run->count("--out") > 0, /*with_sidecar=*/true);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  spare_inputs(cmd, target, "run");
  RunResult res;
  try {
    // The run goes on a worker thread; this one reports progress on stderr once it takes more
    // than 2 s (simulated time, rate, expected end), unless -q.
    RunControl control;
    const auto t0 = std::chrono::steady_clock::now();
    auto fut = std::async(std::launch::async, [&] { return s->run(resolved, &control); });
    bool shown = false;
    while (fut.wait_for(std::chrono::milliseconds(250)) != std::future_status::ready) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (cmd.quiet || el < 2.0) continue;
      const double t = control.t.load(), rate = t / el;
      if (rate > 0)
        std::fprintf(stderr, "\r%s: t = %.4g of %.4g s, %.3g s/s, about %.0f s to go   ", s->name().c_str(), t,
                     resolved.t_end, rate, (resolved.t_end - t) / rate);
      else  // no output row reached yet: nothing to estimate from
        std::fprintf(stderr, "\r%s: t = %.4g of %.4g s, time to go not known yet   ", s->name().c_str(), t,
                     resolved.t_end);
      shown = true;
    }
    if (shown) std::fprintf(stderr, "\n");
    res = fut.get();  // SolverFailure propagates: exit 1, nothing final written
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());  // an option this loop cannot honour
  }
  const auto w0 = std::chrono::steady_clock::now();
  // CSV and sidecar are committed together: a failure leaves the previous pair as it was
  io::write_output(target, res.trace, target.sidecar.empty() ? std::string() : sidecar(*s, res).dump(2) + "\n");
  const double write_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  if (!cmd.quiet) {
    std::ostream& os = target.to_stdout() ? std::cerr : std::cout;  // -o -: standard output is the CSV
    print_summary(*s, res, write_seconds, os);
    if (target.kind == io::OutputTarget::Kind::file)
      os << "  wrote " << target.csv << " (" << res.trace.rows() << " rows) and " << target.sidecar << '\n';
  }
  return 0;
}

}  // namespace frictionctl::cli
