// Plants against truths independent of this code: stiction thresholds, analytic sliding,
// energy conservation and dissipation, the LuGre steady state, the hysteresis branches.
#include <cmath>

#include <doctest/doctest.h>

#include "frictionctl/integrate/cvode.hpp"
#include "frictionctl/integrate/rk4.hpp"
#include "frictionctl/plants.hpp"

namespace fc = frictionctl;

namespace {
struct Const {
  double value;
  template <typename X>
  double operator()(double, const X&) const { return value; }
};
fc::CvodeOptions tight() {
  fc::CvodeOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  return o;
}
}  // namespace

TEST_CASE("plants: Coulomb mass stuck below the breakaway level stays exactly stuck") {
  fc::CoulombParams<double> cp;  // Fc = 1, Fs = 1.5
  fc::CoulombMassParams<double> mp;
  mp.alpha = 0.0;
  fc::CoulombMass<double> mass(mp, fc::Coulomb<double>(cp));
  for (double push : {0.0, 0.9, -1.49, 1.5}) {
    fc::CvodeOde ode(fc::make_plant_system(mass, Const{push}, Const{0.0}), 0.0, mass.initial_state(), tight());
    ode.advance(10.0);
    CHECK(ode.state()(0) == 0.0);
    CHECK(ode.state()(1) == 0.0);
    auto x = mass.initial_state();
    CHECK(mass.friction_force(x, push, 0.0) == doctest::Approx(push));
  }
}

TEST_CASE("plants: Coulomb mass breaks away above the static level and slides as v = (f - Fc) t / m") {
  fc::CoulombMassParams<double> mp;
  mp.alpha = 0.0;
  mp.m = 2.0;
  fc::CoulombMass<double> mass(mp);  // default Coulomb: Fc = 1, Fs = 1.5
  for (double push : {1.51, 2.5, -3.0}) {
    fc::CvodeOde ode(fc::make_plant_system(mass, Const{push}, Const{0.0}), 0.0, mass.initial_state(), tight());
    ode.advance(4.0);
    const double a = (push - std::copysign(1.0, push)) / mp.m;  // kinetic level once moving
    CHECK(ode.state()(1) == doctest::Approx(a * 4.0).epsilon(1e-8));
    CHECK(ode.state()(0) == doctest::Approx(0.5 * a * 16.0).epsilon(1e-8));
  }
  // the disturbance channel tau_l adds to u
  fc::CvodeOde ode(fc::make_plant_system(mass, Const{1.0}, Const{1.0}), 0.0, mass.initial_state(), tight());
  ode.advance(1.0);
  CHECK(ode.state()(1) == doctest::Approx(0.5).epsilon(1e-8));
}

TEST_CASE("plants: frictionless pendulum conserves energy, with friction it only loses it") {
  fc::PendulumParams<double> pp;
  pp.v_s = 0.0;
  pp.p_s = 0.0;
  pp.x10 = 2.0;
  pp.l = 0.5;
  fc::Pendulum<double> free_p(pp);
  auto energy = [&pp](const fc::Pendulum<double>::State& x) { return 0.5 * x(1) * x(1) - pp.g / pp.l * std::cos(x(0)); };
  fc::CvodeOptions adams = tight();
  adams.method = fc::CvodeMethod::adams;  // BDF damps oscillations a little more
  fc::CvodeOde ode(fc::make_plant_system(free_p, Const{0.0}, Const{0.0}), 0.0, free_p.initial_state(), adams);
  const double e0 = energy(free_p.initial_state());
  for (double t = 1; t <= 20; t += 1) {
    ode.advance(t);
    CHECK(std::abs(energy(ode.state()) - e0) < 1e-7 * std::abs(e0));
  }
  pp.v_s = 0.1;
  pp.p_s = 0.2;
  fc::Pendulum<double> damped(pp);
  fc::Pendulum<double>::State x = damped.initial_state();
  auto f = [&damped](double, const fc::Pendulum<double>::State& s, fc::Pendulum<double>::State& dx) { damped.deriv(s, 0.0, 0.0, dx); };
  double prev = energy(x);
  for (int i = 0; i < 200; ++i) {
    fc::rk4_integrate(f, 0.0, 0.05, x, 50);
    const double e = energy(x);
    CHECK(e <= prev + 1e-9);
    prev = e;
  }
  CHECK(prev < e0 - 1.0);
}

TEST_CASE("plants: open-loop motor with stiff LuGre settles at the speed where torque meets F_ss") {
  fc::InductionMotor<double> motor;
  const auto& p = motor.params();
  const fc::LuGre<double>& fr = motor.friction();
  const double u = 6.0, load = 0.3;
  // steady state: x3 = -(a1 w + b u)/a2 and K_T x3 = g(w) + sigma2 w + load (w > 0); bisection on w
  auto residual = [&](double w) { return p.K_T * (-(p.a1 * w + p.b * u) / p.a2) - fr.steady_force(w) - load; };
  double lo = 1e-9, hi = 100.0;
  REQUIRE(residual(lo) > 0);
  REQUIRE(residual(hi) < 0);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (residual(mid) > 0 ? lo : hi) = mid;
  }
  const double w = 0.5 * (lo + hi);
  fc::CvodeOde ode(fc::make_plant_system(motor, Const{u}, Const{load}), 0.0, motor.initial_state(), tight());
  ode.advance(20.0);
  const auto x = ode.state();
  CHECK(x(1) == doctest::Approx(w).epsilon(1e-7));
  CHECK(x(2) == doctest::Approx(-(p.a1 * w + p.b * u) / p.a2).epsilon(1e-7));
  CHECK(x(3) == doctest::Approx(fr.steady_state(w)(0)).epsilon(1e-6));
  CHECK(motor.friction_force(x, u, load) == doctest::Approx(fr.steady_force(w)).epsilon(1e-6));
  CHECK(ode.stats().steps < 5000);  // stiff, yet BDF needs few steps
}

