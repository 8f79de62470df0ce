#include <cmath>

#include <doctest/doctest.h>

#include "frictionctl/core/types.hpp"
#include "frictionctl/integrate/rk4.hpp"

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
