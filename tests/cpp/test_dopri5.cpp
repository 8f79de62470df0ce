// DOPRI5 against truths nobody here chose: closed-form solutions, the method's orders (5 for the
// step, 4 for the dense output), the periodicity of the Arenstorf orbit, Hairer's stiffness test,
// and the root finder on its dense output against closed-form crossing times.
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Core>

#include <doctest/doctest.h>

#include "frictionctl/core/types.hpp"
#include "frictionctl/integrate/dop853_roots.hpp"
#include "frictionctl/integrate/dopri5.hpp"

namespace {
using V1 = frictionctl::Vec<double, 1>;
using V2 = frictionctl::Vec<double, 2>;
using V4 = frictionctl::Vec<double, 4>;
using frictionctl::Dop853Status;
using frictionctl::Dopri5;
using frictionctl::Dopri5Options;

auto oscillator = [](double, const V2& x, V2& dx) noexcept { dx << x(1), -x(0); };
using Osc = Dopri5<decltype(oscillator), V2>;

Dopri5Options<double> with_tol(double rtol) {
  Dopri5Options<double> o;
  o.rtol = rtol;
  return o;
}
}  // namespace

TEST_CASE("dopri5: the global error follows the tolerance on the harmonic oscillator") {
  for (double tol : {1e-4, 1e-6, 1e-8, 1e-10}) {
    Osc s(oscillator, 0.0, V2(1.0, 0.0), V2::Constant(tol), with_tol(tol));
    double err = 0.0;
    V2 x;
    for (int k = 1; k <= 400; ++k) {
      const double t = 0.05 * k;
      REQUIRE(s.advance(t, 20.0, x) == Dop853Status::ok);
      err = std::max(err, std::hypot(x(0) - std::cos(t), x(1) + std::sin(t)));
    }
    CAPTURE(tol);
    CHECK(err < 10.0 * tol);
    CHECK(err > 0.01 * tol);
  }
}

TEST_CASE("dopri5: order 5 for the steps, order 4 for the dense output") {
  // Steps forced to h by max_step with a tolerance that never rejects them.
  auto run = [](double h, double& err_end, double& err_mid) {
    auto o = with_tol(1.0);
    o.max_step = h;
    Osc s(oscillator, 0.0, V2(1.0, 0.0), V2::Constant(1.0), o);
    V2 x;
    REQUIRE(s.advance(4.0, 4.0, x) == Dop853Status::ok);
    CHECK(s.stats().rejected == 0);
    err_end = std::hypot(x(0) - std::cos(4.0), x(1) + std::sin(4.0));
    const double tm = s.t_old() + 0.37 * (s.t() - s.t_old());
    V2 xm;
    s.interpolate(tm, xm);
    err_mid = std::hypot(xm(0) - std::cos(tm), xm(1) + std::sin(tm));
  };
  double e1, m1, e2, m2;
  run(0.1, e1, m1);
  run(0.05, e2, m2);
  CHECK(std::log2(e1 / e2) == doctest::Approx(5.0).epsilon(0.06));
  // the interpolant's own error is O(h^5) locally (order 4), on top of the propagated O(h^5) one
  CHECK(std::log2(m1 / m2) > 4.0);
}

TEST_CASE("dopri5: the Arenstorf orbit closes after one period, 6 right-hand sides a step") {
  const double mu = 0.012277471, mup = 1.0 - mu;
  auto f = [=](double, const V4& y, V4& dy) noexcept {
    const double d1 = std::pow((y(0) + mu) * (y(0) + mu) + y(1) * y(1), 1.5);
    const double d2 = std::pow((y(0) - mup) * (y(0) - mup) + y(1) * y(1), 1.5);
    dy << y(2), y(3), y(0) + 2.0 * y(3) - mup * (y(0) + mu) / d1 - mu * (y(0) - mup) / d2,
        y(1) - 2.0 * y(2) - mup * y(1) / d1 - mu * y(1) / d2;
  };
  const double T = 17.0652165601579625588917206249;
  const V4 y0(0.994, 0.0, 0.0, -2.00158510637908252240537862224);
  double prev = 1.0;
  for (double tol : {1e-7, 1e-9, 1e-11}) {
    Dopri5<decltype(f), V4> s(f, 0.0, y0, V4::Constant(tol), with_tol(tol));
    V4 y;
    REQUIRE(s.advance(T, T, y) == Dop853Status::ok);
    const double err = (y - y0).norm();
    CAPTURE(tol);
    CHECK(err < 1e5 * tol);
    CHECK(err < prev);
    prev = err;
    // FSAL: 6 right-hand sides an attempted step, 2 for the start (the derivative, the first-step
    // guess); the dense output costs none
    const auto& st = s.stats();
    CHECK(st.rhs_evals == 6 * st.steps + 2);
    CHECK(st.dense_steps == 0);
  }
}

TEST_CASE("dopri5: a given first step and beta = 0 (the classical control) are used") {
  auto o = with_tol(1e-8);
  o.guess_first_step = false;
  o.first_step = 1e-3;
  o.beta = 0.0;
  Osc s(oscillator, 0.0, V2(1.0, 0.0), V2::Constant(1e-8), o);
  CHECK(s.next_step() == 1e-3);
  REQUIRE(s.step(10.0) == Dop853Status::ok);
  CHECK(s.t() == 1e-3);
  CHECK(s.stats().rhs_evals == 7);  // no first-step guess: 1 for the start, 6 for the step
  // the classical control grows the step by 0.9 err^(-1/5), at most 10x
  V2 x;
  REQUIRE(s.advance(20.0, 20.0, x) == Dop853Status::ok);
  CHECK(std::hypot(x(0) - std::cos(20.0), x(1) + std::sin(20.0)) < 1e-6);
}

