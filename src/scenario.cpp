#include "frictionctl/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <stdexcept>

#include "frictionctl/io/build_info.hpp"
#include "frictionctl/io/params_io.hpp"

namespace frictionctl {

namespace {
std::string num(double x) { return io::format_number(x); }
/// max_step as JSON: null for no limit (JSON has no inf).
nlohmann::json max_step_json(double h) { return std::isinf(h) && h > 0 ? nlohmann::json() : nlohmann::json(h); }
void require_range(bool ok, const char* what, double value, const std::string& range) {
  // inf and nan fail every range here; "inf: must be > 0" would read as a contradiction
  if (!ok)
    throw std::invalid_argument(std::string(what) + " = " + num(value) + ": must be " +
                                (std::isfinite(value) ? range : "finite and " + range));
}
}  // namespace

RunOptions& RunOptions::merge(const RunOptions& o) {
  auto take = [](auto& dst, const auto& src) {
    if (src) dst = src;
  };
  take(t_end, o.t_end);
  take(integrator, o.integrator);
  take(rtol, o.rtol);
  take(atol, o.atol);
  if (o.atol_states) {  // per state: a later source sets its states and keeps the others'
    if (!atol_states) atol_states.emplace();
    for (const auto& [state, a] : *o.atol_states) (*atol_states)[state] = a;
  }
  take(dt, o.dt);
  take(dt_out, o.dt_out);
  take(sample_time, o.sample_time);
  take(max_step, o.max_step);
  take(max_steps, o.max_steps);
  take(kernels, o.kernels);
  take(stick_slip, o.stick_slip);
  take(saturation, o.saturation);
  take(window_t0, o.window_t0);
  take(window_t1, o.window_t1);
  return *this;
}

namespace {
/// The run options only some integrators use; every other option is used by all of them.
enum class Users { adaptive, rk4, cvode };
struct IntegratorOption {
  const char* key;
  Users users;
};
constexpr IntegratorOption kIntegratorOptions[] = {
    {"rtol", Users::adaptive},      {"atol", Users::adaptive},      {"atol_states", Users::adaptive},
    {"max_step", Users::adaptive},  {"max_steps", Users::adaptive}, {"dt", Users::rk4},
    {"kernels", Users::cvode}};
}  // namespace

const std::vector<std::string>& integrator_option_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const auto& o : kIntegratorOptions) k.emplace_back(o.key);
    return k;
  }();
  return keys;
}

namespace {
constexpr const char* kAdaptiveIntegrators[] = {"auto", "cvode", "dop853", "dopri5", "rodas4"};
}  // namespace

const std::string& adaptive_integrators_text() {
  static const std::string text = [] {
    std::string t;
    const std::size_t n = std::size(kAdaptiveIntegrators);
    for (std::size_t i = 0; i < n; ++i) t += (i == 0 ? "" : i + 1 == n ? " or " : ", ") + std::string(kAdaptiveIntegrators[i]);
    return t;
  }();
  return text;
}

namespace {
bool known_integrator(const std::string& name) {
  return name == "rk4" || std::find(std::begin(kAdaptiveIntegrators), std::end(kAdaptiveIntegrators), name) !=
                              std::end(kAdaptiveIntegrators);
}
}  // namespace

bool option_used_by(const std::string& key, const std::string& integrator, bool sampled) {
  for (const auto& o : kIntegratorOptions) {
    if (key != o.key) continue;
    switch (o.users) {
      case Users::adaptive: return integrator != "rk4";
      case Users::rk4: return integrator == "rk4";
      // auto runs CVODE where a continuous loop is stiff; a sampled one gets RODAS there
      case Users::cvode: return integrator == "cvode" || (integrator == "auto" && !sampled);
    }
  }
  return true;
}

