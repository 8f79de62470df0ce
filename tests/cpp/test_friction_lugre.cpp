#include <cmath>
#include <limits>
#include <string>

#include <doctest/doctest.h>

#include "frictionctl/friction/lugre.hpp"
#include "frictionctl/integrate/rk4.hpp"
#include "frictionctl/io/params_io.hpp"

using frictionctl::LuGre;
using frictionctl::LuGreParams;
using frictionctl::Vec;

namespace {

// doctest::Approx adds 1.0 to its tolerance scale, which makes it absolute for micro-metre
// quantities; this one is purely relative.
doctest::Approx rel(double x, double eps) { return doctest::Approx(x).epsilon(eps).scale(0.0); }

}  // namespace

namespace {

constexpr double kPi = 3.14159265358979323846;

// Integrates z at constant v with RK4 (an integrator independent of LuGre::advance) to rest.
double settled_force(const LuGre<double>& m, double v) {
  const double rate = m.params().sigma0 * std::abs(v) / m.g(v);
  Vec<double, 1> z = Vec<double, 1>::Zero();
  auto f = [&](double, const Vec<double, 1>& zz, Vec<double, 1>& dzz) { dzz = m.dz(zz, v); };
  frictionctl::rk4_integrate(f, 0.0, 40.0 / rate, z, 400);
  CHECK(std::abs(m.dz(z, v)(0)) < 1e-12 * std::abs(v));
  return m.force(z, v);
}

}  // namespace

TEST_CASE("lugre: z integrated to rest gives F_ss = g(v) sign(v) + sigma2 v") {
  LuGreParams<double> p;
  for (const double vd : {std::numeric_limits<double>::infinity(), 2e-3}) {
    p.vd = vd;
    const LuGre<double> m(p);
    for (const double v : {-0.5, -3e-3, -1e-3, -2e-4, 1e-5, 4e-4, 1e-3, 2e-3, 0.1, 2.0}) {
      const double rs = v / p.vs;
      const double expected = (p.Fc + (p.Fs - p.Fc) * std::exp(-rs * rs)) * (v > 0 ? 1.0 : -1.0) + p.sigma2 * v;
      CHECK(settled_force(m, v) == rel(expected, 1e-10));
      CHECK(m.steady_force(v) == rel(expected, 1e-14));
    }
  }
}

TEST_CASE("lugre: advance is exact at constant v and second order with v at the midpoint") {
  const LuGre<double> m;
  Vec<double, 1> z0;
  z0(0) = -4e-6;
  // Constant v: compare one exponential step with a fine RK4 solution.
  for (const double v : {-2e-3, 5e-4, 0.3}) {
    const double h = 3.0 * m.g(v) / (m.params().sigma0 * std::abs(v));
    Vec<double, 1> z = z0;
    auto f = [&](double, const Vec<double, 1>& zz, Vec<double, 1>& dzz) { dzz = m.dz(zz, v); };
    frictionctl::rk4_integrate(f, 0.0, h, z, 2000);
    CHECK(m.advance(z0, v, h)(0) == rel(z(0), 1e-12));
  }
  // v(t) = V sin(w t) through the Stribeck region: halving the step divides the error by ~4.
  const double V = 3e-3, w = 2.0 * kPi * 5.0, T = 0.2;
  auto vel = [&](double t) { return V * std::sin(w * t); };
  Vec<double, 1> zref = Vec<double, 1>::Zero();
  auto f = [&](double t, const Vec<double, 1>& zz, Vec<double, 1>& dzz) { dzz = m.dz(zz, vel(t)); };
  frictionctl::rk4_integrate(f, 0.0, T, zref, 400000);
  double err[2];
  for (int k = 0; k < 2; ++k) {
    const int n = 2000 << k;
    const double h = T / n;
    Vec<double, 1> z = Vec<double, 1>::Zero();
    for (int i = 0; i < n; ++i) z = m.advance(z, vel((i + 0.5) * h), h);
    err[k] = std::abs(z(0) - zref(0));
  }
  CHECK(err[0] < 1e-3 * m.params().Fs / m.params().sigma0);
  CHECK(err[0] / err[1] == rel(4.0, 0.25));
}

