// Sweeps: expansion of grids and draws into runs, and the thread pool that runs them.
#include "frictionctl/sim/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <random>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "frictionctl/io/params_io.hpp"
#include "frictionctl/sim/loop.hpp"

namespace frictionctl {

namespace {

[[noreturn]] void fail(const std::string& msg) { throw std::invalid_argument(msg); }

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto k = s.find(sep, start);
    out.push_back(s.substr(start, k == std::string::npos ? std::string::npos : k - start));
    if (k == std::string::npos) return out;
    start = k + 1;
  }
}

double number(const std::string& text, const std::string& what) {
  const double v = io::parse_number(text, what);
  if (!std::isfinite(v)) fail(what + " = " + text + ": must be finite");
  return v;
}

}  // namespace

std::vector<double> parse_grid(const std::string& key, const std::string& text) {
  const std::string what = "grid " + key;
  const auto p = split(text, ':');
  std::vector<double> v;
  if (p.size() == 1) {
    for (const auto& item : split(text, ',')) v.push_back(number(item, what));
  } else {
    const bool log = p[0] == "log";
    if ((log && p.size() != 4) || (!log && p.size() != 3))
      fail(what + ": expected FROM:TO:N, log:FROM:TO:N or a list a,b,c, got '" + text + "'");
    const double a = number(p[log ? 1 : 0], what), b = number(p[log ? 2 : 1], what);
    const double nn = number(p[log ? 3 : 2], what);
    if (!(nn >= 1 && nn <= 1e6 && nn == std::floor(nn))) fail(what + ": N = " + p[log ? 3 : 2] + ": must be an integer in [1, 1e6]");
    const auto n = static_cast<long>(nn);
    if (log && !(a > 0 && b > 0)) fail(what + ": a log grid needs FROM > 0 and TO > 0");
    for (long i = 0; i < n; ++i) {
      const double s = n == 1 ? 0.0 : static_cast<double>(i) / static_cast<double>(n - 1);
      v.push_back(log ? std::exp(std::log(a) + s * (std::log(b) - std::log(a))) : a + s * (b - a));
    }
  }
  if (v.empty()) fail(what + ": no values");
  return v;
}

SweepDraw parse_draw(const std::string& key, const std::string& text) {
  const std::string what = "draw " + key;
  const auto p = split(text, ':');
  SweepDraw d;
  d.key = key;
  d.kind = p[0];
  if (d.kind == "uniform" || d.kind == "normal" || d.kind == "lognormal") {
    if (p.size() != 3) fail(what + ": expected " + d.kind + ":A:B, got '" + text + "'");
    d.a = number(p[1], what);
    d.b = number(p[2], what);
    if (d.kind == "uniform" && !(d.b > d.a)) fail(what + ": uniform:A:B needs B > A");
    if (d.kind != "uniform" && !(d.b >= 0)) fail(what + ": the standard deviation must be >= 0");
  } else if (d.kind == "rel" || d.kind == "relnormal") {
    if (p.size() != 2) fail(what + ": expected " + d.kind + ":F (e.g. rel:0.2 for +-20 %), got '" + text + "'");
    d.a = number(p[1], what);
    if (!(d.a >= 0)) fail(what + ": F must be >= 0");
  } else {
    fail(what + ": unknown distribution '" + d.kind + "'; known: uniform, normal, lognormal, rel, relnormal");
  }
  return d;
}

