// Loop descriptions: a closed loop as one JSON value (plant, friction, controllers, schedule,
// reference, disturbance, run options), normalised and validated here, run by the compiled
// PlantRunners of loop_run_*.cpp. The chapter's four scenarios are presets of it (presets.cpp).
#include <algorithm>
#include <cmath>
#include <cctype>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <stdexcept>

#include "frictionctl/control/cascade.hpp"
#include "frictionctl/control/null_controller.hpp"
#include "frictionctl/control/pid.hpp"
#include "frictionctl/control/super_twisting.hpp"
#include "frictionctl/control/twisting.hpp"
#include "frictionctl/friction.hpp"
#include "frictionctl/io/output.hpp"
#include "frictionctl/io/params_io.hpp"
#include "frictionctl/io/trace.hpp"
#include "frictionctl/plants/coulomb_mass.hpp"
#include "frictionctl/plants/induction_motor.hpp"
#include "frictionctl/plants/maglev.hpp"
#include "frictionctl/plants/pendulum.hpp"
#include "frictionctl/sim/loop.hpp"
#include "frictionctl/sim/loop_run.hpp"
#include "presets.hpp"

namespace frictionctl {

namespace loop_detail {

std::vector<std::string> state_names(int nx, int n_plant, int nz) {
  std::vector<std::string> names;
  for (int i = 0; i < n_plant; ++i) names.push_back("x" + std::to_string(i + 1));
  if (nz == 1) names.emplace_back("z");
  else
    for (int i = 0; i < nz; ++i) names.push_back("z" + std::to_string(i + 1));
  names.resize(static_cast<std::size_t>(nx));
  return names;
}

}  // namespace loop_detail

namespace {

using nlohmann::json;
using loop_detail::Runner;

std::string num(double x) { return io::format_number(x); }
[[noreturn]] void fail(const std::string& msg) { throw std::invalid_argument(msg); }

std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

// ---- parameter types and the registries -------------------------------------------------------

using loop_detail::ModelRunner;
using loop_detail::ParamType;
using loop_detail::param_type;

std::vector<ParamType>& friction_registry() {
  static std::vector<ParamType> t{
      param_type<CoulombParams<double>>("coulomb", "Coulomb with viscous term and stiction (Karnopp band or exact events)"),
      param_type<DahlParams<double>>("dahl", "Dahl's first-order bristle model, eq. (2)"),
      param_type<StribeckParams<double>>("stribeck", "static Stribeck curve with viscous term, eq. (3)"),
      param_type<LuGreParams<double>>("lugre", "LuGre bristle model, eq. (4)/(22)-(23)"),
      param_type<StickSlipParams<double>>("stick-slip", "the composite stick-slip law, eq. (5)-(6)"),
      param_type<ElastoPlasticParams<double>>("elasto-plastic",
                                              "LuGre's bristle, purely elastic below z_ba (Dupont et al. 2002): no drift"),
      param_type<MaxwellSlipN<double>::Params>("maxwell-slip",
                                               "n elasto-slide elements (Lampaert et al. 2003): rate-independent "
                                               "hysteresis with return-point memory"),
      param_type<GmsN<double>::Params>("gms",
                                       "generalized Maxwell-slip (Al-Bender et al. 2005): Stribeck sliding, "
                                       "non-local memory in pre-sliding, frictional lag"),
  };
  return t;
}
const std::vector<ParamType>& friction_types() { return friction_registry(); }

template <int N>
const std::vector<ParamType>& controller_types_n() {
  static const std::vector<ParamType> t{
      param_type<CascadeParams<double, N>>("ihosmc", "recursive IHOSMC cascade with uncertainty observers, one loop per chain state"),
      param_type<TwistingParams<double>>("twisting", "twisting law u = -r1 sign(e) - r2 sign(e')"),
      param_type<SuperTwistingParams<double>>("super-twisting", "super-twisting on s = e' + c e"),
      param_type<PidParams<double>>("pid", "PID with anti-windup"),
      param_type<NullParams<double>>("none", "u = 0 (control off)"),
  };
  return t;
}
const std::vector<ParamType>& controller_types_for(int n_chain) {
  return n_chain == 3 ? controller_types_n<3>() : controller_types_n<2>();
}

const std::vector<ParamType>& signal_types() {
  using namespace signal_terms;
  static const std::vector<ParamType> t{
      param_type<Sines>(Sines::type, Sines::summary),          param_type<Constant>(Constant::type, Constant::summary),
      param_type<Step>(Step::type, Step::summary),             param_type<Ramp>(Ramp::type, Ramp::summary),
      param_type<Chirp>(Chirp::type, Chirp::summary),          param_type<Table>(Table::type, Table::summary),
  };
  return t;
}

using PlantType = PlantInfo;

/// The "chained" plant's runner: its f and g are Python callables, which a description cannot
/// hold, so a description alone (the CLI, a sweep's worker) cannot run it.
[[noreturn]] void chained_needs_python() {
  fail("plant.type = 'chained': its f(x, d) and g(x) are Python callables, which a description cannot hold; run "
       "it from Python with the plant: fc.simulate(fc.Loop(plant=fc.ChainedPlant(f, g, n, j), ...))");
}
RunResult chained_run(const json&, const RunSettings&, RunControl*) { chained_needs_python(); }
double chained_rhs_seconds(const json&, long, RunSettings) { chained_needs_python(); }
std::vector<std::string> chained_state_names(const json& desc) {
  const int n = desc.at("plant").at("n").get<int>();
  return loop_detail::state_names(n, n, 0);
}

std::vector<PlantInfo>& plant_registry() {
  static std::vector<PlantInfo> t{
      {param_type<CoulombMassParams<double>>("coulomb-mass", "mass on a spring with friction, eq. (18)"), 2, false,
       "coulomb", "", loop_detail::coulomb_mass_runners(), {}},
      {param_type<PendulumParams<double>>("pendulum", "pendulum with viscous and Coulomb friction, eq. (20)"), 2, true,
       "", "viscous v_s x2 + Coulomb p_s sign(x2) torque, part of eq. (20) (plant.v_s, plant.p_s)", {},
       loop_detail::pendulum_runner()},
      {param_type<InductionMotorParams<double>>("induction-motor", "field-oriented induction motor, eq. (21)"), 3, true,
       "lugre", "", loop_detail::induction_motor_runners(), {}},
      {param_type<MaglevParams<double>>("maglev", "superconducting levitation with hysteresis, eq. (25)-(26)"), 2, false,
       "", "the hysteretic levitation force of eq. (26) (plant.F0, mu1, mu2, eps)", {}, loop_detail::maglev_runner()},
      {param_type<loop_detail::ChainedSection>(
           "chained", "the chained form of eq. (7) with f(x, d) and g(x) in Python (fc.ChainedPlant; Python only)"),
       2, false, "", "whatever f(x, d) contains (the plant's Python drift terms)", {},
       Runner{&chained_run, &chained_rhs_seconds, &chained_state_names}, "j"},
  };
  return t;
}
const std::vector<PlantInfo>& plant_types_table() { return plant_registry(); }

template <typename T>
std::vector<std::string> names_of(const std::vector<T>& table) {
  std::vector<std::string> n;
  for (const auto& e : table) {
    if constexpr (std::is_same_v<T, PlantType>)
      n.push_back(e.params.name);
    else
      n.push_back(e.name);
  }
  return n;
}

const ParamType& find_type(const std::vector<ParamType>& table, const std::string& name, const std::string& what) {
  for (const auto& e : table)
    if (e.name == name) return e;
  const std::string guess = io::closest_match(name, names_of(table));
  fail(what + " = '" + name + "': unknown" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
       "; known: " + join(names_of(table)));
}

/// The length of a plant's chain: its type's, or the value of the parameter that sets it.
int chain_of(const PlantType& p, const json& plant_section) {
  if (p.chain_param.empty()) return p.n_chain;
  const auto it = plant_section.find(p.chain_param);
  return it != plant_section.end() && it->is_number_integer() ? it->get<int>() : p.n_chain;
}

const PlantType& find_plant(const std::string& name) {
  for (const auto& e : plant_types_table())
    if (e.params.name == name) return e;
  const std::string guess = io::closest_match(name, names_of(plant_types_table()));
  fail("plant.type = '" + name + "': unknown" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
       "; known: " + join(names_of(plant_types_table())));
}

// ---- the description ------------------------------------------------------------------------

const std::set<std::string>& reserved_keys() {
  static const std::set<std::string> k{"name", "summary", "plant", "friction", "schedule",
                                       "reference", "disturbance", "sensors", "differentiator", "compensation",
                                       "options"};
  return k;
}

std::string type_key(const std::string& section) {
  return section == "friction" || section == "compensation" ? "model" : "type";
}

/// The string at obj[key], or "" when absent or not a string (normalize_typed reports that).
std::string string_at(const json& obj, const char* key) {
  return obj.is_object() && obj.contains(key) && obj[key].is_string() ? obj[key].get<std::string>() : std::string();
}

/// A list index of a dotted name ("schedule.1.t"): digits only, at most 9 of them.
bool parse_index(const std::string& p, std::size_t& k) {
  if (p.empty() || p.size() > 9 || !std::all_of(p.begin(), p.end(), [](unsigned char c) { return std::isdigit(c); }))
    return false;
  k = static_cast<std::size_t>(std::stoul(p));
  return true;
}

/// A typed section {"type": T, ...fields}: the type checked, the fields completed and validated.
json normalize_typed(const json& in, const std::string& section, const std::vector<ParamType>& table,
                     const std::string& what, const char* default_type = nullptr) {
  const std::string key = type_key(section);
  if (!in.is_object()) fail(section + ": expected an object {\"" + key + "\": ..., parameters}, got " + io::detail::short_dump(in));
  std::string type;
  if (in.contains(key)) {
    if (!in[key].is_string()) fail(section + "." + key + ": expected a string, got " + io::detail::short_dump(in[key]));
    type = in[key].get<std::string>();
  } else if (default_type) {
    type = default_type;
  } else {
    fail(section + ": no '" + key + "' (" + what + ": one of " + join(names_of(table)) + ")");
  }
  const ParamType& t = find_type(table, type, section + "." + key);
  json values = in;
  values.erase(key);
  json out = t.normalize(values, section + ".");
  out[key] = type;
  return out;
}

/// Signal terms: one object, or an array of them (their sum). A table may name a CSV file
/// (`"file": "path.csv"`, columns t and a second one), read here: the description keeps the data.
json normalize_term(const json& in, const std::string& prefix) {
  json term = in;
  if (string_at(term, "type") == "table" && term.contains("file")) {
    if (!term["file"].is_string()) fail(prefix + "file: expected a path, got " + io::detail::short_dump(term["file"]));
    const std::string path = term["file"].get<std::string>();
    io::Trace tr;
    try {
      tr = io::read_csv(path);
    } catch (const std::exception& e) {
      fail(prefix + "file: " + e.what());
    }
    if (tr.cols() != 2)
      fail(prefix + "file: '" + path + "' has " + std::to_string(tr.cols()) +
           " columns: a table needs two (t and the value)");
    std::size_t it = 0;
    for (std::size_t j = 0; j < tr.cols(); ++j)
      if (tr.names()[j] == "t") it = j;
    const std::size_t iy = it == 0 ? 1 : 0;
    term.erase("file");
    term["t"] = tr.column(it);
    term["y"] = tr.column(iy);
  }
  // A sines term without phases has them all zero (the docs' default), as many as amplitudes.
  if (string_at(term, "type") == "sines" && !term.contains("phase") && term.contains("amplitude") &&
      term["amplitude"].is_array())
    term["phase"] = std::vector<double>(term["amplitude"].size(), 0.0);
  const std::string sec = prefix.substr(0, prefix.size() - 1);
  return normalize_typed(term, sec, signal_types(), "signal term");
}

json normalize_signal(const json& in, const std::string& section) {
  if (in.is_array()) {
    if (in.empty()) fail(section + ": an empty sum; give at least one term (e.g. {\"type\": \"constant\", \"value\": 0})");
    json out = json::array();
    for (std::size_t k = 0; k < in.size(); ++k) out.push_back(normalize_term(in[k], section + "." + std::to_string(k) + "."));
    return out;
  }
  return normalize_term(in, section + ".");
}

json normalize_unchecked(const json& in);

/// The loop's "differentiator" section: the channel and Levant's differentiator's parameters.
struct DifferentiatorSection {
  int channel = 1;
  DifferentiatorParams<double> p{};
  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::closed("channel", "-", "measured channel differentiated (y1 = 1); the next `order` channels get its estimates",
                    1, kMaxDifferentiatorOrder),
      s.channel);
    DifferentiatorParams<double>::fields(s.p, f);
  }
  ParamError validate() const noexcept {
    const ParamError e = check_fields(*this);
    return e.ok() ? p.validate() : e;
  }
};