std::string unused_option_reason(const std::string& key, const std::string& integrator, bool sampled,
                                 const std::string& name) {
  std::string why, fix;
  const std::string adaptive = "use integrator = " + adaptive_integrators_text();
  if (key == "kernels") {
    why = integrator == "auto" && sampled
              ? "CVODE's vector and dense-LU code; a sampled integrator = auto run uses dopri5 or rodas4, never cvode"
              : "CVODE's vector and dense-LU code; integrator = " + integrator + " does not use it";
    fix = integrator == "auto" && sampled ? "use integrator = cvode, or drop " + name
                                          : "use integrator = cvode (or auto, on a continuous loop), or drop " + name;
  } else if (integrator == "rk4") {
    why = key == "max_step" ? "rk4 steps by dt"
                            : "rk4 takes fixed steps and has no " +
                                  std::string(key == "max_steps" ? "step budget" : "tolerances");
    fix = key == "max_step" ? "set dt for the RK4 step, or " + adaptive : adaptive + ", or drop " + name;
  } else {  // dt
    why = "the RK4 step; integrator = " + integrator + " chooses its own steps";
    fix = "use integrator = rk4, or max_step to bound the steps, or drop " + name;
  }
  const bool sampled_auto = key == "kernels" && integrator == "auto" && sampled;  // where sampled decides
  return why + " (the run's integrator: " + integrator + (sampled_auto ? ", sampled" : "") + "); " + fix;
}

std::pair<std::string, std::string> option_of_key(const std::string& key) {
  if (key.rfind("options.", 0) != 0) return {"", ""};
  const std::string rest = key.substr(8);
  const auto dot = rest.find('.');
  if (dot == std::string::npos) return {rest, ""};
  return {rest.substr(0, dot), rest.substr(dot + 1)};
}

nlohmann::json requested_value(const RunOptions& request, const std::string& option, const std::string& sub) {
  const nlohmann::json asked = options_to_json(request);
  if (!asked.contains(option)) return nullptr;
  const nlohmann::json& v = asked[option];
  if (sub.empty()) return v;
  if (v.is_object()) return v.contains(sub) ? v[sub] : nlohmann::json();
  if (v.is_array() && (sub == "0" || sub == "1")) return v[sub == "0" ? 0 : 1];  // an end of window
  return nullptr;
}

std::string option_value_text(const nlohmann::json& v) {
  return v.is_number() ? io::format_number(v.get<double>()) : io::detail::short_dump(v);
}

void check_option_overrides(const std::vector<std::string>& keys, const RunOptions& request,
                            const RunSettings& resolved) {
  const bool sampled = resolved.sample_time > 0.0;
  for (const auto& key : keys) {
    const auto [option, sub] = option_of_key(key);
    if (option.empty()) continue;
    if (!option_used_by(option, resolved.integrator, sampled))
      throw std::invalid_argument(key + ": " + unused_option_reason(option, resolved.integrator, sampled, key));
    const nlohmann::json v = requested_value(request, option, sub);
    if (!v.is_null())
      throw std::invalid_argument(key + ": the run option " + option + (sub.empty() ? "" : "." + sub) + " = " +
                                  option_value_text(v) + " is given too and would win; drop one of them");
  }
}

namespace {
/// Refuses an option asked for (set in the request) that the run's integrator would not use.
void refuse_unused(const RunOptions& request, const RunSettings& resolved) {
  const nlohmann::json asked = options_to_json(request);
  const bool sampled = resolved.sample_time > 0.0;
  for (const auto& key : integrator_option_keys())
    if (asked.contains(key) && !asked[key].empty() && !option_used_by(key, resolved.integrator, sampled))  // {} asks nothing
      throw std::invalid_argument(key + ": " + unused_option_reason(key, resolved.integrator, sampled, key));
}
}  // namespace

RunSettings resolve_options(const RunOptions& request, const Scenario& s) {
  return resolve_options(request, s.defaults());
}

