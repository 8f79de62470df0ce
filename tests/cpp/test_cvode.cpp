// The CVODE wrapper against analytic solutions, and its failure modes.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <doctest/doctest.h>

#include "frictionctl/integrate/cvode.hpp"

namespace fc = frictionctl;
using V2 = Eigen::Matrix<double, 2, 1>;

namespace {

// x1' = -x1, x2' = -1e4 (x2 - cos t): stiff, with the exact solution below.
struct StiffLinear {
  using State = V2;
  double k = 1e4;
  void operator()(double t, const State& x, State& dx) const { dx << -x(0), -k * (x(1) - std::cos(t)); }
  void jacobian(double, const State&, Eigen::Matrix2d& J) const { J << -1, 0, 0, -k; }
  V2 exact(double t, const V2& x0) const {
    // x2 = A cos t + B sin t + C exp(-k t), A = k^2/(k^2+1), B = k/(k^2+1)
    const double A = k * k / (k * k + 1), B = k / (k * k + 1);
    return V2(x0(0) * std::exp(-t), A * std::cos(t) + B * std::sin(t) + (x0(1) - A) * std::exp(-k * t));
  }
};

struct Oscillator {  // x'' = -x
  using State = V2;
  void operator()(double, const State& x, State& dx) const { dx << x(1), -x(0); }
};

struct NoJacobianStiff {  // as StiffLinear, without a Jacobian: CVODE uses difference quotients
  using State = V2;
  StiffLinear s;
  void operator()(double t, const State& x, State& dx) const { s(t, x, dx); }
};

}  // namespace

TEST_CASE("cvode: BDF on a stiff linear system matches the exact solution, user and DQ Jacobians") {
  fc::CvodeOptions opt;
  opt.rtol = 1e-10;
  opt.atol = 1e-12;
  const V2 x0(1.0, 3.0);
  StiffLinear sys;
  fc::CvodeOde<StiffLinear> ode(sys, 0.0, x0, opt);
  fc::CvodeOde<NoJacobianStiff> dq(NoJacobianStiff{}, 0.0, x0, opt);
  for (double t = 0.5; t <= 5.0; t += 0.5) {
    REQUIRE(ode.advance(t) == fc::CvodeStatus::reached);
    dq.advance(t);
    CHECK(ode.t() == doctest::Approx(t).epsilon(1e-15));
    CHECK((ode.state() - sys.exact(t, x0)).cwiseAbs().maxCoeff() < 1e-8);
    CHECK((dq.state() - sys.exact(t, x0)).cwiseAbs().maxCoeff() < 1e-8);
  }
  const fc::CvodeStats s = ode.stats(), sd = dq.stats();
  CHECK(s.steps > 10);
  CHECK(s.steps < 5000);  // an explicit method would need ~ 5 * 1e4 / 2 steps for stability
  CHECK(s.jac_evals > 0);
  CHECK(s.lin_rhs_evals == 0);      // user Jacobian: no RHS calls for Jacobians
  CHECK(sd.lin_rhs_evals >= 2 * sd.jac_evals);  // DQ: n RHS calls per Jacobian
  CHECK(sd.jac_evals > 0);
  CHECK(s.last_step > 0);
  CHECK(s.last_order >= 1);
}

TEST_CASE("cvode: Adams on the harmonic oscillator, one-step mode and dense output") {
  fc::CvodeOptions opt;
  opt.method = fc::CvodeMethod::adams;
  opt.rtol = 1e-10;
  opt.atol = 1e-12;
  fc::CvodeOde<Oscillator> ode(Oscillator{}, 0.0, V2(1.0, 0.0), opt);
  int steps = 0;
  while (ode.t() < 3.0) {
    ode.step(3.0);
    ++steps;
  }
  CHECK(steps == ode.stats().steps);
  CHECK(ode.t() >= 3.0);
  // the interpolant inside the last step, and its derivative
  const double tm = ode.t() - 0.5 * ode.stats().last_step;
  CHECK(std::abs(ode.dky(tm)(0) - std::cos(tm)) < 1e-8);
  CHECK(std::abs(ode.dky(tm, 1)(0) + std::sin(tm)) < 1e-7);
  CHECK_THROWS_AS(ode.dky(ode.t() + 10.0), fc::CvodeError);
}