std::vector<std::string> channel_names(int n_chain) {
  std::vector<std::string> c;
  for (int i = 1; i <= n_chain; ++i) c.push_back("y" + std::to_string(i));
  return c;
}

/// {"y1": {sensor fields}, ...}: a sensor per measured channel; giving counts_per_unit turns the
/// quantiser on unless quantize says otherwise.
json normalize_sensors(const json& in, int n_chain) {
  const auto chans = channel_names(n_chain);
  if (!in.is_object() || in.empty())
    fail("sensors: expected {\"y1\": {\"counts_per_unit\": ..., \"noise_sd\": ..., \"delay\": ...}, ...} for channels " +
         join(chans) + ", got " + io::detail::short_dump(in));
  json out = json::object();
  for (auto it = in.begin(); it != in.end(); ++it) {
    if (std::find(chans.begin(), chans.end(), it.key()) == chans.end()) {
      const std::string guess = io::closest_match(it.key(), chans);
      fail("sensors." + it.key() + ": no such channel" + (guess.empty() ? "" : " (did you mean 'sensors." + guess + "'?)") +
           "; the plant's measured chain is " + join(chans));
    }
    json v = it.value();
    if (!v.is_object()) fail("sensors." + it.key() + ": expected an object of sensor parameters, got " + io::detail::short_dump(v));
    if (v.contains("counts_per_unit") && !v.contains("quantize")) v["quantize"] = true;
    out[it.key()] = loop_detail::normalize_as<SensorParams<double>>(v, "sensors." + it.key() + ".");
  }
  return out;
}