RunSettings resolve_options(const RunOptions& request, const RunOptions& defaults) {
  RunOptions o = defaults;
  o.merge(request);
  auto need = [](const auto& v, const char* what) {
    if (!v) throw std::invalid_argument(std::string("run option '") + what + "' has no value and no default");
    return *v;
  };
  RunSettings r;
  r.t_end = need(o.t_end, "t_end");
  r.integrator = need(o.integrator, "integrator");
  r.rtol = need(o.rtol, "rtol");
  r.atol = need(o.atol, "atol");
  r.dt = need(o.dt, "dt");
  r.dt_out = need(o.dt_out, "dt_out");
  r.sample_time = need(o.sample_time, "sample_time");
  r.max_step = need(o.max_step, "max_step");
  r.max_steps = need(o.max_steps, "max_steps");
  r.atol_states = o.atol_states.value_or(std::map<std::string, double>{});
  r.kernels = o.kernels.value_or("eigen");
  r.stick_slip = o.stick_slip.value_or("band");
  r.saturation = o.saturation.value_or("switch");

  require_range(std::isfinite(r.t_end) && r.t_end > 0.0, "t_end", r.t_end, "> 0");
  require_range(r.t_end <= 1e7, "t_end", r.t_end, "in (0, 1e7]");
  if (!known_integrator(r.integrator)) {
    std::string names;
    for (const char* n : kAdaptiveIntegrators) names += std::string(n) + ", ";
    throw std::invalid_argument("integrator = '" + r.integrator + "': must be one of " + names + "rk4");
  }
  require_range(std::isfinite(r.rtol) && r.rtol >= 1e-14 && r.rtol < 1.0, "rtol", r.rtol, "in [1e-14, 1)");
  require_range(std::isfinite(r.atol) && r.atol > 0.0, "atol", r.atol, "> 0");
  require_range(r.atol < 1.0, "atol", r.atol, "in (0, 1)");
  for (const auto& [state, a] : r.atol_states) {
    const std::string what = "atol_states." + state;
    require_range(std::isfinite(a) && a > 0.0 && a < 1.0, what.c_str(), a, "in (0, 1)");
  }
  require_range(std::isfinite(r.dt_out) && r.dt_out > 0.0, "dt_out", r.dt_out, "> 0");
  require_range(r.dt_out <= r.t_end, "dt_out", r.dt_out, "in (0, t_end]");
  require_range(r.t_end / r.dt_out <= 1e8, "dt_out", r.dt_out, ">= t_end / 1e8 (at most 1e8 trace rows)");
  require_range(std::isfinite(r.dt) && r.dt > 0.0, "dt", r.dt, "> 0");
  if (r.integrator == "rk4")  // the step count matters only where the step is taken
    require_range(r.t_end / r.dt <= 1e10, "dt", r.dt, ">= t_end / 1e10 (at most 1e10 RK4 steps)");
  // an output interval's RK4 steps are counted in an int
  if (r.integrator == "rk4" && std::ceil(r.dt_out / r.dt - 1e-9) > 2147483647.0)
    throw std::invalid_argument("dt = " + num(r.dt) + ": must be >= dt_out / 2147483647 (at most 2^31 - 1 RK4 steps "
                                "in an output interval); raise dt or lower dt_out");
  if (r.integrator == "rk4" && r.dt > r.dt_out * (1.0 + 1e-12))
    throw std::invalid_argument("dt = " + num(r.dt) + ": must be <= dt_out = " + num(r.dt_out) +
                                " (every output time ends an RK4 step; raise dt_out or lower dt)");
  // The simulator treats times within 1e-10 max(1, t) of each other as one instant: a shorter
  // sample time would never advance the plant.
  const double tiny = 1e-9 * std::max(1.0, r.t_end);
  require_range(std::isfinite(r.sample_time) && r.sample_time >= 0.0 && r.sample_time <= r.t_end, "sample_time",
                r.sample_time, "0 (continuous) or in [" + num(tiny) + ", t_end]");
  require_range(r.sample_time == 0.0 || r.sample_time >= tiny, "sample_time", r.sample_time,
                "0 (continuous) or in [" + num(tiny) + ", t_end]");
  // inf (JSON null) is no limit; 0 is a step of nothing, not a way of saying "unlimited"
  if (!(r.max_step >= tiny))
    throw std::invalid_argument("max_step = " + num(r.max_step) + ": must be >= " + num(tiny) +
                                " (inf, or null in JSON: no limit)");
  if (r.max_steps < 1) throw std::invalid_argument("max_steps = " + std::to_string(r.max_steps) + ": must be > 0");
  if (r.kernels != "eigen" && r.kernels != "sundials")
    throw std::invalid_argument("kernels = '" + r.kernels + "': must be one of eigen, sundials");
  if (r.stick_slip != "band" && r.stick_slip != "events" && r.stick_slip != "band-events")
    throw std::invalid_argument("stick_slip = '" + r.stick_slip + "': must be one of band, events, band-events");
  if (r.stick_slip != "band" && r.integrator == "rk4")
    throw std::invalid_argument("stick_slip = '" + r.stick_slip +
                                "': needs integrator = " + adaptive_integrators_text() + " (root finding), got 'rk4'");
  if (r.stick_slip != "band" && r.sample_time > 0.0)
    throw std::invalid_argument("stick_slip = '" + r.stick_slip +
                                "': needs a continuous controller (sample_time = 0), got " + num(r.sample_time));
  if (r.saturation != "switch" && r.saturation != "events")
    throw std::invalid_argument("saturation = '" + r.saturation + "': must be one of switch, events");
  // The loop's own events (its description's options, e.g. the maglev preset's), which are its
  // defaults, give way to switch where this run cannot use them, and say so; events asked for as a
  // run option are used or refused.
  if (r.saturation == "events" && !request.saturation && (r.integrator == "rk4" || r.sample_time > 0.0)) {
    r.saturation_note = "the loop's saturation = events needs a continuous CVODE, DOP853, DOPRI5 or RODAS run (root finding); this " +
                        (r.sample_time > 0.0 ? std::string("sampled") : r.integrator) + " run uses switch";
    r.saturation = "switch";
  }
  if (r.saturation == "events" && r.integrator == "rk4")
    throw std::invalid_argument(
        "saturation = 'events': needs integrator = " + adaptive_integrators_text() + " (root finding), got 'rk4'");
  if (r.saturation == "events" && r.sample_time > 0.0)
    throw std::invalid_argument("saturation = 'events': needs a continuous controller (sample_time = 0), got " +
                                num(r.sample_time) + "; a sampled law holds u for a whole sample");

  refuse_unused(request, r);

  // Metrics window: what the user asked for must fit the run; a default that does not fit t_end
  // (e.g. a preset's window starting at its hand-over, in a shorter run) widens to the whole run,
  // and says so in the result.
  const bool asked0 = request.window_t0.has_value(), asked1 = request.window_t1.has_value();
  r.window_t0 = o.window_t0.value_or(0.0);
  r.window_t1 = o.window_t1.value_or(r.t_end);
  if (!asked1 && r.window_t1 > r.t_end) {
    r.window_note = "the default window end " + num(r.window_t1) + " is beyond t_end = " + num(r.t_end) +
                    "; metrics up to t_end";
    r.window_t1 = r.t_end;
  }
  if (!asked0 && r.window_t0 >= r.window_t1) {
    r.window_note += (r.window_note.empty() ? "" : "; ") + std::string("the default window start ") +
                     num(r.window_t0) + " is not before " + num(r.window_t1) + "; metrics over the whole run";
    r.window_t0 = 0.0;
  }
  const std::string wtext = "[" + num(r.window_t0) + ", " + num(r.window_t1) + "]";
  if (!(std::isfinite(r.window_t0) && std::isfinite(r.window_t1) && r.window_t0 >= 0.0 && r.window_t0 < r.window_t1 &&
        r.window_t1 <= r.t_end * (1.0 + 1e-12)))
    throw std::invalid_argument("window = " + wtext + ": must be [t0, t1] with 0 <= t0 < t1 <= t_end = " +
                                num(r.t_end));
  return r;
}

