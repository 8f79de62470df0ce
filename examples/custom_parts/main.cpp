// One's own plant and friction model in loop descriptions: one registration call each, then
// they are plant types and friction models like the library's, in JSON, with every controller,
// schedule and signal, compiled. Exits non-zero if a check fails.
#include <cmath>
#include <cstdio>

#include <frictionctl/sim/loop.hpp>
#include <frictionctl/sim/loop_run.hpp>

#include "duffing_mass.hpp"
#include "tanh_friction.hpp"

namespace fc = frictionctl;

int run_checks();

int main() {
  try {
    return run_checks();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "custom_parts: %s\n", e.what());
    return 1;
  }
}

int run_checks() {
  // The registration: the plant with every library friction model, the model on the library's
  // friction plants, and the model on the new plant.
  fc::register_friction_plant<DuffingMass>("duffing-mass", "mass on a hardening spring with friction", "coulomb");
  fc::register_friction_model<TanhFriction<double>>("tanh", "smooth Coulomb law Fc tanh(v/vs) + Fv v");
  fc::register_friction_pair<DuffingMass, TanhFriction<double>>("duffing-mass", "tanh");

  int failures = 0;
  auto check = [&failures](bool ok, const char* what, double value) {
    std::printf("%-60s %-4s (%g)\n", what, ok ? "ok" : "FAIL", value);
    failures += ok ? 0 : 1;
  };

  // 1. The new plant with the new model under the library's IHOSMC cascade, tracking a sine.
  const auto track = fc::make_loop(nlohmann::json::parse(R"({
    "plant": {"type": "duffing-mass", "k3": 2.0},
    "friction": {"model": "tanh", "Fc": 0.3},
    "controller": {"type": "ihosmc", "delta1": [25, 10], "delta2": [2.3, 1], "lambda": [0.5, 0.5],
                   "u_min": -20, "u_max": 20},
    "reference": {"type": "sines", "amplitude": [0.5], "omega": [1.0]},
    "options": {"t_end": 30, "window": [10, null]}
  })"));
  const fc::RunResult r = track->run(fc::resolve_options({}, *track));
  check(r.metrics["max_abs_error"].get<double>() < 0.01, "duffing-mass + tanh + ihosmc tracks within 0.01 on [10, 30]",
        r.metrics["max_abs_error"].get<double>());

  // 2. Without friction and input the spring conserves m v^2/2 + k1 x^2/2 + k3 x^4/4.
  const auto free = fc::make_loop(nlohmann::json::parse(R"({
    "plant": {"type": "duffing-mass", "k3": 2.0, "x10": 1.0},
    "friction": {"model": "tanh", "Fc": 0.0},
    "options": {"t_end": 20, "rtol": 1e-10, "atol": 1e-12}
  })"));
  const fc::RunResult e = free->run(fc::resolve_options({}, *free));
  const auto& x1 = e.trace.column(1);
  const auto& x2 = e.trace.column(2);
  double drift = 0.0;
  const double E0 = 0.5 * 1.0 + 0.25 * 2.0;
  for (std::size_t i = 0; i < x1.size(); ++i)
    drift = std::max(drift, std::abs(0.5 * x2[i] * x2[i] + 0.5 * x1[i] * x1[i] + 0.5 * std::pow(x1[i], 4) - E0));
  check(drift < 1e-7 * E0, "unforced frictionless duffing-mass keeps its energy (relative)", drift / E0);

  // 3. The new friction model on a library plant: the coulomb-mass preset with model tanh.
  const auto preset = fc::make_scenario("coulomb-mass");
  preset->set("friction.model", "tanh");
  preset->set("friction.Fc", "0.3");
  fc::RunOptions after_catch_up;
  after_catch_up.window_t0 = 60.0;  // the cascade catches up on the motion within a few seconds of t = 50
  const fc::RunResult p = preset->run(fc::resolve_options(after_catch_up, *preset));
  check(p.metrics["max_abs_error"].get<double>() < 0.01, "coulomb-mass preset with tanh friction: |e| < 0.01 on [60, 100]",
        p.metrics["max_abs_error"].get<double>());

  // 4. Registering a name twice is refused.
  bool refused = false;
  try {
    fc::register_friction_model<TanhFriction<double>>("tanh", "again");
  } catch (const std::invalid_argument&) {
    refused = true;
  }
  check(refused, "a second model named 'tanh' is refused", refused);
  return failures == 0 ? 0 : 1;
}