TEST_CASE("dopri5: a stiff problem is reported, not ground through") {
  auto f = [](double t, const V1& y, V1& dy) noexcept { dy(0) = -1e6 * (y(0) - std::cos(t)); };
  Dopri5<decltype(f), V1> s(f, 0.0, V1(0.0), V1::Constant(1e-9), with_tol(1e-6));
  V1 y;
  CHECK(s.advance(10.0, 10.0, y) == Dop853Status::stiff);
  CHECK(s.stiff());
  CHECK(s.stiff_time() < 0.1);
  CHECK(s.stiffness_estimate() > 3.25);
}

TEST_CASE("dopri5: a blow-up stops with a status near the singularity") {
  auto f = [](double, const V1& y, V1& dy) noexcept { dy(0) = y(0) * y(0); };
  Dopri5<decltype(f), V1> s(f, 0.0, V1(1.0), V1::Constant(1e-10), with_tol(1e-10));
  V1 y;
  const Dop853Status st = s.advance(2.0, 2.0, y);
  CAPTURE(std::string(frictionctl::to_string(st)));
  CHECK(st != Dop853Status::ok);
  CHECK(std::abs(s.t() - 1.0) < 1e-3);
}

TEST_CASE("dopri5: restarts and stop times: a kink at t = 1 is stepped onto exactly") {
  double kick = 0.0;
  auto f = [&kick](double, const V1& x, V1& dx) noexcept { dx(0) = kick > 0 ? 1.0 : -x(0); };
  Dopri5<decltype(f), V1> s(f, 0.0, V1(1.0), V1::Constant(1e-12), with_tol(1e-12));
  V1 x;
  REQUIRE(s.advance(1.0, 1.0, x) == Dop853Status::ok);
  CHECK(s.t() == 1.0);
  kick = 1.0;
  s.reinit(1.0, x);
  REQUIRE(s.advance(2.0, 2.0, x) == Dop853Status::ok);
  CHECK(x(0) == doctest::Approx(std::exp(-1.0) + 1.0).epsilon(1e-10));
  CHECK(s.stats().restarts == 1);
}

TEST_CASE("dopri5: noexcept follows the right-hand side, and its exception propagates") {
  static_assert(noexcept(std::declval<Osc&>().step(1.0)), "a noexcept right-hand side gives a noexcept step");
  struct Boom : std::runtime_error {
    using std::runtime_error::runtime_error;
  };
  int calls = 0;
  auto g = [&calls](double, const V2& x, V2& dx) {
    if (++calls > 30) throw Boom("from the right-hand side");
    dx << x(1), -x(0);
  };
  using G = Dopri5<decltype(g), V2>;
  static_assert(!noexcept(std::declval<G&>().step(1.0)), "a throwing right-hand side gives a throwing step");
  G s(g, 0.0, V2(1.0, 0.0), V2::Constant(1e-8), with_tol(1e-8));
  V2 x;
  CHECK_THROWS_AS(s.advance(100.0, 100.0, x), Boom);
}

TEST_CASE("dopri5: a right-hand side that move-assigns its output (a dynamic vector takes another buffer)") {
  // fc.integrate's Python plants write their derivative so; the stages must be read after each call
  using VX = Eigen::VectorXd;
  auto f = [](double, const VX& x, VX& dx) {
    VX out(2);
    out << x(1), -x(0);
    dx = std::move(out);
  };
  const VX x0 = (VX(2) << 1.0, 0.0).finished();
  Dopri5<decltype(f), VX> s(f, 0.0, x0, VX::Constant(2, 1e-10), with_tol(1e-10));
  VX x(2);
  REQUIRE(s.advance(5.0, 5.0, x) == Dop853Status::ok);
  CHECK(std::hypot(x(0) - std::cos(5.0), x(1) + std::sin(5.0)) < 1e-8);
  CHECK(s.stats().rejected < 5);
}

TEST_CASE("dopri5: float") {
  using F2 = frictionctl::Vec<float, 2>;
  auto f = [](float, const F2& x, F2& dx) noexcept { dx << x(1), -x(0); };
  Dopri5Options<float> o;
  o.rtol = 1e-5f;
  Dopri5<decltype(f), F2> s(f, 0.0f, F2(1.0f, 0.0f), F2::Constant(1e-5f), o);
  F2 x = F2::Zero();
  REQUIRE(s.advance(2.0f, 2.0f, x) == Dop853Status::ok);
  CHECK(std::hypot(x(0) - std::cos(2.0f), x(1) + std::sin(2.0f)) < 1e-4f);
}

TEST_CASE("dopri5 roots: the falling crossings of cos t at their closed-form times") {
  // cos t falls through 0 at pi/2 + 2 pi k (rising crossings are not roots); located on the
  // 4th-order dense output of the steps
  const double pi = std::acos(-1.0), rtol = 1e-9;
  Osc s(oscillator, 0.0, V2(1.0, 0.0), V2::Constant(rtol), with_tol(rtol));
  frictionctl::Dop853Roots<V2, 4> roots(1);
  auto g = [](double, const V2& x, double* out) { out[0] = x(0); };
  roots.start(0.0, V2(1.0, 0.0), g);
  int found = 0;
  while (s.t() < 20.0) {
    REQUIRE(s.step(20.0) == Dop853Status::ok);
    for (bool crossed = roots.check(s, g); crossed; crossed = roots.resume(s, g)) {
      const double exact = pi / 2 + 2 * pi * found;
      CHECK(std::abs(roots.t() - exact) < 1e-7);
      ++found;
    }
  }
  CHECK(found == 3);  // pi/2 + 2 pi k < 20: k = 0, 1, 2
}