json normalize_differentiator(const json& in, int n_chain) {
  if (!in.is_object()) fail("differentiator: expected {\"channel\": 1, \"order\": 1, \"L\": ...}, got " + io::detail::short_dump(in));
  json out = loop_detail::normalize_as<DifferentiatorSection>(in, "differentiator.");
  const int c = out["channel"].get<int>(), k = out["order"].get<int>();
  if (c >= n_chain)
    fail("differentiator.channel = " + std::to_string(c) + ": must be <= " + std::to_string(n_chain - 1) +
         " (a channel with a derivative channel after it in this plant's chain y1..y" + std::to_string(n_chain) + ")");
  if (c + k > n_chain)
    fail("differentiator.order = " + std::to_string(k) + ": channel y" + std::to_string(c) + " has " +
         std::to_string(n_chain - c) + " channel(s) after it in this plant's chain of " + std::to_string(n_chain) +
         " (order must be <= " + std::to_string(n_chain - c) + ")");
  return out;
}

/// The feed-forward's own fields besides the friction model's.
struct CompensationFields {
  double inertia = 1.0;
  double band = 0.0;
  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::positive("inertia", "kg | kg m^2", "nominal mass or inertia the friction force acts on"), s.inertia);
    f(field::nonneg("band", "velocity unit", "the feed-forward is linear through 0 inside |v| < band (0: the model's own jump)"),
      s.band);
  }
  ParamError validate() const noexcept { return check_fields(*this); }
};

/// {"model": NAME, model parameters, "inertia", "band"}: a friction model's steady force at the
/// measured velocity, fed forward through the cascade (docs/control.md).
json normalize_compensation(const json& in) {
  if (!in.is_object() || !in.contains("model") || !in["model"].is_string())
    fail("compensation: expected {\"model\": one of " + join(names_of(friction_types())) +
         ", its parameters, \"inertia\": ..., \"band\": ...}, got " + io::detail::short_dump(in));
  const std::string model = in["model"].get<std::string>();
  const ParamType& t = find_type(friction_types(), model, "compensation.model");
  json own = json::object(), values = in;
  values.erase("model");
  for (const char* k : {"inertia", "band"})
    if (values.contains(k)) {
      own[k] = values[k];
      values.erase(k);
    }
  json out = t.normalize(values, "compensation.");
  const json fields = loop_detail::normalize_as<CompensationFields>(own, "compensation.");
  for (auto it = fields.begin(); it != fields.end(); ++it) out[it.key()] = it.value();
  out["model"] = model;
  return out;
}

/// Checks and completes a description; throws std::invalid_argument naming the field (a JSON
/// library error on a value of an unexpected kind is reported as one too).
json normalize(const json& in) {
  try {
    return normalize_unchecked(in);
  } catch (const json::exception& e) {
    std::string what = e.what();
    const auto k = what.find("] ");
    fail("loop description: " + (k == std::string::npos ? what : what.substr(k + 2)));
  }
}

