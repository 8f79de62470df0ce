#include <cmath>
#include <stdexcept>
#include <string>

#include <doctest/doctest.h>

#include "frictionctl/core/types.hpp"
#include "frictionctl/integrate/rk4.hpp"
#include "frictionctl/plants/chained.hpp"

using V2 = frictionctl::Vec<double, 2>;

// Harmonic oscillator x'' = -x from (1, 0): exact solution (cos t, -sin t).
static double rk4_error(int n) {
  auto f = [](double, const V2& x, V2& dx) { dx << x(1), -x(0); };
  V2 x(1.0, 0.0);
  frictionctl::rk4_integrate(f, 0.0, 2.0, x, n);
  return std::hypot(x(0) - std::cos(2.0), x(1) + std::sin(2.0));
}

TEST_CASE("rk4: fourth-order convergence on the harmonic oscillator") {
  double prev = rk4_error(10);
  for (int n = 20; n <= 160; n *= 2) {
    const double err = rk4_error(n);
    const double order = std::log2(prev / err);
    CHECK(order == doctest::Approx(4.0).epsilon(0.03));
    prev = err;
  }
  CHECK(rk4_error(160) < 1e-9);
}

// A right-hand side that may throw (a Python callback, user code) must reach the caller as an
// exception; a noexcept RK4 would call std::terminate instead.
TEST_CASE("rk4: noexcept follows the right-hand side, and its exception propagates unchanged") {
  struct Boom : std::runtime_error {
    using std::runtime_error::runtime_error;
  };
  auto nothrow_f = [](double, const V2& x, V2& dx) noexcept { dx << x(1), -x(0); };
  int calls = 0;
  auto throwing_f = [&calls](double t, const V2& x, V2& dx) {
    if (++calls == 7) throw Boom("rhs failed at t=" + std::to_string(t));
    dx << x(1), -x(0);
  };
  V2 x(1.0, 0.0);
  CHECK(noexcept(frictionctl::rk4_step(nothrow_f, 0.0, x, 0.1)));
  CHECK(noexcept(frictionctl::rk4_integrate(nothrow_f, 0.0, 1.0, x, 10)));
  CHECK_FALSE(noexcept(frictionctl::rk4_step(throwing_f, 0.0, x, 0.1)));
  CHECK_FALSE(noexcept(frictionctl::rk4_integrate(throwing_f, 0.0, 1.0, x, 10)));
  CHECK_THROWS_AS(frictionctl::rk4_integrate(throwing_f, 0.0, 1.0, x, 10), Boom);
  // the failing (second) step left x where the first step put it
  V2 once(1.0, 0.0);
  frictionctl::rk4_step(nothrow_f, 0.0, once, 0.1);
  CHECK(x(0) == once(0));
  CHECK(x(1) == once(1));
}

TEST_CASE("chained plant: noexcept follows f and g, and a throwing f propagates") {
  using frictionctl::make_chained;
  auto ok = make_chained<double, 2>([](const V2& x, double d) noexcept { return V2(x(1), d); },
                                    [](const V2&) noexcept { return V2(1.0, 1.0); });
  auto bad = make_chained<double, 2>([](const V2&, double) -> V2 { throw std::domain_error("f(x, d) failed"); },
                                     [](const V2&) { return V2(1.0, 1.0); });
  V2 x(0.1, 0.2), dx;
  CHECK(noexcept(ok.deriv(x, 0.0, 0.0, dx)));
  CHECK_FALSE(noexcept(bad.deriv(x, 0.0, 0.0, dx)));
  CHECK_THROWS_WITH_AS(bad.deriv(x, 0.0, 0.0, dx), "f(x, d) failed", std::domain_error);
  auto f = [&bad](double, const V2& xs, V2& d) { bad.deriv(xs, 0.0, 0.0, d); };
  CHECK_THROWS_AS(frictionctl::rk4_integrate(f, 0.0, 1.0, x, 4), std::domain_error);
}
