// The closed-loop Jacobian handed to CVODE (plant analytic, controller by forward differences)
// against central finite differences of the whole closed-loop right-hand side: a Jacobian that
// disagrees with its own ODE is wrong. States are chosen away from the law's kinks (e_i = 0,
// where sig(e, 1/2) has an infinite slope, and v = 0 in LuGre), where both must agree.
#include <cmath>
#include <utility>

#include <doctest/doctest.h>

#include "frictionctl/control/cascade.hpp"
#include "frictionctl/friction/lugre.hpp"
#include "frictionctl/plants/induction_motor.hpp"
#include "frictionctl/sim/dyn_loop.hpp"
#include "frictionctl/sim/simulate.hpp"

namespace fc = frictionctl;

namespace {

using Plant = fc::InductionMotor<double, fc::LuGre<double>>;
using Ctrl = fc::Cascade<double, 3>;
using Loop = fc::DynLoop<Plant>;

Loop motor_loop(double u_max) {
  fc::CascadeParams<double, 3> c;
  const fc::InductionMotorParams<double> m{};
  c.delta1 << 25.0, 100.0, 500.0;
  c.delta2 << 2.3, 10.0, 50.0;
  c.lambda << 5.0, 20.0, 50.0;
  c.g << 1.0, m.K_T / m.J, m.b;
  c.u_min = -u_max;
  c.u_max = u_max;
  fc::signal_terms::Sines r;
  r.amplitude = {5.6};
  r.omega = {0.4 * M_PI};
  r.phase = {0.0};
  r.envelope_omega = 0.02 * M_PI;
  fc::signal_terms::Constant d;
  d.value = 0.8;
  fc::Schedule<3>::Stage st;
  st.controller = std::make_shared<fc::ControllerModel<Ctrl>>(Ctrl(c));
  return Loop(Plant(m, fc::LuGre<double>()), fc::Schedule<3>({st}), fc::SignalSum({r}), fc::SignalSum({d}));
}

// Largest entry difference, relative to the largest entry of its row (stiff and slow rows alike).
double mismatch(const Loop& loop, double t, const Loop::State& X) {
  const int n = loop.n();
  Loop::Jacobian J, Jfd(n, n);
  fc::sim_detail::closed_loop_jacobian(loop, t, X, J);
  for (int k = 0; k < n; ++k) {
    const double h = 1e-7 * (1.0 + std::abs(X(k)));
    Loop::State xp = X, xm = X, fp, fm;
    xp(k) += h;
    xm(k) -= h;
    loop.deriv(t, xp, fp);
    loop.deriv(t, xm, fm);
    Jfd.col(k) = (fp - fm) / (2 * h);
  }
  double worst = 0;
  for (int i = 0; i < n; ++i) {
    const double scale = 1.0 + Jfd.row(i).cwiseAbs().maxCoeff();
    worst = std::max(worst, (J.row(i) - Jfd.row(i)).cwiseAbs().maxCoeff() / scale);
  }
  return worst;
}

}  // namespace

TEST_CASE("sim: closed-loop Jacobian of the motor cascade matches finite differences of the loop") {
  const Loop loop = motor_loop(1e6);
  Loop::State X(10);
  // angle, speed, current, bristle deflection, three integrals, three observer states
  X << 0.3, 1.2, -0.4, 8e-6, 0.05, -0.2, 0.1, -1.0, 2.0, -3.0;
  CHECK(mismatch(loop, 1.7, X) < 1e-5);
  X << -1.1, -0.6, 2.5, -9e-6, -0.3, 0.4, -0.02, 0.5, -40.0, 7.0;
  CHECK(mismatch(loop, 23.4, X) < 1e-5);
}

TEST_CASE("sim: closed-loop Jacobian sees that a saturated input does not depend on the state") {
  const Loop loop = motor_loop(1e-3);  // every state here drives u into its limit
  Loop::State X(10);
  X << 0.3, 1.2, -0.4, 8e-6, 0.05, -0.2, 0.1, -1.0, 2.0, -3.0;
  CHECK(mismatch(loop, 1.7, X) < 1e-5);
  Loop::Jacobian J;
  fc::sim_detail::closed_loop_jacobian(loop, 1.7, X, J);
  // x3' = a1 x2 + a2 x3 + b u: with u stuck at its limit only the plant's own terms remain
  CHECK(J(2, 0) == 0.0);
  CHECK(J(2, 4) == 0.0);
  CHECK(J(2, 2) == doctest::Approx(-100.0));
}

TEST_CASE("sim: the transition log stops transitions that pile up at one instant, and says so") {
  fc::sim_detail::TransitionLog log;
  // 51 transitions at t = 2 (within 1e-12 relative) are accepted, the 52nd is refused
  for (int k = 0; k <= 50; ++k) CHECK(log.add(2.0 + k * 1e-13, k % 2 ? "stick" : "slide+"));
  CHECK_FALSE(log.add(2.0, "stick"));
  CHECK(log.count() == 52);
  CHECK(log.accumulation_failure("stick/slip", 2.0, "; detail", "use stick_slip = band") ==
        "cvode: stick/slip events accumulate at t = 2 (52 transitions, 51 at this instant; detail); "
        "use stick_slip = band");
  // transitions spread in time never trip the instant guard; the log keeps the first 10 000
  fc::sim_detail::TransitionLog spread;
  for (int k = 0; k < 20000; ++k) REQUIRE(spread.add(1e-3 * k, "free"));
  const auto s = spread.summary();
  CHECK(s["transitions"] == 20000);
  CHECK(s["log"].size() == 10000);
  CHECK(s["log_truncated"] == true);
  CHECK(spread.accumulation_failure("actuator-limit", 20.0, ", the last to free", "use saturation = switch") ==
        "cvode: actuator-limit events accumulate at t = 20 (20000 transitions, the last to free); "
        "use saturation = switch");
}

TEST_CASE("sim: deriv_remembering is deriv to the bit, for repeated and new times alike") {
  // RK4's right-hand side remembers the signals at the last t asked for; the state may differ
  // between two calls at the same t (the two midpoint stages), the time between any two.
  const Loop loop = motor_loop(100.0);
  const Loop live = loop;
  Loop::State A(10), B(10);
  A << 0.3, 1.2, -0.4, 8e-6, 0.05, -0.2, 0.1, -1.0, 2.0, -3.0;
  B << -1.1, -0.6, 2.5, -9e-6, -0.3, 0.4, -0.02, 0.5, -40.0, 7.0;
  const std::pair<double, const Loop::State*> calls[] = {
      {1.7, &A}, {1.7, &B}, {1.7, &A}, {2.3, &B}, {1.7, &B}, {0.0, &A}, {-0.0, &B}, {23.4, &A}, {23.4, &A}};
  for (const auto& [t, X] : calls) {
    Loop::State fast, plain;
    live.deriv_remembering(t, *X, fast);
    loop.deriv(t, *X, plain);
    REQUIRE(fast.size() == plain.size());
    for (int i = 0; i < plain.size(); ++i) CHECK(fast(i) == plain(i));
  }
}