std::vector<SweepRow> expand_sweep(const nlohmann::json& base_description, const SweepSpec& spec) {
  if (spec.n < 1 || spec.n > 100000000) fail("n = " + std::to_string(spec.n) + ": must be in [1, 1e8]");
  const nlohmann::json desc = loop_description(*make_loop(base_description));
  auto base_value = [&](const std::string& key) {
    const nlohmann::json v = description_value(desc, key);
    if (!v.is_number()) fail(key + ": a sweep varies numbers; this parameter is " + v.dump());
    return v.get<double>();
  };
  std::vector<double> base;
  std::vector<std::string> seen;
  auto once = [&seen](const std::string& key) {
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) fail(key + ": varied twice (in the grid or the draws)");
    seen.push_back(key);
  };
  for (const auto& [key, values] : spec.grid) {
    once(key);
    (void)base_value(key);
  }
  for (const auto& d : spec.draws) once(d.key);
  for (const auto& d : spec.draws) {
    base.push_back(base_value(d.key));
    if ((d.kind == "rel" || d.kind == "relnormal") && !std::isfinite(base.back()))
      fail("draw " + d.key + ": " + d.kind + ":F scales the loop's own value, which is " + io::format_number(base.back()) +
           " (no limit), so every row would be too; use uniform:A:B or lognormal:MEAN:SD");
    if ((d.kind == "rel" || d.kind == "relnormal") && d.a > 0 && base.back() == 0.0)
      fail("draw " + d.key + ": " + d.kind + ":F scales the loop's own value, which is 0, so every row would be 0; "
           "use uniform:A:B or normal:MEAN:SD");
  }
  long points = 1;
  for (const auto& [key, values] : spec.grid) {
    points *= static_cast<long>(values.size());
    if (points > 100000000) fail("grid: more than 1e8 points");
  }
  if (points * spec.n > 100000000) fail("sweep: more than 1e8 runs");
  std::vector<SweepRow> rows;
  rows.reserve(static_cast<std::size_t>(points * spec.n));
  for (long g = 0; g < points; ++g) {
    std::vector<std::pair<std::string, double>> at;
    long rest = g;
    for (auto it = spec.grid.rbegin(); it != spec.grid.rend(); ++it) {  // the last axis fastest
      const long m = static_cast<long>(it->second.size());
      at.emplace_back(it->first, it->second[static_cast<std::size_t>(rest % m)]);
      rest /= m;
    }
    std::reverse(at.begin(), at.end());
    for (long k = 0; k < spec.n; ++k) {
      SweepRow r;
      r.index = static_cast<long>(rows.size());
      r.seed = spec.seed;
      r.values = at;
      // Row i draws from its own stream (seed, i): the same whatever n, the grid or the job count.
      std::seed_seq seq{static_cast<std::uint32_t>(spec.seed), static_cast<std::uint32_t>(spec.seed >> 32),
                        static_cast<std::uint32_t>(r.index), static_cast<std::uint32_t>(static_cast<std::uint64_t>(r.index) >> 32)};
      std::mt19937_64 rng(seq);
      for (std::size_t j = 0; j < spec.draws.size(); ++j) {
        const SweepDraw& d = spec.draws[j];
        double v = 0.0;
        if (d.kind == "uniform") v = std::uniform_real_distribution<double>(d.a, d.b)(rng);
        else if (d.kind == "normal") v = d.b > 0 ? std::normal_distribution<double>(d.a, d.b)(rng) : d.a;
        else if (d.kind == "lognormal") v = d.b > 0 ? std::lognormal_distribution<double>(d.a, d.b)(rng) : std::exp(d.a);
        else if (d.kind == "rel") v = base[j] * (1.0 + (d.a > 0 ? std::uniform_real_distribution<double>(-d.a, d.a)(rng) : 0.0));
        else v = base[j] * (1.0 + (d.a > 0 ? std::normal_distribution<double>(0.0, d.a)(rng) : 0.0));
        r.values.emplace_back(d.key, v);
      }
      rows.push_back(std::move(r));
    }
  }
  return rows;
}

void check_varied_options(const Scenario& base, const SweepSpec& spec, const RunOptions& options) {
  const RunSettings resolved = resolve_options(options, base);
  const std::string& integrator = resolved.integrator;
  const bool sampled = resolved.sample_time > 0.0;
  auto check = [&](const std::string& what, const std::string& key) {
    const auto [option, sub] = option_of_key(key);
    if (option.empty()) return;
    if (!option_used_by(option, integrator, sampled))
      fail(what + " " + key + ": varies " + option + ", which this sweep's runs do not use: " +
           unused_option_reason(option, integrator, sampled, key));
    const nlohmann::json v = requested_value(options, option, sub);
    if (!v.is_null())
      fail(what + " " + key + ": the run option " + option + (sub.empty() ? "" : "." + sub) + " = " +
           option_value_text(v) + " is set for the whole sweep and overrides the value of every row; drop one of them");
  };
  for (const auto& g : spec.grid) check("grid", g.first);
  for (const auto& d : spec.draws) check("draw", d.key);
}

const std::vector<std::string>& metric_names() {
  static const std::vector<std::string> names{"iae",           "ise",           "itae",           "rms_error",
                                              "max_abs_error", "chattering",    "control_energy", "saturated_fraction"};
  return names;
}

SweepCondition parse_condition(const std::string& text) {
  SweepCondition c;
  static const char* ops[] = {"<=", ">=", "<", ">"};
  for (const char* op : ops) {
    const auto k = text.find(op);
    if (k == std::string::npos) continue;
    auto trim = [](std::string s) {
      s.erase(0, s.find_first_not_of(" "));
      s.erase(s.find_last_not_of(" ") + 1);
      return s;
    };
    c.metric = trim(text.substr(0, k));
    c.op = op;
    c.value = number(trim(text.substr(k + std::string(op).size())), "spec");
    if (c.metric.empty()) break;
    const auto& known = metric_names();
    if (std::find(known.begin(), known.end(), c.metric) == known.end()) {
      std::string list;
      for (const auto& m : known) list += (list.empty() ? "" : ", ") + m;
      fail("spec: unknown metric '" + c.metric + "'; known: " + list);
    }
    return c;
  }
  fail("spec: expected METRIC < VALUE (or <=, >, >=), e.g. 'max_abs_error < 0.01', got '" + text + "'");
}