TEST_CASE("cvode: root finding, stop time and reinit across a discontinuity (bouncing mass)") {
  // free fall x'' = -1 from height 1 at rest; bounce with restitution e at x = 0.
  struct Fall {
    using State = V2;
    void operator()(double, const State& x, State& dx) const { dx << x(1), -1.0; }
  };
  fc::CvodeOptions opt;
  opt.rtol = 1e-10;
  opt.atol = 1e-12;
  fc::CvodeOde<Fall> ode(Fall{}, 0.0, V2(1.0, 0.0), opt);
  auto g = [](double, const double* x, double* out, void*) {
    out[0] = x[0];
    return 0;
  };
  const int falling = -1;
  ode.solver().set_roots(1, g, &falling);
  const double e = 0.5;
  double t_hit = std::sqrt(2.0), v_hit = std::sqrt(2.0);  // analytic first impact
  for (int bounce = 0; bounce < 3; ++bounce) {
    REQUIRE(ode.advance(100.0) == fc::CvodeStatus::root);
    CHECK(ode.solver().roots_found()[0] == -1);
    CHECK(ode.t() == doctest::Approx(t_hit).epsilon(1e-8));
    V2 x = ode.state();
    CHECK(x(1) == doctest::Approx(-v_hit).epsilon(1e-8));
    x(0) = 0.0;
    x(1) = -e * x(1);
    ode.reinit(ode.t(), x);
    v_hit *= e;
    t_hit += 2.0 * v_hit;
  }
  CHECK(ode.stats().reinits == 3);
  ode.solver().set_roots(0, nullptr);
  ode.solver().set_stop_time(t_hit - 0.1);
  CHECK(ode.advance(100.0) == fc::CvodeStatus::stop_time);
  CHECK(ode.t() == doctest::Approx(t_hit - 0.1).epsilon(1e-14));
  // the stop time is gone once reached
  CHECK(ode.advance(t_hit + 0.05) == fc::CvodeStatus::reached);
}

TEST_CASE("cvode: a right-hand side returning NaN gives a one-line error with the time") {
  struct Blowup {
    using State = V2;
    void operator()(double t, const State& x, State& dx) const {
      dx << x(1), t > 0.5 ? std::numeric_limits<double>::quiet_NaN() : -x(0);
    }
  };
  fc::CvodeOde<Blowup> ode(Blowup{}, 0.0, V2(1.0, 0.0));
  try {
    ode.advance(1.0);
    FAIL("no error");
  } catch (const fc::CvodeError& err) {
    const std::string msg = err.what();
    CHECK(msg.find("right-hand side returned NaN at t=0.5") == 0);
    CHECK(msg.find("state component 1") != std::string::npos);
    CHECK(msg.find('\n') == std::string::npos);
    CHECK(err.t() < 0.5 + 1e-6);
    CHECK(err.flag() < 0);
  }
  // NaN at the very first call
  struct NanNow {
    using State = V2;
    void operator()(double, const State&, State& dx) const { dx << 0.0, std::nan(""); }
  };
  fc::CvodeOde<NanNow> now(NanNow{}, 0.0, V2(1.0, 0.0));
  CHECK_THROWS_WITH_AS(now.advance(1.0), doctest::Contains("right-hand side returned NaN at t=0"), fc::CvodeError);
}

