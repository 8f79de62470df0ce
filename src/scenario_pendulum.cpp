// Section 4.2: pendulum with viscous and Coulomb friction, eq. (20), tracking sin(t) under
// tau_d = 0.5 sin(2t) + 0.5 cos(5t): the twisting controller drives it for 0 <= t < 15, the
// two-loop IHOSMC cascade (delta1 = [12, 7], delta2 = [1, 0.5]) from t = 15 on.
#include "frictionctl/control/cascade.hpp"
#include "frictionctl/control/switcher.hpp"
#include "frictionctl/control/twisting.hpp"
#include "frictionctl/plants/pendulum.hpp"
#include "frictionctl/sim/simulate.hpp"
#include "scenario_base.hpp"
#include "scenario_signals.hpp"

namespace frictionctl::scenarios {

namespace {

struct PendulumScenario {
  static constexpr const char* name = "pendulum";
  static constexpr const char* summary =
      "Sec. 4.2: pendulum with viscous and Coulomb friction, eq. (20), tracking sin(t) under "
      "0.5 sin(2t) + 0.5 cos(5t); twisting for t < 15, 2-loop IHOSMC from t = 15";

  PendulumParams<double> plant{};
  TwistingParams<double> twisting = [] {
    TwistingParams<double> t;
    t.r1 = 30.0;  // r1 - r2 must exceed the worst-case drift |g/l sin x1| + |tau_d| + ... ~ 12.5
    t.r2 = 15.0;
    t.u_min = -50.0;
    t.u_max = 50.0;
    return t;
  }();
  CascadeParams<double, 2> controller = [] {
    CascadeParams<double, 2> c;
    c.delta1 << 12.0, 7.0;  // the chapter's gains for (20)
    c.delta2 << 1.0, 0.5;
    c.lambda << 2.0, 10.0;  // outer below sqrt(g/l) = 3.1 rad/s; the velocity loop's observer faster
    c.g << 1.0, 1.0;        // nominal 1/J with J = m l^2 = 1
    c.u_min = -50.0;
    c.u_max = 50.0;
    return c;
  }();
  SwitcherParams<double> schedule = [] {
    SwitcherParams<double> s;
    s.t_switch = 15.0;
    // Twisting's instantaneous output jumps between +-(r1 + r2); matching the cascade's integral to
    // whichever value it had at t = 15 injects a large transient. The cascade's observers have
    // tracked the plant since t = 0, so it takes over cleanly from its own law.
    s.bumpless = false;
    return s;
  }();
  SignalP reference = sines(1.0, 1.0);
  SignalP disturbance = sines(0.5, 2.0, 0.0, 0.5, 5.0, kPi / 2);

  template <typename Self, typename F>
  static void sections(Self& s, F&& f) {
    f("plant", s.plant);
    f("twisting", s.twisting);
    f("controller", s.controller);
    f("schedule", s.schedule);
    f("reference", s.reference);
    f("disturbance", s.disturbance);
  }

  RunOptions run_defaults() const {
    // Twisting switches its sign every step: a fixed step is the honest integrator for it.
    return run_defaults_with("rk4", 30.0, 1e-8, 1e-4, 0.001, 0.001);
  }
  void check() const {}

  auto make_loop() const {
    using Plant = Pendulum<double>;
    using Ctrl = Switcher<Twisting<double, 2>, Cascade<double, 2>>;
    const Plant p(plant);
    const Ctrl c(Twisting<double, 2>(twisting), Cascade<double, 2>(controller), schedule);
    return ClosedLoop<Plant, Ctrl>(p, c, Signal<double, 2>(reference), Signal<double, 2>(disturbance));
  }
  SimSpec spec() const { return SimSpec{{"x1", "x2"}, 0.0, {}}; }
};

}  // namespace

std::unique_ptr<Scenario> make_pendulum() { return std::make_unique<TreeScenario<PendulumScenario>>(); }

}  // namespace frictionctl::scenarios