TEST_CASE("plants: maglev hysteresis switch, branches, continuity and band") {
  fc::MaglevParams<double> mp;
  mp.mu1 = 0.3;
  mp.mu2 = 0.1;
  mp.eps = 0.02;
  fc::Maglev<double> g(mp);
  const double x1 = 0.4, base = mp.F0 * std::exp(-x1);
  CHECK(g.levitation_force(x1, 1.0) == doctest::Approx(base * 0.7));   // gap growing: 1 - mu1
  CHECK(g.levitation_force(x1, -1.0) == doctest::Approx(base * 1.1));  // gap shrinking: 1 + mu2
  CHECK(g.levitation_force(x1, mp.eps) == doctest::Approx(base * 0.7));
  CHECK(g.levitation_force(x1, -mp.eps) == doctest::Approx(base * 1.1));
  // continuous at the band edges, linear inside
  for (double edge : {mp.eps, -mp.eps})
    CHECK(std::abs(g.levitation_force(x1, edge * (1 - 1e-9)) - g.levitation_force(x1, edge)) < 1e-8);
  CHECK(g.levitation_force(x1, 0.0) == doctest::Approx(base * (1 - (0.3 - 0.1) / 2)));
  const double a = g.levitation_force(x1, -0.01), b = g.levitation_force(x1, 0.0), c = g.levitation_force(x1, 0.01);
  CHECK(b - a == doctest::Approx(c - b));
  // a slow forced oscillation: at the same gap, x3 is larger on the way down than on the way up,
  // and the unforced magnet comes to rest (the loop dissipates)
  fc::Maglev<double> plant;
  auto drive = [](double t, const fc::Maglev<double>::State&) { return 0.3 * std::sin(0.2 * t); };
  fc::CvodeOde ode(fc::make_plant_system(plant, drive, Const{0.0}), 0.0, plant.initial_state(), tight());
  double up = 0, down = 0;
  int nu = 0, nd = 0;
  for (double t = 0.05; t < 200.0; t += 0.05) {
    ode.advance(t);
    const auto x = ode.state();
    if (t > 60 && std::abs(x(0) - 0.85) < 0.02) {
      if (x(1) > 0.02) { up += x(2); ++nu; }
      if (x(1) < -0.02) { down += x(2); ++nd; }
    }
  }
  REQUIRE(nu > 0);
  REQUIRE(nd > 0);
  CHECK(down / nd > up / nu);
  fc::MaglevParams<double> kick;
  kick.x20 = 1.0;
  fc::Maglev<double> free_g(kick);
  fc::CvodeOde rest(fc::make_plant_system(free_g, Const{0.0}, Const{0.0}), 0.0, free_g.initial_state(), tight());
  rest.advance(300.0);
  CHECK(std::abs(rest.state()(1)) < 1e-3);
}

TEST_CASE("plants: the chained form reproduces the motor's mechanics and nominal gains") {
  using V3 = fc::Vec<double, 3>;
  fc::InductionMotor<double, fc::Coulomb<double>> motor;
  const auto& p = motor.params();
  const fc::Coulomb<double>& fr = motor.friction();
  auto chain = fc::make_chained<double, 3>(
      [&](const V3& x, double d) {
        const double ta = p.K_T * x(2) - d;
        return V3(0.0, (-fr.force(x(1), x(0), ta) - d) / p.J, p.a1 * x(1) + p.a2 * x(2));
      },
      [&](const V3&) { return V3(1.0, p.K_T / p.J, p.b); });
  CHECK(chain.nominal_gains().isApprox(motor.nominal_gains()));
  for (double v : {-1.0, 0.0, 0.4}) {
    V3 x(0.1, v, 0.7), a, b;
    chain.deriv(x, 0.5, 0.2, a);
    motor.deriv(x, 0.5, 0.2, b);
    CHECK((a - b).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("plants: validate() names the bad field, plant first, then friction") {
  fc::InductionMotorParams<double> mp;
  mp.J = 0.0;
  CHECK(std::string(fc::InductionMotor<double>(mp).validate().field) == "J");
  fc::LuGreParams<double> lp;
  lp.Fs = 0.5;
  CHECK(std::string(fc::InductionMotor<double>({}, fc::LuGre<double>(lp)).validate().field) == "Fs");
  fc::MaglevParams<double> gp;
  gp.mu2 = -1.0;
  CHECK(std::string(fc::Maglev<double>(gp).validate().field) == "mu2");
  CHECK(fc::Pendulum<double>().validate().ok());
  CHECK(fc::CoulombMass<double>().validate().ok());
}