TEST_CASE("lugre: pre-sliding under a force ramp below breakaway follows the Dahl-like law, bounded") {
  // A 1 kg block, force ramped slowly to f_end < Fs: the block creeps by micro-metres and stops.
  // Quasi-statically (v << vs, so g ~ Fs, inertia and damping negligible) F = sigma0 z = f and
  // dz/dx = 1 - sigma0 z / Fs, hence x = -(Fs/sigma0) ln(1 - f/Fs).
  const LuGre<double> m;
  const auto& p = m.params();
  const double mass = 1.0, t_ramp = 2.0;
  auto run = [&](double f_end, double t_end) {
    Vec<double, 3> x = Vec<double, 3>::Zero();  // position, velocity, z
    double x_max = 0.0;
    auto rhs = [&](double t, const Vec<double, 3>& s, Vec<double, 3>& ds) {
      const double fa = f_end * std::min(t / t_ramp, 1.0);
      Vec<double, 1> z;
      z(0) = s(2);
      ds(0) = s(1);
      ds(1) = (fa - m.force(z, s(1))) / mass;
      ds(2) = m.dz(z, s(1))(0);
    };
    const double h = 1e-4;
    for (int i = 0; i * h < t_end; ++i) {
      frictionctl::rk4_step(rhs, i * h, x, h);
      x_max = std::max(x_max, std::abs(x(0)));
    }
    return std::pair<Vec<double, 3>, double>(x, x_max);
  };
  for (const double f_end : {0.5, 1.0, 1.3}) {
    const auto [s, x_max] = run(f_end, t_ramp + 0.5);
    const double x_pred = -(p.Fs / p.sigma0) * std::log(1.0 - f_end / p.Fs);
    CHECK(s(0) == rel(x_pred, 0.02));
    CHECK(x_max < 50e-6);                 // micro-metres
    CHECK(std::abs(s(1)) < 1e-7);         // at rest again
    CHECK(p.sigma0 * s(2) == rel(f_end, 1e-4));  // the bristles carry the load
  }
  // Above breakaway the same block slides away: millimetres within the same time.
  const auto [s, x_max] = run(1.6, t_ramp + 0.5);
  CHECK(s(0) > 1e-3);
  CHECK(x_max > 1e-3);
}

TEST_CASE("lugre: hysteresis loop under a periodic micro-displacement has the Dahl area and closes") {
  // x(t) = A sin(w t), slow (v << vs): LuGre reduces to dz/dx = 1 - sigma0 z sign(v) / Fs, whose
  // periodic branches are z(x) = a - (a + z_a) exp(-(x + A)/a) (rightward) with a = Fs/sigma0,
  // z_a = a tanh(A/a); the loop area is W = 2 sigma0 [2 A a - (a + z_a) a (1 - exp(-2A/a))].
  const LuGre<double> m;
  const auto& p = m.params();
  const double A = 5e-6, w = 2.0 * kPi * 0.02, period = 2.0 * kPi / w;
  const double a = p.Fs / p.sigma0, za = a * std::tanh(A / a);
  const double W_pred = 2.0 * p.sigma0 * (2.0 * A * a - (a + za) * a * (1.0 - std::exp(-2.0 * A / a)));
  const int n_cycles = 8, n_per = 5000;
  const double h = period / n_per;
  auto vel = [&](double t) { return A * w * std::cos(w * t); };
  Vec<double, 1> z = Vec<double, 1>::Zero();
  auto f = [&](double t, const Vec<double, 1>& zz, Vec<double, 1>& dzz) { dzz = m.dz(zz, vel(t)); };
  double F_cycle_start[n_cycles + 1] = {};
  double area_last = 0.0, F_max = 0.0;
  for (int c = 0; c < n_cycles; ++c) {
    F_cycle_start[c] = m.force(z, vel(c * period));
    double area = 0.0;
    for (int i = 0; i < n_per; ++i) {
      const double t = c * period + i * h;
      const double F0 = m.force(z, vel(t));
      const double x0 = A * std::sin(w * t);
      frictionctl::rk4_step(f, t, z, h);
      const double F1 = m.force(z, vel(t + h));
      area += 0.5 * (F0 + F1) * (A * std::sin(w * (t + h)) - x0);  // trapezoidal oint F dx
      if (c == n_cycles - 1) F_max = std::max(F_max, std::abs(F1));
    }
    area_last = area;
  }
  F_cycle_start[n_cycles] = m.force(z, vel(n_cycles * period));
  CHECK(area_last > 0.0);                               // dissipative
  CHECK(area_last < 4.0 * p.Fs * A);                    // inside the bounding rectangle
  CHECK(area_last == rel(W_pred, 0.01));
  CHECK(F_max == rel(p.sigma0 * za, 0.01));
  CHECK(std::abs(F_cycle_start[n_cycles] - F_cycle_start[n_cycles - 1]) < 1e-4 * F_max);  // closes
  CHECK(F_max < p.Fs);                                  // never reaches sliding
}