json normalize_unchecked(const json& in) {
  if (!in.is_object()) fail("loop description: expected a JSON object, got " + io::detail::short_dump(in));
  json out = json::object();
  for (const char* k : {"name", "summary"}) {
    if (!in.contains(k)) continue;
    if (!in[k].is_string()) fail(std::string(k) + ": expected a string, got " + io::detail::short_dump(in[k]));
    out[k] = in[k];
  }
  // plant
  if (!in.contains("plant")) fail("plant: missing (one of " + join(names_of(plant_types_table())) + ")");
  {
    const json& p = in["plant"];
    if (!p.is_object() || !p.contains("type") || !p["type"].is_string())
      fail("plant: expected an object with \"type\" (one of " + join(names_of(plant_types_table())) + "), got " +
           io::detail::short_dump(p));
  }
  const PlantType& plant = find_plant(in["plant"]["type"].get<std::string>());
  out["plant"] = normalize_typed(in["plant"], "plant", {plant.params}, "plant type");
  const int n_chain = chain_of(plant, out["plant"]);
  // friction
  if (!plant.default_friction.empty()) {
    out["friction"] = normalize_typed(in.contains("friction") ? in["friction"] : json::object(), "friction",
                                      friction_types(), "friction model", plant.default_friction.c_str());
  } else if (in.contains("friction")) {
    const json& f = in["friction"];
    const std::string model = f.is_object() && f.contains("model") && f["model"].is_string() ? f["model"].get<std::string>() : "";
    if (!(model == "builtin" && f.size() == 1))
      fail("friction: plant '" + plant.params.name + "' has its friction in its own equations (" +
           plant.builtin_friction + "); only {\"model\": \"builtin\"} applies");
  }
  // controllers
  const auto& ctypes = controller_types_for(n_chain);
  std::vector<std::string> sections;
  for (auto it = in.begin(); it != in.end(); ++it) {
    if (reserved_keys().count(it.key())) continue;
    const std::string& name = it.key();
    if (name == "none") fail("'none' is the name of the built-in off controller; pick another section name");
    if (!it.value().is_object() || !it.value().contains("type")) {
      const std::string guess = io::closest_match(name, {reserved_keys().begin(), reserved_keys().end()});
      fail("unknown section '" + name + "'" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
           "; a controller section needs \"type\": one of " + join(names_of(ctypes)));
    }
    try {
      out[name] = normalize_typed(it.value(), name, ctypes, "controller type");
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      if (string_at(it.value(), "type") == "ihosmc" && msg.find("expected an array of") != std::string::npos)
        fail(msg + " (plant '" + plant.params.name + "' has a chain of " + std::to_string(n_chain) +
             " states: an ihosmc cascade has one loop per state)");
      throw;
    }
    sections.push_back(name);
  }
  // schedule
  json sched = json::array();
  if (!in.contains("schedule")) {
    if (sections.size() > 1)
      fail("schedule: missing, with several controller sections (" + join(sections) +
           "): say when each drives, e.g. [{\"t\": 0, \"controller\": \"" + sections[0] + "\"}, {\"t\": 10, \"controller\": \"" +
           sections[1] + "\"}]");
    sched.push_back({{"t", 0.0}, {"controller", sections.empty() ? "none" : sections[0]}, {"bumpless", true}});
  } else {
    const json& s = in["schedule"];
    if (!s.is_array() || s.empty())
      fail("schedule: expected a list of stages [{\"t\": 0, \"controller\": NAME}, ...], got " + io::detail::short_dump(s));
    std::set<std::string> used;
    for (std::size_t k = 0; k < s.size(); ++k) {
      const std::string pre = "schedule." + std::to_string(k) + ".";
      const json& st = s[k];
      if (!st.is_object()) fail(pre.substr(0, pre.size() - 1) + ": expected {\"t\", \"controller\", \"bumpless\"}, got " + io::detail::short_dump(st));
      for (auto it = st.begin(); it != st.end(); ++it)
        if (it.key() != "t" && it.key() != "controller" && it.key() != "bumpless") {
          const std::string guess = io::closest_match(it.key(), {"t", "controller", "bumpless"});
          fail("unknown parameter '" + pre + it.key() + "'" + (guess.empty() ? "" : " (did you mean '" + pre + guess + "'?)"));
        }
      if (!st.contains("t") || !st["t"].is_number()) fail(pre + "t: expected the stage's start time [s]");
      const double t = st["t"].get<double>();
      if (!std::isfinite(t) || t < 0.0) fail(pre + "t = " + num(t) + ": must be >= 0");
      if (k == 0 && t != 0.0) fail(pre + "t = " + num(t) + ": the first stage must start at 0");
      if (k > 0 && !(t > sched[k - 1]["t"].get<double>()))
        fail(pre + "t = " + num(t) + ": must be > schedule." + std::to_string(k - 1) + ".t = " +
             num(sched[k - 1]["t"].get<double>()) + " (stages in order of time)");
      if (!st.contains("controller") || !st["controller"].is_string())
        fail(pre + "controller: expected the name of a controller section or \"none\"");
      const std::string c = st["controller"].get<std::string>();
      if (c != "none" && !out.contains(c)) {
        const std::string guess = io::closest_match(c, sections);
        fail(pre + "controller = '" + c + "': no such controller section" +
             (guess.empty() ? "" : " (did you mean '" + guess + "'?)") + "; sections: " +
             (sections.empty() ? std::string("none") : join(sections)));
      }
      bool bumpless = true;
      if (st.contains("bumpless")) {
        if (!st["bumpless"].is_boolean()) fail(pre + "bumpless: expected true or false, got " + io::detail::short_dump(st["bumpless"]));
        bumpless = st["bumpless"].get<bool>();
      }
      used.insert(c);
      sched.push_back({{"t", t}, {"controller", c}, {"bumpless", bumpless}});
    }
    for (const auto& name : sections)
      if (!used.count(name)) fail(name + ": controller section not used by the schedule");
  }
  out["schedule"] = sched;
  // signals
  for (const char* sig : {"reference", "disturbance"})
    out[sig] = normalize_signal(in.contains(sig) ? in[sig] : json{{"type", "constant"}, {"value", 0.0}}, sig);
  // firmware: sensors per channel, the differentiator
  if (in.contains("sensors")) out["sensors"] = normalize_sensors(in["sensors"], n_chain);
  if (in.contains("differentiator")) out["differentiator"] = normalize_differentiator(in["differentiator"], n_chain);
  if (out.contains("sensors") && out.contains("differentiator")) {
    const int c = out["differentiator"]["channel"].get<int>(), k = out["differentiator"]["order"].get<int>();
    for (int i = c + 1; i <= c + k; ++i)
      if (out["sensors"].contains("y" + std::to_string(i)))
        fail("sensors.y" + std::to_string(i) + ": channel y" + std::to_string(i) + " is supplied by the differentiator on y" +
             std::to_string(c) + " (differentiator.order = " + std::to_string(k) + "); a sensor there would be unused");
  }
  if (in.contains("compensation")) {
    out["compensation"] = normalize_compensation(in["compensation"]);
    for (std::size_t k = 0; k < out["schedule"].size(); ++k) {
      const std::string c = out["schedule"][k]["controller"].get<std::string>();
      if (c != "none" && out[c]["type"] != "ihosmc")
        fail("compensation: the friction feed-forward acts through the IHOSMC cascade's loops; schedule." +
             std::to_string(k) + " runs '" + c + "' (type " + out[c]["type"].get<std::string>() + ")");
    }
  }
  // options
  if (in.contains("options")) {
    try {
      out["options"] = options_to_json(options_from_json(in["options"], true));
    } catch (const std::invalid_argument& e) {
      // "options.t_end = -1: must be > 0"; an unknown one as --set names it: "unknown run option
      // 'options.tend' (did you mean 'options.t_end'?)"
      std::string msg = e.what();
      const std::string unknown = "unknown run option '";
      if (msg.rfind(unknown, 0) == 0) {
        msg.insert(unknown.size(), "options.");
        const auto guess = msg.find("(did you mean '");
        if (guess != std::string::npos) msg.insert(guess + 15, "options.");
        fail(msg);
      }
      fail("options." + msg);
    }
  }
  return out;
}

