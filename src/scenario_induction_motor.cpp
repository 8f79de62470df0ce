// Section 4.3: field-oriented induction motor with LuGre friction, eq. (21)-(23), under a constant
// 0.8 N m load; the three-loop IHOSMC cascade (angle -> speed -> current -> voltage) tracks
// eq. (24), 5.6 sin(0.4 pi t) sin(0.02 pi t). The stiff bristle dynamics (sigma0 = 1e5) are
// CVODE's job.
#include "frictionctl/control/cascade.hpp"
#include "frictionctl/friction/lugre.hpp"
#include "frictionctl/plants/induction_motor.hpp"
#include "frictionctl/sim/simulate.hpp"
#include "scenario_base.hpp"
#include "scenario_signals.hpp"

namespace frictionctl::scenarios {

namespace {

struct InductionMotorScenario {
  static constexpr const char* name = "induction-motor";
  static constexpr const char* summary =
      "Sec. 4.3: field-oriented induction motor with LuGre friction, eq. (21)-(23), 0.8 N m load; "
      "3-loop IHOSMC tracks 5.6 sin(0.4 pi t) sin(0.02 pi t), eq. (24)";

  InductionMotorParams<double> plant{};
  LuGreParams<double> friction{};
  CascadeParams<double, 3> controller = [] {
    CascadeParams<double, 3> c;
    const InductionMotorParams<double> m{};
    // Outer loop: the chapter's 25 / 2.3. Each inner loop must be faster than the loop it serves
    // (speed 4x, current 5x faster again); with the chapter's 10 / 1 for the speed loop the
    // angle error stays near 0.8 rad (docs/scenarios.md).
    c.delta1 << 25.0, 100.0, 500.0;
    c.delta2 << 2.3, 10.0, 50.0;
    c.lambda << 5.0, 20.0, 50.0;
    c.g << 1.0, m.K_T / m.J, m.b;  // nominal gains of the chain x1' = x2, x2' = (K_T/J) x3 + ..., x3' = b u + ...
    c.u_min = -100.0;
    c.u_max = 100.0;
    return c;
  }();
  SignalP reference = [] {
    SignalP r = sines(5.6, 0.4 * kPi);
    r.envelope_omega = 0.02 * kPi;
    return r;
  }();
  SignalP disturbance = constant(0.8);

  template <typename Self, typename F>
  static void sections(Self& s, F&& f) {
    f("plant", s.plant);
    f("friction", s.friction);
    f("controller", s.controller);
    f("reference", s.reference);
    f("disturbance", s.disturbance);
  }

  RunOptions run_defaults() const {
    // RK4 (if chosen) needs dt <= ~3e-6: the bristle dynamics have eigenvalues near sigma0 |v| / g(v).
    return run_defaults_with("cvode", 100.0, 1e-9, 2e-6, 0.01, 0.0);
  }
  void check() const {}

  auto make_loop() const {
    using Plant = InductionMotor<double, LuGre<double>>;
    using Ctrl = Cascade<double, 3>;
    const Plant p(plant, LuGre<double>(friction));
    return ClosedLoop<Plant, Ctrl>(p, Ctrl(controller), Signal<double, 2>(reference), Signal<double, 2>(disturbance));
  }
  SimSpec spec() const { return SimSpec{{"x1", "x2", "x3", "z"}, 0.0, {}}; }
};

}  // namespace

std::unique_ptr<Scenario> make_induction_motor() { return std::make_unique<TreeScenario<InductionMotorScenario>>(); }

}  // namespace frictionctl::scenarios