TEST_CASE("lugre: at its steady state force equals steady_force, opposing motion") {
  const LuGre<double> m;
  for (double v = 1e-6; v < 10.0; v *= 1.9) {
    for (const double s : {-1.0, 1.0}) {
      const auto z = m.steady_state(s * v);
      CHECK(m.dz(z, s * v)(0) == doctest::Approx(0.0).epsilon(1e-12).scale(v));
      CHECK(m.force(z, s * v) == rel(m.steady_force(s * v), 1e-12));
      CHECK(m.steady_force(s * v) * s > 0.0);
    }
  }
  CHECK(m.g(0.0) == doctest::Approx(m.params().Fs));
  CHECK(m.g(1.0) == doctest::Approx(m.params().Fc));
}

TEST_CASE("lugre: the passive damping variant rolls sigma1 off with |v|") {
  LuGreParams<double> p;
  p.vd = 1e-3;
  const LuGre<double> m(p);
  CHECK(m.sigma1(0.0) == doctest::Approx(p.sigma1));
  CHECK(m.sigma1(1e-3) == doctest::Approx(p.sigma1 / std::exp(1.0)));
  CHECK(m.sigma1(-1e-2) < 1e-40);
  CHECK(LuGre<double>().sigma1(5.0) == p.sigma1);
}

TEST_CASE("lugre: validate names the bad field") {
  LuGreParams<double> p;
  CHECK(p.validate().ok());
  p.sigma0 = 0.0;
  CHECK(frictionctl::io::format_error(p.validate()) == "sigma0 = 0: must be > 0");
  p = {};
  p.sigma1 = -1.0;
  CHECK(std::string(p.validate().field) == "sigma1");
  p = {};
  p.Fs = 0.9;
  CHECK(frictionctl::io::format_error(p.validate()) == "Fs = 0.9: must be >= Fc");
  p = {};
  p.vs = -1e-3;
  CHECK(std::string(p.validate().field) == "vs");
  p = {};
  p.vd = std::nan("");
  CHECK(frictionctl::io::format_error(p.validate()) == "vd = nan: must be finite, or inf");
  p = {};
  p.Fc = 0.0;  // g(v) must stay positive
  CHECK(std::string(p.validate().field) == "Fc");
}

TEST_CASE("exp_neg: the value std::exp gives, bit for bit, through and beyond its underflow") {
  // Where exp_neg returns 0 without calling exp, exp's own result is 0 too; below, it is exp.
  auto same = [](auto a) {
    using S = decltype(a);
    const S ours = frictionctl::exp_neg(a), theirs = std::exp(-a);
    return ours == theirs && std::signbit(ours) == std::signbit(theirs);
  };
  int checked = 0;
  for (double a = 0.0; a < 800.0; a += 0.0137, ++checked) REQUIRE(same(a));
  for (double a = 744.0; a < 747.0; a += 1e-5) REQUIRE(same(a));  // around the double threshold, 745.8
  for (float a = 100.0f; a < 106.0f; a += 1e-4f) REQUIRE(same(a));  // around the float threshold, 104.7
  CHECK(std::exp(-745.2) == 0.0);   // the threshold lies where exp has already rounded to 0
  CHECK(std::exp(-104.0f) == 0.0f);
  CHECK(std::isnan(frictionctl::exp_neg(std::nan(""))));
  CHECK(frictionctl::exp_neg(std::numeric_limits<double>::infinity()) == 0.0);
  CHECK(checked > 50000);
}