/// Generic run defaults of a description that does not set them.
RunOptions generic_defaults() {
  RunOptions o;
  o.t_end = 10.0;
  o.integrator = "cvode";
  o.rtol = 1e-6;
  o.atol = 1e-8;
  o.dt = 1e-4;
  o.dt_out = 0.01;
  o.sample_time = 0.0;
  o.max_step = std::numeric_limits<double>::infinity();  // no limit
  o.max_steps = 100000;
  o.kernels = "eigen";
  o.stick_slip = "band";
  o.saturation = "switch";
  return o;
}

const PlantType& plant_of(const json& desc) { return find_plant(desc.at("plant").at("type").get<std::string>()); }

Runner runner_for(const json& desc) {
  const PlantType& p = plant_of(desc);
  if (p.default_friction.empty()) return p.builtin_runner;
  const std::string model = desc.at("friction").at("model").get<std::string>();
  for (const auto& r : p.runners)
    if (model == r.model) return r.runner;
  fail("friction.model = '" + model + "': not compiled for plant '" + p.params.name + "'");
}

// ---- dotted access ----------------------------------------------------------------------------

std::vector<std::string> split_dots(const std::string& s) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const auto dot = s.find('.', start);
    parts.push_back(s.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

void collect_keys(const json& v, const std::string& prefix, std::vector<std::string>& out) {
  if (v.is_object()) {
    for (auto it = v.begin(); it != v.end(); ++it) collect_keys(it.value(), prefix + it.key() + ".", out);
  } else if (v.is_array() && !v.empty() && v[0].is_object()) {
    for (std::size_t k = 0; k < v.size(); ++k) collect_keys(v[k], prefix + std::to_string(k) + ".", out);
  } else {
    out.push_back(prefix.substr(0, prefix.size() - 1));
  }
}

[[noreturn]] void unknown_key(const json& desc, const std::string& dotted) {
  std::vector<std::string> keys;
  collect_keys(desc, "", keys);
  keys.erase(std::remove_if(keys.begin(), keys.end(),
                            [](const std::string& k) { return k.rfind("name", 0) == 0 || k.rfind("summary", 0) == 0; }),
             keys.end());
  std::string msg = "unknown parameter '" + dotted + "'";
  const std::string guess = io::closest_match(dotted, keys);
  if (!guess.empty()) {
    msg += " (did you mean '" + guess + "'?)";
  } else {
    std::vector<std::string> secs;
    for (auto it = desc.begin(); it != desc.end(); ++it)
      if (it.key() != "name" && it.key() != "summary") secs.push_back(it.key());
    msg += "; sections: " + join(secs, " ");
  }
  throw io::UnknownKey(msg, keys);
}

/// The JSON value at a dotted path, or nullptr.
const json* find_path(const json& desc, const std::vector<std::string>& parts) {
  const json* v = &desc;
  for (const auto& p : parts) {
    if (v->is_object()) {
      if (!v->contains(p)) return nullptr;
      v = &(*v)[p];
    } else if (v->is_array()) {
      std::size_t k = 0;
      if (!parse_index(p, k)) return nullptr;
      if (k >= v->size()) return nullptr;
      v = &(*v)[k];
    } else {
      return nullptr;
    }
  }
  return v;
}

/// The defaults of a typed section after a type change (the section's table chosen by its place).
json section_defaults(const json& desc, const std::vector<std::string>& parts, const std::string& type) {
  const std::string& sec = parts[0];
  const std::string key = type_key(sec);
  json d;
  if (sec == "plant") d = find_plant(type).params.defaults();
  else if (sec == "friction") d = find_type(friction_types(), type, "friction.model").defaults();
  else if (sec == "reference" || sec == "disturbance") d = find_type(signal_types(), type, sec + ".type").defaults();
  else if (sec == "compensation") {  // a new model: its defaults, the feed-forward's own fields kept
    d = find_type(friction_types(), type, "compensation.model").defaults();
    for (const char* k : {"inertia", "band"})
      if (desc.contains(sec) && desc[sec].contains(k)) d[k] = desc[sec][k];
  }
  else d = find_type(controller_types_for(chain_of(plant_of(desc), desc.at("plant"))), type, sec + ".type").defaults();
  d[key] = type;
  return d;
}

/// Sets one value without validating the whole (several sets may pass through invalid states, as
/// delta1 before delta2): the path must exist (or append to a list); a new "type"/"model" replaces
/// its section by that type's defaults. normalize() checks the result.
json with_value(const json& desc, const std::string& dotted, const json& value) {
  const auto parts = split_dots(dotted);
  json out = desc;
  if (parts.size() == 1) {
    const std::string& sec = parts[0];
    const bool new_controller = value.is_object() && value.contains("type") && !desc.contains(sec);
    if (sec == "name" || sec == "summary" || reserved_keys().count(sec) || desc.contains(sec) || new_controller) {
      // A whole section (or a new controller section), of the JSON kind its place needs, so that a
      // later dotted set can walk it.
      const bool ok = (sec == "name" || sec == "summary")       ? value.is_string()
                      : sec == "schedule"                       ? value.is_array()
                      : (sec == "reference" || sec == "disturbance") ? (value.is_object() || value.is_array())
                                                                : value.is_object();
      if (!ok)
        fail(sec + ": expected " +
             std::string(sec == "name" || sec == "summary" ? "a string"
                         : sec == "schedule"               ? "a list of stages"
                         : sec == "reference" || sec == "disturbance" ? "a signal term or a list of terms"
                                                                      : "an object") +
             ", got " + io::detail::short_dump(value));
      out[sec] = value;
      return out;
    }
    if (value.is_object() && value.begin() != value.end()) unknown_key(desc, dotted + "." + value.begin().key());
    unknown_key(desc, dotted);
  }
  const json* parent = find_path(desc, {parts.begin(), parts.end() - 1});
  const std::string& leaf = parts.back();
  const bool type_change = parent && parent->is_object() && (leaf == "type" || leaf == "model") && parent->contains(leaf);
  if (type_change && (*parent)[leaf] == value) return desc;  // the same type: nothing to reset
  if (!parent && parts[0] == "friction" && desc.contains("plant")) {
    const PlantType& pt = plant_of(desc);
    if (pt.default_friction.empty())
      fail(dotted + ": plant '" + pt.params.name + "' has its friction in its own equations (" + pt.builtin_friction +
           "); no friction model applies");
  }
  if (parts.size() == 2 && parts[0] == "options") {  // a run option the loop does not set yet
    const auto& keys = option_keys();
    if (std::find(keys.begin(), keys.end(), leaf) == keys.end() || leaf == "window_note" || leaf == "saturation_note") {
      const std::string guess = io::closest_match(leaf, keys);
      throw io::UnknownKey("unknown run option '" + dotted + "'" + (guess.empty() ? "" : " (did you mean 'options." + guess + "'?)"),
                           keys);
    }
    json out2 = desc;
    out2["options"][leaf] = value;
    return out2;
  }
  if (!parent || !(parent->is_object() && parent->contains(leaf)) ) {
    if (!(parent && parent->is_array())) unknown_key(desc, dotted);
  }
  // Walk to the parent in the copy.
  json* p = &out;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    std::size_t k = 0;
    p = p->is_array() ? (parse_index(parts[i], k) ? &(*p)[k] : nullptr) : &(*p)[parts[i]];
    if (!p) unknown_key(desc, dotted);
  }
  if (p->is_array()) {
    std::size_t k = 0;
    if (!parse_index(leaf, k)) unknown_key(desc, dotted);
    if (k > p->size()) unknown_key(desc, dotted);
    if (k == p->size()) p->push_back(value);  // append a stage or a signal term
    else (*p)[k] = value;
    return out;
  }
  if (type_change) {
    if (!value.is_string()) fail(dotted + ": expected a string, got " + io::detail::short_dump(value));
    *p = section_defaults(desc, parts, value.get<std::string>());
    if (parts.size() == 2 && parts[0] == "plant") {
      const PlantType& np = find_plant(value.get<std::string>());
      if (np.default_friction.empty()) out.erase("friction");
      else if (!out.contains("friction")) out["friction"] = section_defaults(out, {"friction"}, np.default_friction);
    }
  } else {
    (*p)[leaf] = value;
  }
  return out;
}

