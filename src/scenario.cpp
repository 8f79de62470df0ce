#include "frictionctl/sim/scenario.hpp"

#include <cmath>
#include <stdexcept>

#include "frictionctl/io/build_info.hpp"
#include "frictionctl/io/params_io.hpp"

namespace frictionctl {

namespace {
std::string num(double x) { return io::format_number(x); }
void require_range(bool ok, const char* what, double value, const char* range) {
  if (!ok) throw std::invalid_argument(std::string(what) + " = " + num(value) + ": must be " + range);
}
}  // namespace

RunOptions resolve_options(const RunOptions& o, const RunOptions& d) {
  RunOptions r = o;
  if (!(std::isfinite(r.t_end)) || r.t_end < 0.0) require_range(false, "t_end", r.t_end, "> 0");
  if (r.t_end == 0.0) r.t_end = d.t_end;
  if (r.integrator.empty()) r.integrator = d.integrator;
  if (r.rtol == 0.0) r.rtol = d.rtol;
  if (r.atol == 0.0) r.atol = d.atol;
  if (r.dt == 0.0) r.dt = d.dt;
  if (r.dt_out == 0.0) r.dt_out = d.dt_out;
  if (r.sample_time < 0.0) r.sample_time = d.sample_time;
  if (r.max_step < 0.0) r.max_step = d.max_step;
  if (r.max_steps == 0) r.max_steps = d.max_steps;
  if (r.kernels.empty()) r.kernels = d.kernels.empty() ? "eigen" : d.kernels;
  if (r.stick_slip.empty()) r.stick_slip = d.stick_slip.empty() ? "band" : d.stick_slip;

  require_range(std::isfinite(r.t_end) && r.t_end > 0.0 && r.t_end <= 1e7, "t_end", r.t_end, "in (0, 1e7]");
  if (r.integrator != "cvode" && r.integrator != "rk4")
    throw std::invalid_argument("integrator = '" + r.integrator + "': must be one of cvode, rk4");
  require_range(std::isfinite(r.rtol) && r.rtol >= 1e-14 && r.rtol < 1.0, "rtol", r.rtol, "in [1e-14, 1)");
  require_range(std::isfinite(r.atol) && r.atol > 0.0 && r.atol < 1.0, "atol", r.atol, "in (0, 1)");
  require_range(std::isfinite(r.dt) && r.dt > 0.0 && r.dt <= r.t_end, "dt", r.dt, "in (0, t_end]");
  require_range(std::isfinite(r.dt_out) && r.dt_out > 0.0 && r.dt_out <= r.t_end, "dt_out", r.dt_out,
                "in (0, t_end]");
  require_range(r.t_end / r.dt_out <= 1e8, "dt_out", r.dt_out, ">= t_end / 1e8 (at most 1e8 trace rows)");
  require_range(r.t_end / r.dt <= 1e10, "dt", r.dt, ">= t_end / 1e10");
  require_range(std::isfinite(r.sample_time) && r.sample_time >= 0.0 && r.sample_time <= r.t_end, "sample_time",
                r.sample_time, "0 (continuous) or in (0, t_end]");
  require_range(std::isfinite(r.max_step) && r.max_step >= 0.0, "max_step", r.max_step, ">= 0 (0 = unlimited)");
  if (r.max_steps < 1) throw std::invalid_argument("max_steps = " + std::to_string(r.max_steps) + ": must be >= 1");
  if (r.kernels != "eigen" && r.kernels != "sundials")
    throw std::invalid_argument("kernels = '" + r.kernels + "': must be one of eigen, sundials");
  if (r.stick_slip != "band" && r.stick_slip != "events")
    throw std::invalid_argument("stick_slip = '" + r.stick_slip + "': must be one of band, events");
  if (r.stick_slip == "events" && r.integrator != "cvode")
    throw std::invalid_argument("stick_slip = 'events': needs integrator = cvode (root finding), got '" +
                                r.integrator + "'");
  if (r.stick_slip == "events" && r.sample_time > 0.0)
    throw std::invalid_argument("stick_slip = 'events': needs a continuous controller (sample_time = 0), got " +
                                num(r.sample_time));
  return r;
}

nlohmann::json options_to_json(const RunOptions& o) {
  return {{"t_end", o.t_end},   {"integrator", o.integrator}, {"rtol", o.rtol},
          {"atol", o.atol},     {"dt", o.dt},                 {"dt_out", o.dt_out},
          {"sample_time", o.sample_time}, {"max_step", o.max_step}, {"max_steps", o.max_steps},
          {"kernels", o.kernels},   {"stick_slip", o.stick_slip}};
}

RunOptions options_from_json(const nlohmann::json& obj) {
  RunOptions o;
  auto number = [&obj](const char* key, double& out) {
    if (!obj.contains(key)) return;
    if (!obj[key].is_number()) throw std::invalid_argument(std::string(key) + ": expected a number, got " + obj[key].dump());
    out = obj[key].get<double>();
  };
  number("t_end", o.t_end);
  number("rtol", o.rtol);
  number("atol", o.atol);
  number("dt", o.dt);
  number("dt_out", o.dt_out);
  number("sample_time", o.sample_time);
  number("max_step", o.max_step);
  if (obj.contains("max_steps")) {
    if (!obj["max_steps"].is_number_integer())
      throw std::invalid_argument("max_steps: expected an integer, got " + obj["max_steps"].dump());
    o.max_steps = obj["max_steps"].get<long>();
  }
  auto text = [&obj](const char* key, const char* allowed, std::string& out) {
    if (!obj.contains(key)) return;
    if (!obj[key].is_string())
      throw std::invalid_argument(std::string(key) + ": expected " + allowed + ", got " + obj[key].dump());
    out = obj[key].get<std::string>();
  };
  text("integrator", "\"cvode\" or \"rk4\"", o.integrator);
  text("kernels", "\"eigen\" or \"sundials\"", o.kernels);
  text("stick_slip", "\"band\" or \"events\"", o.stick_slip);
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