TEST_CASE("cvode: impossible tolerance and exhausted step budget name the flag and its meaning") {
  fc::CvodeOptions tiny;
  tiny.rtol = 1e-30;
  tiny.atol = 1e-300;
  fc::CvodeOde<Oscillator> a(Oscillator{}, 0.0, V2(1.0, 0.0), tiny);
  CHECK_THROWS_WITH_AS(a.advance(1.0), doctest::Contains("CV_TOO_MUCH_ACC: tolerance too small"), fc::CvodeError);

  fc::CvodeOptions one;
  one.max_steps = 1;
  fc::CvodeOde<Oscillator> b(Oscillator{}, 0.0, V2(1.0, 0.0), one);
  try {
    b.advance(100.0);
    FAIL("no error");
  } catch (const fc::CvodeError& err) {
    CHECK(err.flag_name() == "CV_TOO_MUCH_WORK");
    CHECK(std::string(err.what()).find("CVode failed at t=") == 0);
    CHECK(std::string(err.what()).find("too much work") != std::string::npos);
    CHECK(err.t() > 0.0);
    CHECK(err.t() < 100.0);
  }

  fc::CvodeOptions zero;
  zero.max_steps = 0;
  CHECK_THROWS_WITH_AS(fc::CvodeOde<Oscillator>(Oscillator{}, 0.0, V2(1.0, 0.0), zero),
                       doctest::Contains("max_steps = 0: must be >= 1"), std::invalid_argument);
  fc::CvodeOptions nojac;
  nojac.jac_eval_frequency = 0;
  CHECK_THROWS_WITH_AS(fc::CvodeOde<Oscillator>(Oscillator{}, 0.0, V2(1.0, 0.0), nojac),
                       doctest::Contains("jac_eval_frequency = 0: must be >= 1"), std::invalid_argument);
  fc::CvodeOptions neg;
  neg.rtol = -1;
  CHECK_THROWS_WITH_AS(fc::CvodeOde<Oscillator>(Oscillator{}, 0.0, V2(1.0, 0.0), neg),
                       doctest::Contains("rtol = -1: must be >= 0"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(fc::CvodeOde<Oscillator>(Oscillator{}, 0.0, V2(1.0, std::nan("")), {}),
                       doctest::Contains("x0[1] = nan is not finite"), std::invalid_argument);
}

TEST_CASE("cvode: an exception thrown by the system reaches the caller unchanged") {
  struct Throws {
    using State = V2;
    void operator()(double t, const State& x, State& dx) const {
      if (t > 0.25) throw std::domain_error("model left its domain");
      dx << x(1), -x(0);
    }
  };
  fc::CvodeOde<Throws> ode(Throws{}, 0.0, V2(1.0, 0.0));
  CHECK_THROWS_WITH_AS(ode.advance(1.0), "model left its domain", std::domain_error);
}

TEST_CASE("cvode: max_step is a number > 0, and inf lifts the bound") {
  fc::CvodeOptions zero;
  zero.max_step = 0.0;  // not a way of saying "unbounded": that is inf, the default
  CHECK_THROWS_WITH_AS(fc::CvodeOde<Oscillator>(Oscillator{}, 0.0, V2(1.0, 0.0), zero),
                       doctest::Contains("max_step = 0: must be > 0 (inf: unbounded)"), std::invalid_argument);
  CHECK(std::isinf(fc::CvodeOptions{}.max_step));
  fc::CvodeOptions opt;
  opt.max_step = 0.001;
  fc::CvodeOde<Oscillator> ode(Oscillator{}, 0.0, V2(1.0, 0.0), opt);
  ode.advance(1.0);
  const long bounded = ode.stats().steps;
  CHECK(bounded >= 1000);  // 1.0 / max_step
  ode.solver().set_max_step(std::numeric_limits<double>::infinity());
  ode.advance(2.0);
  CHECK(ode.stats().steps - bounded < 500);  // the tolerances alone decide the steps now
  CHECK(std::abs(ode.state()(0) - std::cos(2.0)) < 1e-4);
  CHECK_THROWS_WITH_AS(ode.solver().set_max_step(0.0), doctest::Contains("max_step = 0: must be > 0"),
                       std::invalid_argument);
}

TEST_CASE("cvode: init_step and max_order are unset or in range, never 0 for a default") {
  for (double h : {0.0, -1e-3, std::nan("")}) {
    fc::CvodeOptions o;
    o.init_step = h;
    const std::string want = "init_step = " + std::string(h == 0.0 ? "0" : std::isnan(h) ? "nan" : "-0.001") +
                             ": must be > 0 and finite (unset: estimated)";
    CHECK_THROWS_WITH_AS(fc::CvodeOde<Oscillator>(Oscillator{}, 0.0, V2(1.0, 0.0), o), doctest::Contains(want.c_str()),
                         std::invalid_argument);
  }
  for (int q : {0, 6}) {
    fc::CvodeOptions o;
    o.max_order = q;
    const std::string want = "max_order = " + std::to_string(q) + ": must be in [1, 5] (unset: 5)";
    CHECK_THROWS_WITH_AS(fc::CvodeOde<Oscillator>(Oscillator{}, 0.0, V2(1.0, 0.0), o), doctest::Contains(want.c_str()),
                         std::invalid_argument);
  }
  fc::CvodeOptions tight;
  tight.rtol = 1e-10;
  tight.atol = 1e-12;
  fc::CvodeOde<Oscillator> free_order(Oscillator{}, 0.0, V2(1.0, 0.0), tight);
  free_order.advance(2.0);
  CHECK(free_order.stats().last_order > 2);  // a smooth problem at a tight tolerance climbs the orders
  tight.max_order = 2;
  tight.init_step = 1e-6;
  fc::CvodeOde<Oscillator> capped(Oscillator{}, 0.0, V2(1.0, 0.0), tight);
  capped.advance(2.0);
  CHECK(capped.stats().last_order <= 2);
  CHECK(capped.stats().steps > free_order.stats().steps);
  CHECK(std::abs(capped.state()(0) - std::cos(2.0)) < 1e-7);
}

TEST_CASE("cvode: per-component absolute tolerances and max step are honoured") {
  fc::CvodeOptions opt;
  opt.atol_vec = {1e-12, 1e-12};
  opt.rtol = 1e-10;
  opt.max_step = 0.01;
  fc::CvodeOde<Oscillator> ode(Oscillator{}, 0.0, V2(1.0, 0.0), opt);
  ode.advance(1.0);
  CHECK(ode.stats().steps >= 100);  // 1.0 / max_step
  CHECK(std::abs(ode.state()(0) - std::cos(1.0)) < 1e-8);
  opt.atol_vec = {1e-12};
  CHECK_THROWS_WITH_AS(fc::CvodeOde<Oscillator>(Oscillator{}, 0.0, V2(1.0, 0.0), opt),
                       doctest::Contains("atol has 1 components: the system has 2 states"), std::invalid_argument);
}