/// Command-line text as the JSON type of the value it replaces ("25,10" for an array...).
json text_value(const json& desc, const std::string& dotted, const std::string& text) {
  const json* cur = find_path(desc, split_dots(dotted));
  // A numeric run option the loop leaves unset, or sets to null (max_step: no limit), is a number.
  static const std::set<std::string> number_options{"t_end", "rtol", "atol", "dt", "dt_out", "sample_time",
                                                    "max_step", "max_steps"};
  const auto path = split_dots(dotted);
  if ((!cur || cur->is_null()) && path.size() == 2 && path[0] == "options" && number_options.count(path[1]))
    return io::parse_number(text, dotted);
  // a parameter at an infinity it admits (u_max: no limit) is written null, or "inf" from Python
  if (cur && (cur->is_null() || *cur == "inf" || *cur == "+inf" || *cur == "-inf")) return io::parse_number(text, dotted);
  if (!cur || cur->is_string()) return text;
  if (cur->is_boolean()) return io::parse_bool(text, dotted);
  if (cur->is_number_integer()) {  // an integer field (an order, a delay, a seed) stays one
    const double v = io::parse_number(text, dotted);
    if (!(v == std::floor(v)) || std::abs(v) > 9.0e15) fail(dotted + " = " + text + ": expected an integer");
    return static_cast<long long>(v);
  }
  if (cur->is_number()) return io::parse_number(text, dotted);
  if (cur->is_array()) {
    std::string body = text;
    const bool bracketed = !body.empty() && body.front() == '[' && body.back() == ']';
    // One number for a controller's per-loop array (a field of a section that is not a reserved
    // one) is every loop's value, as in a file or in Python; elsewhere (a signal's list of terms)
    // it is a list of one, as "[x]" is everywhere.
    const auto parts = split_dots(dotted);
    const bool per_loop = parts.size() == 2 && !reserved_keys().count(parts[0]) && cur->size() > 1;
    if (per_loop && !bracketed && !body.empty() && body.find(',') == std::string::npos)
      return io::parse_number(body, dotted);
    if (bracketed) body = body.substr(1, body.size() - 2);
    json a = json::array();
    if (body.empty()) return a;
    std::size_t start = 0;
    while (start <= body.size()) {
      const std::size_t comma = body.find(',', start);
      a.push_back(io::parse_number(body.substr(start, comma == std::string::npos ? std::string::npos : comma - start), dotted));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    return a;
  }
  return text;
}

// ---- describe -------------------------------------------------------------------------------

/// Units of a friction model's fields on a rotary plant (forces are torques, velocities angular).
std::string rotary_unit(const std::string& u) {
  static const std::pair<const char*, const char*> map[] = {
      {"N", "N m"}, {"m/s", "rad/s"}, {"N/m", "N m/rad"}, {"N s/m", "N m s/rad"}, {"N/s", "N m/s"}, {"m", "rad"}, {"1/m", "1/rad"}, {"s/m", "s/rad"}};
  for (const auto& [lin, rot] : map)
    if (u == lin) return rot;
  return u;
}

json type_entry(const std::string& key, const std::string& value, const std::vector<std::string>& allowed, const std::string& doc) {
  return {{"name", key}, {"value", value}, {"unit", ""}, {"doc", doc}, {"range", join(allowed, "|")}};
}

json describe_typed(const json& sec, const std::string& section, const std::vector<ParamType>& table, const std::string& doc,
                    const std::string& prefix = "") {
  const std::string key = type_key(section);
  const std::string type = sec.at(key).get<std::string>();
  const ParamType& t = find_type(table, type, section + "." + key);
  json values = sec;
  values.erase(key);
  json entries = json::array();
  entries.push_back(type_entry(prefix + key, type, names_of(table), doc + " (" + t.summary + ")"));
  for (auto e : t.describe(values)) {
    e["name"] = prefix + e["name"].get<std::string>();
    entries.push_back(e);
  }
  return entries;
}

json describe_description(const json& desc, const RunOptions& defaults) {
  const PlantType& plant = plant_of(desc);
  json params = json::object();
  params["plant"] = describe_typed(desc["plant"], "plant", {plant.params}, "plant type");
  if (desc.contains("friction")) {
    json f = describe_typed(desc["friction"], "friction", friction_types(), "friction model");
    if (plant.rotary)
      for (auto& e : f) e["unit"] = rotary_unit(e["unit"].get<std::string>());
    params["friction"] = f;
  }
  for (auto it = desc.begin(); it != desc.end(); ++it) {
    if (reserved_keys().count(it.key())) continue;
    params[it.key()] = describe_typed(it.value(), it.key(), controller_types_for(chain_of(plant, desc["plant"])),
                                      "controller type");
  }
  json sched = json::array();
  for (std::size_t k = 0; k < desc["schedule"].size(); ++k) {
    const json& st = desc["schedule"][k];
    const std::string pre = std::to_string(k) + ".";
    sched.push_back({{"name", pre + "t"}, {"value", st["t"]}, {"unit", "s"}, {"doc", "time this stage takes over"}, {"range", "[0, inf)"}});
    sched.push_back({{"name", pre + "controller"}, {"value", st["controller"]}, {"unit", ""},
                     {"doc", "controller section that drives in this stage (none: off)"}, {"range", "section name|none"}});
    sched.push_back({{"name", pre + "bumpless"}, {"value", st["bumpless"]}, {"unit", ""},
                     {"doc", "start from the previous stage's last output where the controller can"}, {"range", "true|false"}});
  }
  params["schedule"] = sched;
  if (desc.contains("sensors"))
    for (auto it = desc["sensors"].begin(); it != desc["sensors"].end(); ++it)
      params["sensors." + it.key()] = loop_detail::describe_as<SensorParams<double>>(it.value());
  if (desc.contains("differentiator")) params["differentiator"] = loop_detail::describe_as<DifferentiatorSection>(desc["differentiator"]);
  if (desc.contains("compensation")) {
    json c = desc["compensation"];
    json own = {{"inertia", c["inertia"]}, {"band", c["band"]}};
    c.erase("inertia");
    c.erase("band");
    json d = describe_typed(c, "compensation", friction_types(), "friction model of the feed-forward");
    for (const auto& e : loop_detail::describe_as<CompensationFields>(own)) d.push_back(e);
    params["compensation"] = d;
  }
  for (const char* sig : {"reference", "disturbance"}) {
    const json& s = desc[sig];
    if (s.is_array()) {
      json all = json::array();
      for (std::size_t k = 0; k < s.size(); ++k)
        for (const auto& e : describe_typed(s[k], sig, signal_types(), "signal term", std::to_string(k) + ".")) all.push_back(e);
      params[sig] = all;
    } else {
      params[sig] = describe_typed(s, sig, signal_types(), "signal term");
    }
  }
  json d = {{"name", desc.value("name", "loop")}, {"summary", desc.value("summary", "")}, {"parameters", params}};
  RunOptions shown = defaults;
  json rd = options_to_json(shown);
  d["run_defaults"] = rd;
  return d;
}

// ---- the Scenario of a description ------------------------------------------------------------

class LoopScenario final : public Scenario {
 public:
  explicit LoopScenario(const json& description) : desc_(normalize(description)) {}

  std::string name() const override { return desc_.value("name", "loop"); }
  std::string summary() const override { return desc_.value("summary", ""); }
  json params() const override {
    json p = normalize(desc_);
    p.erase("name");
    p.erase("summary");
    p.erase("options");
    return p;
  }
  json description() const { return normalize(desc_); }
  json describe() const override { return describe_description(normalize(desc_), defaults()); }
  void set(const std::string& dotted, const std::string& text) override {
    try {
      desc_ = with_value(desc_, dotted, text_value(desc_, dotted, text));
    } catch (const json::exception& e) {  // a section of the wrong JSON kind left by an earlier update
      fail(dotted + ": " + e.what());
    }
  }
  void update(const json& obj) override {
    try {
      update_values(obj);
    } catch (const json::exception& e) {
      fail(std::string("parameters: ") + e.what());
    }
  }
  void update_values(const json& obj) {
    if (!obj.is_object()) fail("parameters: expected a JSON object, got " + io::detail::short_dump(obj));
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      const json& v = it.value();
      const json* cur = find_path(desc_, split_dots(it.key()));
      if (v.is_object() && cur && cur->is_object()) {
        // Field by field into the existing section; a type/model change first (it resets the rest).
        const std::string key = type_key(it.key());
        if (v.contains(key)) desc_ = with_value(desc_, it.key() + "." + key, v[key]);
        for (auto jt = v.begin(); jt != v.end(); ++jt)
          if (jt.key() != key) desc_ = with_value(desc_, it.key() + "." + jt.key(), jt.value());
      } else {
        desc_ = with_value(desc_, it.key(), v);
      }
    }
  }
  void validate() const override { (void)normalize(desc_); }
  RunOptions defaults() const override {
    RunOptions o = generic_defaults();
    if (desc_.contains("options")) o.merge(options_from_json(desc_["options"], true));
    return o;
  }
  RunResult run(const RunSettings& opt, RunControl* control) const override {
    const json d = normalize(desc_);
    return runner_for(d).run(d, opt, control);
  }
  double rhs_seconds(long n, const RunOptions& opt) const override {
    const json d = normalize(desc_);
    return runner_for(d).rhs_seconds(d, n, resolve_options(opt, defaults()));
  }
  std::vector<std::string> state_names() const override {
    const json d = normalize(desc_);
    return runner_for(d).state_names(d);
  }

 private:
  json desc_;  ///< normalised at construction; set()/update() may leave it to be checked by validate()
};

}  // namespace