std::vector<std::pair<std::size_t, double>> atol_state_indices(const std::map<std::string, double>& atol_states,
                                                               const std::vector<std::string>& names) {
  std::vector<std::pair<std::size_t, double>> out;
  for (const auto& [state, a] : atol_states) {
    const auto it = state.empty() ? names.end() : std::find(names.begin(), names.end(), state);
    if (it == names.end()) {
      std::string known;
      for (const auto& n : names)
        if (!n.empty()) known += (known.empty() ? "" : ", ") + n;
      throw std::invalid_argument(state.empty() ? "atol_states: a state name is empty; the states are " + known
                                                : "atol_states." + state +
                                                      ": not a state of this plant; its states are " + known);
    }
    out.emplace_back(static_cast<std::size_t>(it - names.begin()), a);
  }
  return out;
}

nlohmann::json options_to_json(const RunSettings& o) {
  nlohmann::json j = {{"t_end", o.t_end},   {"integrator", o.integrator}, {"rtol", o.rtol},
                      {"atol", o.atol},     {"dt", o.dt},                 {"dt_out", o.dt_out},
                      {"sample_time", o.sample_time}, {"max_step", max_step_json(o.max_step)}, {"max_steps", o.max_steps},
                      {"kernels", o.kernels},   {"stick_slip", o.stick_slip},
                      {"saturation", o.saturation}, {"window", {o.window_t0, o.window_t1}}};
  if (!o.atol_states.empty()) j["atol_states"] = o.atol_states;
  for (const auto& k : integrator_option_keys())
    if (!option_used_by(k, o.integrator, o.sample_time > 0.0)) j.erase(k);
  if (!o.window_note.empty()) j["window_note"] = o.window_note;
  if (!o.saturation_note.empty()) j["saturation_note"] = o.saturation_note;
  return j;
}

