#include <cmath>
#include <string>

#include <doctest/doctest.h>

#include "frictionctl/friction/stick_slip.hpp"
#include "frictionctl/integrate/rk4.hpp"
#include "frictionctl/io/params_io.hpp"

using frictionctl::StickSlip;
using frictionctl::StickSlipParams;
using frictionctl::Vec;

namespace {

doctest::Approx rel(double x, double eps) { return doctest::Approx(x).epsilon(eps).scale(0.0); }

constexpr double kPi = 3.14159265358979323846;

StickSlipParams<double> sample_params() {
  StickSlipParams<double> p;
  p.tau_st = 2.0;
  p.k_vis = 0.3;
  p.tau_c = 0.6;
  p.T0 = 20.0;
  p.beta1 = 0.25;
  p.beta2 = 3.0;
  p.beta3 = 0.4;
  return p;
}

}  // namespace

TEST_CASE("stick-slip: sliding force matches eq. (5)-(6) at hand-computed points") {
  const StickSlip<double> m(sample_params());
  // v = 0.05, q = 0.2: 2 + 0.015 - 0.6 (1 - e^-1) + 0.25 sin(1.0)
  CHECK(m.force(0.05, 0.2) == rel(2.0 + 0.015 - 0.6 * (1.0 - std::exp(-1.0)) + 0.25 * std::sin(1.0), 1e-14));
  // v = -0.1, q = -1: -(2 - 0.6 (1 - e^-2) + 0.25 sin(-2.6)) - 0.03
  CHECK(m.force(-0.1, -1.0) ==
        rel(-(2.0 - 0.6 * (1.0 - std::exp(-2.0)) + 0.25 * std::sin(-2.6)) - 0.03, 1e-14));
  CHECK(m.tau_pm(0.5) == rel(0.25 * std::sin(1.9), 1e-14));
  // The applied force enters only at rest: the chapter's (1 - sign(v)) would add 2 tau_i for v < 0.
  CHECK(m.force(-0.1, -1.0, 50.0) == m.force(-0.1, -1.0, 0.0));
  CHECK(m.force(0.1, -1.0, 50.0) == m.force(0.1, -1.0, 0.0));
}

TEST_CASE("stick-slip: at rest the applied force is balanced up to the position-dependent breakaway") {
  const StickSlip<double> m(sample_params());
  for (const double q : {-1.0, 0.0, 0.3, 2.0}) {
    const double fb = 2.0 + 0.25 * std::sin(3.0 * q + 0.4);
    CHECK(m.breakaway(q) == rel(fb, 1e-14));
    CHECK(m.force(0.0, q, 0.9 * fb) == 0.9 * fb);
    CHECK(m.force(0.0, q, -3.0 * fb) == -fb);
    // Continuity of the law: breakaway equals the limit of sliding friction as v -> 0+.
    CHECK(m.force(1e-12, q) == rel(fb, 1e-9));
    // A 0.5 kg block released at q under a force just below / above breakaway (RK4, h = 1e-4).
    for (const double k : {0.98, 1.02}) {
      const double fa = k * fb;
      Vec<double, 2> s;
      s << q, 0.0;
      auto rhs = [&](double, const Vec<double, 2>& y, Vec<double, 2>& dy) {
        dy(0) = y(1);
        dy(1) = (fa - m.force(y(1), y(0), fa)) / 0.5;
      };
      frictionctl::rk4_integrate(rhs, 0.0, 0.5, s, 5000);
      if (k < 1.0) {
        CHECK(s(0) == q);
        CHECK(s(1) == 0.0);
        CHECK(m.sticks(0.0, q, fa));
      } else {
        CHECK(s(1) > 1e-3);
        CHECK_FALSE(m.sticks(0.0, q, fa));
      }
    }
  }
}

TEST_CASE("stick-slip: steady_force is the position average of the sliding force") {
  const StickSlip<double> m(sample_params());
  for (const double v : {-2.0, -0.03, 1e-3, 0.1, 5.0}) {
    const int n = 4000;
    double mean = 0.0;
    for (int i = 0; i < n; ++i) mean += m.force(v, (2.0 * kPi / 3.0) * i / n) / n;
    CHECK(m.steady_force(v) == rel(mean, 1e-12));
  }
}

TEST_CASE("stick-slip: with valid parameters sliding friction opposes motion at every position") {
  StickSlipParams<double> p = sample_params();
  p.beta1 = p.tau_st - p.tau_c;  // the largest amplitude validate() admits
  REQUIRE(p.validate().ok());
  const StickSlip<double> m(p);
  for (double v = 1e-6; v < 1e3; v *= 2.3)
    for (int i = 0; i < 100; ++i) {
      const double q = 0.0713 * i;
      CHECK(m.force(v, q) * v >= 0.0);
      CHECK(m.force(-v, q) == -m.force(v, q));
    }
}

TEST_CASE("stick-slip: validate names the bad field") {
  StickSlipParams<double> p;
  CHECK(p.validate().ok());
  p.tau_c = 2.0;
  CHECK(frictionctl::io::format_error(p.validate()) == "tau_c = 2: must be <= tau_st");
  p = {};
  p.beta1 = 1.2;
  CHECK(frictionctl::io::format_error(p.validate()) == "beta1 = 1.2: must be <= tau_st - tau_c");
  p = {};
  p.T0 = 0.0;
  CHECK(std::string(p.validate().field) == "T0");
  p = {};
  p.beta2 = std::nan("");
  CHECK(std::string(p.validate().field) == "beta2");
  p = {};
  p.k_vis = -0.1;
  CHECK(std::string(p.validate().field) == "k_vis");
}