SignalSum loop_detail::build_signal(const json& section, const std::string& prefix) {
  using namespace signal_terms;
  std::vector<SignalSum::Term> terms;
  auto add = [&](const json& t, const std::string& pre) {
    const std::string type = t.at("type").get<std::string>();
    if (type == Sines::type) terms.emplace_back(params_from<Sines>(t, pre));
    else if (type == Constant::type) terms.emplace_back(params_from<Constant>(t, pre));
    else if (type == Step::type) terms.emplace_back(params_from<Step>(t, pre));
    else if (type == Ramp::type) terms.emplace_back(params_from<Ramp>(t, pre));
    else if (type == Chirp::type) terms.emplace_back(params_from<Chirp>(t, pre));
    else if (type == Table::type) terms.emplace_back(params_from<Table>(t, pre));
    else fail(pre + "type = '" + type + "': unknown signal term");
  };
  if (section.is_array()) {
    for (std::size_t k = 0; k < section.size(); ++k) add(section[k], prefix + "." + std::to_string(k) + ".");
  } else {
    add(section, prefix + ".");
  }
  return SignalSum(std::move(terms));
}

SignalSum make_signal(const nlohmann::json& section, const std::string& name) {
  return loop_detail::build_signal(normalize_signal(section, name), name);
}

std::unique_ptr<Scenario> make_loop(const nlohmann::json& description) {
  return std::make_unique<LoopScenario>(description);
}