nlohmann::json options_to_json(const RunOptions& o) {
  nlohmann::json j = nlohmann::json::object();
  auto put = [&j](const char* k, const auto& v) {
    if (v) j[k] = *v;
  };
  put("t_end", o.t_end);
  put("integrator", o.integrator);
  put("rtol", o.rtol);
  put("atol", o.atol);
  put("atol_states", o.atol_states);
  put("dt", o.dt);
  put("dt_out", o.dt_out);
  put("sample_time", o.sample_time);
  put("max_step", o.max_step);  // inf in memory (given: a conflict to report), null when dumped
  put("max_steps", o.max_steps);
  put("kernels", o.kernels);
  put("stick_slip", o.stick_slip);
  put("saturation", o.saturation);
  if (o.window_t0 || o.window_t1)
    j["window"] = {o.window_t0 ? nlohmann::json(*o.window_t0) : nlohmann::json(),
                   o.window_t1 ? nlohmann::json(*o.window_t1) : nlohmann::json()};
  return j;
}

const std::vector<std::string>& option_keys() {
  static const std::vector<std::string> keys{"t_end",    "integrator", "rtol",      "atol",       "atol_states", "dt",
                                             "dt_out",   "sample_time", "max_step", "max_steps",  "kernels",
                                             "stick_slip", "saturation", "saturation_note", "window", "window_note"};
  return keys;
}

