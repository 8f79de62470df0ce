// Section 4.1: a mass on a spring with Coulomb friction and stiction, eq. (18)-(19), forced by
// tau_l = A sin(1.25 t); the two-loop IHOSMC cascade is switched on at t = 50 and tracks
// 0.3 sin(0.5 t) with |u| <= 10; at t = 75 the amplitude A grows by 20 %.
#include "frictionctl/control/cascade.hpp"
#include "frictionctl/control/null_controller.hpp"
#include "frictionctl/control/switcher.hpp"
#include "frictionctl/friction/coulomb.hpp"
#include "frictionctl/plants/coulomb_mass.hpp"
#include "frictionctl/sim/simulate.hpp"
#include "scenario_base.hpp"
#include "scenario_signals.hpp"

namespace frictionctl::scenarios {

namespace {

struct CoulombMassScenario {
  static constexpr const char* name = "coulomb-mass";
  static constexpr const char* summary =
      "Sec. 4.1: mass-spring with Coulomb friction and stiction, eq. (18)-(19); 2-loop IHOSMC on at t = 50 "
      "tracks 0.3 sin(0.5 t) under A sin(1.25 t), A +20 % at t = 75, |u| <= 10";

  CoulombMassParams<double> plant{};
  CoulombParams<double> friction = [] {
    CoulombParams<double> f;
    f.Fc = 0.3;   // phi * mu_k
    f.Fs = 0.45;  // phi * mu_s
    f.Fv = 0.0;
    f.dv = 1e-4;
    return f;
  }();
  CascadeParams<double, 2> controller = [] {
    CascadeParams<double, 2> c;
    c.delta1 << 25.0, 10.0;  // the chapter's gains
    c.delta2 << 2.3, 1.0;
    c.lambda << 0.5, 0.5;    // below the open-loop frequency sqrt(alpha/m) = 1
    c.g << 1.0, 1.0;         // nominal: x1' = x2, x2' = ... + u/m with m = 1
    c.u_min = -10.0;
    c.u_max = 10.0;
    return c;
  }();
  SwitcherParams<double> schedule = [] {
    SwitcherParams<double> s;
    s.t_switch = 50.0;
    return s;
  }();
  SignalP reference = sines(0.3, 0.5);
  SignalP disturbance = [] {
    SignalP d = sines(1.0, 1.25);
    d.t_step = 75.0;
    d.step_fraction = 0.2;
    return d;
  }();

  template <typename Self, typename F>
  static void sections(Self& s, F&& f) {
    f("plant", s.plant);
    f("friction", s.friction);
    f("controller", s.controller);
    f("schedule", s.schedule);
    f("reference", s.reference);
    f("disturbance", s.disturbance);
  }

  RunOptions run_defaults() const {
    return run_defaults_with("cvode", 100.0, 1e-8, 1e-3, 0.01, 0.01);
  }
  void check() const {}

  auto make_loop() const {
    using Plant = CoulombMass<double, Coulomb<double>>;
    using Ctrl = Switcher<NullController<double, 2>, Cascade<double, 2>>;
    const Plant p(plant, Coulomb<double>(friction));
    const Ctrl c(NullController<double, 2>{}, Cascade<double, 2>(controller), schedule);
    return ClosedLoop<Plant, Ctrl>(p, c, Signal<double, 2>(reference), Signal<double, 2>(disturbance));
  }
  SimSpec spec() const { return SimSpec{{"x1", "x2"}, schedule.t_switch, {}}; }
};

}  // namespace

std::unique_ptr<Scenario> make_coulomb_mass() { return std::make_unique<TreeScenario<CoulombMassScenario>>(); }

}  // namespace frictionctl::scenarios