std::unique_ptr<Scenario> copy_loop(const Scenario& s) {
  if (const auto* l = dynamic_cast<const LoopScenario*>(&s)) return std::make_unique<LoopScenario>(*l);
  throw std::invalid_argument("not a loop description");
}

nlohmann::json loop_description(const Scenario& s) {
  if (const auto* l = dynamic_cast<const LoopScenario*>(&s)) return l->description();
  throw std::invalid_argument("not a loop description");
}

void add_plant_type(PlantInfo info) {
  const std::string& name = info.params.name;
  if (name.empty()) fail("add_plant_type: a plant type needs a name");
  for (const auto& p : plant_registry())
    if (p.params.name == name) fail("add_plant_type: a plant type '" + name + "' exists already");
  if (info.n_chain != 2 && info.n_chain != 3)
    fail("add_plant_type: plant '" + name + "' has a chain of " + std::to_string(info.n_chain) +
         " states; loops are compiled for chains of 2 or 3");
  if (info.default_friction.empty() ? !info.builtin_runner.run : info.runners.empty())
    fail("add_plant_type: plant '" + name + "' has no compiled runner");
  plant_registry().push_back(std::move(info));
}

void add_friction_model(ParamType params, const std::vector<ModelRunner>& per_plant) {
  for (const auto& f : friction_registry())
    if (f.name == params.name) fail("add_friction_model: a friction model '" + params.name + "' exists already");
  for (const auto& r : per_plant) {
    bool found = false;
    for (auto& p : plant_registry())
      if (p.params.name == r.model && !p.default_friction.empty()) {
        p.runners.push_back({params.name, r.runner});
        found = true;
      }
    if (!found) fail("add_friction_model: no friction-template plant '" + r.model + "'");
  }
  friction_registry().push_back(std::move(params));
}

void add_model_runner(const std::string& plant_type, ModelRunner runner) {
  bool known = false;
  for (const auto& f : friction_registry()) known = known || f.name == runner.model;
  if (!known) fail("add_model_runner: no friction model '" + runner.model + "' (register it first)");
  for (auto& p : plant_registry()) {
    if (p.params.name != plant_type) continue;
    if (p.default_friction.empty()) fail("add_model_runner: plant '" + plant_type + "' has built-in friction");
    for (const auto& r : p.runners)
      if (r.model == runner.model)
        fail("add_model_runner: model '" + runner.model + "' is compiled for plant '" + plant_type + "' already");
    p.runners.push_back(std::move(runner));
    return;
  }
  fail("add_model_runner: no plant type '" + plant_type + "'");
}

nlohmann::json description_value(const nlohmann::json& description, const std::string& dotted) {
  const json* v = find_path(description, split_dots(dotted));
  if (!v) unknown_key(description, dotted);
  return *v;
}

void refuse_repeated_changes(const std::vector<std::pair<std::string, json>>& changes) {
  // every leaf a change sets, with the key of the change that sets it
  std::vector<std::pair<std::string, std::string>> leaves;
  std::function<void(const std::string&, const json&, const std::string&)> walk =
      [&](const std::string& path, const json& v, const std::string& given) {
        if (v.is_object()) {  // an empty section gives no value
          for (auto it = v.begin(); it != v.end(); ++it) walk(path + "." + it.key(), it.value(), given);
        } else {
          leaves.emplace_back(path, given);
        }
      };
  for (const auto& [key, value] : changes) walk(key, value, key);
  auto how = [](const std::string& leaf, const std::string& given) {
    return leaf == given ? "as " + given : "in " + given;
  };
  for (std::size_t i = 0; i < leaves.size(); ++i)
    for (std::size_t j = i + 1; j < leaves.size(); ++j) {
      const std::string &a = leaves[i].first, &b = leaves[j].first;
      const bool same = a == b, inside = b.rfind(a + ".", 0) == 0 || a.rfind(b + ".", 0) == 0;
      if (!same && !inside) continue;
      const std::string& leaf = a.size() >= b.size() ? a : b;
      fail(leaf + ": given twice (" + how(a, leaves[i].second) + " and " + how(b, leaves[j].second) +
           "); drop one of them");
    }
}

std::vector<std::string> plant_types() { return names_of(plant_types_table()); }
std::vector<std::string> friction_models() { return names_of(friction_types()); }
std::vector<std::string> controller_types() { return names_of(controller_types_n<2>()); }
std::vector<std::string> signal_term_types() { return names_of(signal_types()); }

std::vector<std::string> scenario_names() { return presets::names(); }

nlohmann::json preset(const std::string& name) { return presets::description(name); }

std::unique_ptr<Scenario> make_scenario(const std::string& name) { return make_loop(preset(name)); }

}  // namespace frictionctl