RunOptions options_from_json(const nlohmann::json& obj, bool strict) {
  if (!obj.is_object()) throw std::invalid_argument("options: expected a JSON object, got " + io::detail::short_dump(obj));
  RunOptions o;
  auto number = [&obj](const char* key, std::optional<double>& out) {
    if (!obj.contains(key)) return;
    const auto& v = obj[key];
    if (!v.is_number()) throw std::invalid_argument(std::string(key) + ": expected a number, got " + io::detail::short_dump(v));
    out = v.get<double>();
  };
  number("t_end", o.t_end);
  number("rtol", o.rtol);
  number("atol", o.atol);
  number("dt", o.dt);
  number("dt_out", o.dt_out);
  if (obj.contains("atol_states")) {
    const auto& v = obj["atol_states"];
    if (!v.is_object())
      throw std::invalid_argument("atol_states: expected an object of state names and tolerances, e.g. {\"x2\": 1e-6}, got " +
                                  io::detail::short_dump(v));
    std::map<std::string, double> m;
    for (auto it = v.begin(); it != v.end(); ++it) {
      if (!it.value().is_number())
        throw std::invalid_argument("atol_states." + it.key() + ": expected a number, got " +
                                    io::detail::short_dump(it.value()));
      m[it.key()] = it.value().get<double>();
    }
    o.atol_states = std::move(m);
  }
  number("sample_time", o.sample_time);
  if (obj.contains("max_step") && obj["max_step"].is_null())  // no limit
    o.max_step = std::numeric_limits<double>::infinity();
  else
    number("max_step", o.max_step);
  if (obj.contains("max_steps")) {
    const auto& v = obj["max_steps"];
    // an integral float (a sweep's grid values are floats) is the same integer
    const bool integral = v.is_number_integer() || (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>());
    if (!integral || std::abs(v.get<double>()) > 9e18)
      throw std::invalid_argument("max_steps: expected an integer, got " + io::detail::short_dump(v));
    o.max_steps = v.is_number_integer() ? v.get<long>() : static_cast<long>(v.get<double>());
  }
  auto text = [&obj](const char* key, const char* allowed, std::optional<std::string>& out) {
    if (!obj.contains(key)) return;
    if (!obj[key].is_string())
      throw std::invalid_argument(std::string(key) + ": expected " + allowed + ", got " + io::detail::short_dump(obj[key]));
    out = obj[key].get<std::string>();
  };
  text("integrator", "\"auto\", \"cvode\", \"dop853\", \"dopri5\", \"rodas4\" or \"rk4\"", o.integrator);
  text("kernels", "\"eigen\" or \"sundials\"", o.kernels);
  text("stick_slip", "\"band\", \"events\" or \"band-events\"", o.stick_slip);
  text("saturation", "\"switch\" or \"events\"", o.saturation);
  if (obj.contains("window")) {
    const auto& w = obj["window"];
    const bool ok = w.is_array() && w.size() == 2 && (w[0].is_number() || w[0].is_null()) &&
                    (w[1].is_number() || w[1].is_null());
    if (!ok) throw std::invalid_argument("window: expected [t0, t1] (numbers; null for a default), got " + io::detail::short_dump(w));
    if (w[0].is_number()) o.window_t0 = w[0].get<double>();
    if (w[1].is_number()) o.window_t1 = w[1].get<double>();
  }
  if (strict) {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      const auto& keys = option_keys();
      if (std::find(keys.begin(), keys.end(), it.key()) == keys.end()) {
        const std::string guess = io::closest_match(it.key(), keys);
        throw std::invalid_argument("unknown run option '" + it.key() + "'" +
                                    (guess.empty() ? std::string() : " (did you mean '" + guess + "'?)"));
      }
    }
  }
  return o;
}

nlohmann::json sidecar(const Scenario& s, const RunResult& r) {
  return {{"scenario", s.name()},
          {"summary", s.summary()},
          {"frictionctl_version", io::version()},
          {"sundials_version", io::sundials_version()},
          {"parameters", s.params()},
          {"options", r.options},
          {"solver", r.solver},
          {"metrics", r.metrics},
          {"columns", r.trace.names()},
          {"rows", r.trace.rows()}};
}

}  // namespace frictionctl