bool SweepCondition::holds(const nlohmann::json& metrics) const {
  if (!metrics.contains(metric) || !metrics[metric].is_number()) return false;
  const double m = metrics[metric].get<double>();
  if (op == "<") return m < value;
  if (op == "<=") return m <= value;
  if (op == ">") return m > value;
  return m >= value;
}

std::vector<SweepResult> run_sweep(const nlohmann::json& base_description, const std::vector<SweepRow>& rows,
                                   const RunOptions& options, int jobs, std::atomic<long>* done,
                                   const std::atomic<bool>* stop, int* threads_used) {
  if (jobs < 1 || jobs > 1024) fail("jobs = " + std::to_string(jobs) + ": must be in [1, 1024]");
  std::vector<SweepResult> out(rows.size());
  std::vector<char> finished(rows.size(), 0);
  // The base loop, checked once; every row starts from a copy of it. A base that does not build
  // makes every row "invalid" with its reason, as building it per row would.
  std::unique_ptr<Scenario> base;
  try {
    base = make_loop(base_description);
  } catch (const std::exception&) {
  }
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    while (!(stop && stop->load())) {
      const std::size_t i = next.fetch_add(1);
      if (i >= rows.size()) return;
      const SweepRow& row = rows[i];
      SweepResult& r = out[i];
      r.index = row.index;
      r.seed = row.seed;
      r.values = row.values;
      const auto t0 = std::chrono::steady_clock::now();
      try {
        auto s = base ? copy_loop(*base) : make_loop(base_description);
        for (const auto& [key, v] : row.values) s->update(nlohmann::json{{key, v}});
        s->validate();
        RunControl control;
        control.keep_trace = false;  // the row keeps the metrics: only the window's outputs are computed
        const RunResult res = s->run(resolve_options(options, *s), &control);
        r.status = "ok";
        r.metrics = res.metrics;
        r.steps = res.solver.value("steps", 0L);
        for (const char* k : {"window_note", "saturation_note"})
          if (res.options.contains(k)) r.note += (r.note.empty() ? "" : "; ") + res.options[k].get<std::string>();
        if (res.solver.contains("auto"))  // which integrator integrator = auto ran, and why
          r.note += (r.note.empty() ? "" : "; ") + res.solver["auto"]["note"].get<std::string>();
      } catch (const SolverFailure& e) {
        r.status = "solver failed";
        r.error = e.what();
      } catch (const std::exception& e) {
        r.status = "invalid";
        r.error = e.what();
      }
      r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      finished[i] = 1;
      if (done) done->fetch_add(1);
    }
  };
  const int n = std::max(1, std::min<int>(jobs, static_cast<int>(rows.size())));
  std::vector<std::thread> pool;
  try {
    for (int k = 1; k < n; ++k) pool.emplace_back(worker);
  } catch (const std::system_error& e) {  // no more threads: finish with the ones there are
    if (pool.empty()) throw std::runtime_error(std::string("sweep: cannot start worker threads: ") + e.what());
  }
  if (threads_used) *threads_used = static_cast<int>(pool.size()) + 1;
  worker();
  for (auto& t : pool) t.join();
  std::vector<SweepResult> kept;
  kept.reserve(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (finished[i]) kept.push_back(std::move(out[i]));
  return kept;
}

nlohmann::json to_json(const SweepRow& r) {
  nlohmann::json v = nlohmann::json::array();
  for (const auto& [k, x] : r.values) v.push_back({k, x});
  return {{"index", r.index}, {"seed", r.seed}, {"values", v}};
}

SweepRow sweep_row_from_json(const nlohmann::json& j) {
  SweepRow r;
  r.index = j.at("index").get<long>();
  r.seed = j.at("seed").get<std::uint64_t>();
  for (const auto& kv : j.at("values")) r.values.emplace_back(kv.at(0).get<std::string>(), kv.at(1).get<double>());
  return r;
}

nlohmann::json to_json(const SweepResult& r) {
  nlohmann::json v = nlohmann::json::object();
  for (const auto& [k, x] : r.values) v[k] = x;
  return {{"index", r.index}, {"seed", r.seed},   {"values", v},         {"status", r.status},
          {"error", r.error}, {"note", r.note},   {"metrics", r.metrics}, {"steps", r.steps},
          {"wall_seconds", r.wall_seconds}};
}

}  // namespace frictionctl
