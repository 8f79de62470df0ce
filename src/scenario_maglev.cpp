// Section 4.4: superconducting levitation with hysteresis, eq. (25)-(26), under a periodic
// excitation; uncontrolled until t = 100, then the two-loop IHOSMC regulates the gap to 0, its
// input saturating in the first time units.
#include "frictionctl/control/cascade.hpp"
#include "frictionctl/control/null_controller.hpp"
#include "frictionctl/control/switcher.hpp"
#include "frictionctl/plants/maglev.hpp"
#include "frictionctl/sim/simulate.hpp"
#include "scenario_base.hpp"
#include "scenario_signals.hpp"

namespace frictionctl::scenarios {

namespace {

struct MaglevScenario {
  static constexpr const char* name = "maglev";
  static constexpr const char* summary =
      "Sec. 4.4: superconducting levitation with hysteresis, eq. (25)-(26), periodic excitation; "
      "2-loop IHOSMC on at t = 100 regulates the gap to 0, saturating early";

  MaglevParams<double> plant{};
  CascadeParams<double, 2> controller = [] {
    CascadeParams<double, 2> c;
    c.delta1 << 25.0, 10.0;
    c.delta2 << 2.3, 1.0;
    c.lambda << 0.5, 0.5;
    c.g << 1.0, 1.0;  // x1' = x2, x2' = ... + u
    // Holding the gap at 0 takes u ~ -x3 ~ -F0 (the levitation force at zero gap), so the limits
    // must exceed F0 = 2; at +-3 the input saturates only while the oscillation is caught.
    c.u_min = -3.0;
    c.u_max = 3.0;
    return c;
  }();
  SwitcherParams<double> schedule = [] {
    SwitcherParams<double> s;
    s.t_switch = 100.0;
    return s;
  }();
  SignalP reference = constant(0.0);
  SignalP disturbance = sines(0.5, 1.2);

  template <typename Self, typename F>
  static void sections(Self& s, F&& f) {
    f("plant", s.plant);
    f("controller", s.controller);
    f("schedule", s.schedule);
    f("reference", s.reference);
    f("disturbance", s.disturbance);
  }

  RunOptions run_defaults() const {
    return run_defaults_with("cvode", 200.0, 1e-8, 1e-3, 0.01, 0.01);
  }
  void check() const {}

  auto make_loop() const {
    using Plant = Maglev<double>;
    using Ctrl = Switcher<NullController<double, 2>, Cascade<double, 2>>;
    const Plant p(plant);
    const Ctrl c(NullController<double, 2>{}, Cascade<double, 2>(controller), schedule);
    return ClosedLoop<Plant, Ctrl>(p, c, Signal<double, 2>(reference), Signal<double, 2>(disturbance));
  }
  SimSpec spec() const { return SimSpec{{"x1", "x2", "x3"}, schedule.t_switch, {}}; }
};

}  // namespace

std::unique_ptr<Scenario> make_maglev() { return std::make_unique<TreeScenario<MaglevScenario>>(); }

}  // namespace frictionctl::scenarios
