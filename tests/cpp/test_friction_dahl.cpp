#include <cmath>
#include <string>

#include <doctest/doctest.h>

#include "frictionctl/friction/dahl.hpp"
#include "frictionctl/integrate/rk4.hpp"
#include "frictionctl/io/params_io.hpp"

using frictionctl::Dahl;
using frictionctl::DahlParams;
using frictionctl::Vec;

namespace {

doctest::Approx rel(double x, double eps) { return doctest::Approx(x).epsilon(eps).scale(0.0); }

constexpr double kPi = 3.14159265358979323846;

Dahl<double> dahl(double delta, double sigma0 = 1e5, double Fc = 1.0) {
  DahlParams<double> p;
  p.delta = delta;
  p.sigma0 = sigma0;
  p.Fc = Fc;
  return Dahl<double>(p);
}

}  // namespace

TEST_CASE("dahl: delta = 1 from rest at constant v > 0 follows Fc (1 - exp(-sigma0 x / Fc))") {
  const Dahl<double> m = dahl(1.0, 2e4, 0.8);
  for (const double v : {1e-4, 0.3}) {
    Vec<double, 1> F = Vec<double, 1>::Zero();
    auto f = [&](double, const Vec<double, 1>& z, Vec<double, 1>& dz) { dz = m.dz(z, v); };
    const double x_end = 5.0 * 0.8 / 2e4, h = x_end / v / 500.0;
    for (int i = 1; i <= 500; ++i) {
      frictionctl::rk4_step(f, (i - 1) * h, F, h);
      const double x = v * i * h;
      CHECK(F(0) == rel(0.8 * (1.0 - std::exp(-2e4 * x / 0.8)), 1e-9));
    }
    // The exact step reproduces the law in one go.
    CHECK(m.advance(Vec<double, 1>::Zero(), v, x_end / v)(0) == rel(0.8 * (1.0 - std::exp(-5.0)), 1e-14));
  }
}

TEST_CASE("dahl: delta = 2 follows F = Fc sigma0 x / (Fc + sigma0 x), advance is exact for other deltas") {
  const Dahl<double> m2 = dahl(2.0);
  Vec<double, 1> F = Vec<double, 1>::Zero();
  const double v = 2e-3, h = 1e-7;
  auto f = [&](double, const Vec<double, 1>& z, Vec<double, 1>& dz) { dz = m2.dz(z, v); };
  frictionctl::rk4_integrate(f, 0.0, 2000 * h, F, 2000);
  const double x = v * 2000 * h;
  CHECK(F(0) == rel(1e5 * x / (1.0 + 1e5 * x), 1e-9));
  CHECK(m2.advance(Vec<double, 1>::Zero(), v, 2000 * h)(0) == rel(1e5 * x / (1.0 + 1e5 * x), 1e-12));

  // Other exponents and starting points on either side of the limit, both directions.
  for (const double delta : {0.5, 0.8, 1.5, 3.0}) {
    const Dahl<double> m = dahl(delta);
    for (const double F0 : {-1.3, -0.2, 0.6, 1.4}) {
      for (const double vv : {-1e-3, 5e-4}) {
        Vec<double, 1> Fr;
        Fr(0) = F0;
        auto g = [&](double, const Vec<double, 1>& z, Vec<double, 1>& dz) { dz = m.dz(z, vv); };
        const double T = 2e-2;
        frictionctl::rk4_integrate(g, 0.0, T, Fr, 40000);
        Vec<double, 1> Fa;
        Fa(0) = F0;
        CHECK(m.advance(Fa, vv, T)(0) == doctest::Approx(Fr(0)).epsilon(1e-8));
      }
    }
  }
}

TEST_CASE("dahl: memory at rest, limit in sliding, closed hysteresis loop with the analytic area") {
  const Dahl<double> m = dahl(1.0);
  Vec<double, 1> F;
  F(0) = 0.37;
  CHECK(m.dz(F, 0.0)(0) == 0.0);  // no motion, no change: friction is remembered
  CHECK(m.force(F, 0.0) == 0.37);
  CHECK(m.dz(m.steady_state(0.2), 0.2)(0) == 0.0);
  CHECK(m.steady_force(-0.2) == -1.0);

  // Periodic x = A sin(w t): with a = Fc/sigma0 the periodic loop has area
  // W = 2 sigma0 [2 A a - (a + F_a/sigma0) a (1 - exp(-2A/a))], F_a = Fc tanh(A/a).
  const double A = 2e-5, w = 3.0, a = 1e-5, Fa = std::tanh(A / a);
  const double W_pred = 2.0 * 1e5 * (2.0 * A * a - (a + Fa / 1e5) * a * (1.0 - std::exp(-2.0 * A / a)));
  const int n = 20000;
  const double period = 2.0 * kPi / w, h = period / n;
  F(0) = 0.0;
  double area = 0.0, F_start = 0.0, F_peak = 0.0;
  for (int c = 0; c < 6; ++c) {
    area = 0.0;
    F_start = F(0);
    for (int i = 0; i < n; ++i) {
      const double t = c * period + i * h;
      const double F0 = F(0);
      F = m.advance(F, A * w * std::cos(w * (t + 0.5 * h)), h);
      area += 0.5 * (F0 + F(0)) * A * (std::sin(w * (t + h)) - std::sin(w * t));
      F_peak = std::max(F_peak, F(0));
    }
  }
  CHECK(area == rel(W_pred, 1e-4));
  CHECK(F_peak == rel(Fa, 1e-4));
  CHECK(std::abs(F(0) - F_start) < 1e-6);
}

TEST_CASE("dahl: validate names the bad field") {
  DahlParams<double> p;
  CHECK(p.validate().ok());
  p.delta = 0.0;
  CHECK(frictionctl::io::format_error(p.validate()) == "delta = 0: must be > 0");
  p = {};
  p.sigma0 = -5.0;
  CHECK(std::string(p.validate().field) == "sigma0");
  p = {};
  p.Fc = INFINITY;
  CHECK(frictionctl::io::format_error(p.validate()) == "Fc = inf: must be finite");
}
