// The elasto-plastic model: its switch, steady sliding on the given Stribeck curve, the purely
// elastic range, and its exact step.
#include <cmath>

#include <doctest/doctest.h>

#include "frictionctl/friction/elasto_plastic.hpp"
#include "frictionctl/friction/lugre.hpp"
#include "frictionctl/integrate/rk4.hpp"
#include "frictionctl/io/params_io.hpp"

namespace fc = frictionctl;
using EP = fc::ElastoPlastic<double>;

namespace {
doctest::Approx rel(double x, double eps) { return doctest::Approx(x).epsilon(eps).scale(0.0); }

EP::State rk4(const EP& m, EP::State z, double v, double T, int n) {
  auto f = [&](double, const EP::State& zz, EP::State& d) { d = m.dz(zz, v); };
  fc::rk4_integrate(f, 0.0, T, z, n);
  return z;
}
}  // namespace

TEST_CASE("elasto-plastic: parameters, and z_ba below Fc/sigma0") {
  CHECK(EP().validate().ok());
  fc::ElastoPlasticParams<double> p;
  p.z_ba = 1e-5;
  CHECK(fc::io::format_error(p.validate()) == "z_ba = 1e-05: must be < Fc/sigma0 = 1e-05");
  p.z_ba = -1e-7;
  CHECK(fc::io::format_error(p.validate()) == "z_ba = -1e-07: must be >= 0");
  p = {};
  p.sigma0 = 2e5;  // the default z_ba is now above Fc / sigma0 = 5e-6: refused, not clipped
  CHECK(fc::io::format_error(p.validate()) == "z_ba = 9e-06: must be < Fc/sigma0 = 5e-06");
}

TEST_CASE("elasto-plastic: alpha is 0 below z_ba and against the motion, 1 beyond z_ss, C1 between") {
  const EP m;
  const double zb = m.params().z_ba;
  for (const double v : {1e-4, 1e-3, 0.1}) {
    const double zs = m.z_ss(v);
    CHECK(m.alpha(0.5 * zb, v) == 0.0);
    CHECK(m.alpha(zb, v) == 0.0);
    CHECK(m.alpha(-0.5 * zs, v) == 0.0);  // deflection against the motion: elastic
    CHECK(m.alpha(0.999 * zs, -v) == 0.0);
    CHECK(m.alpha(zs, v) == 1.0);
    CHECK(m.alpha(-1.2 * zs, -v) == 1.0);
    CHECK(m.alpha(0.5 * (zb + zs), v) == rel(0.5, 1e-12));
    // continuous with zero slope at both ends of the band
    const double e = 1e-6 * (zs - zb);
    CHECK(m.alpha(zb + e, v) < 1e-10);
    CHECK(m.alpha(zs - e, v) > 1.0 - 1e-10);
    // below z_ba the bristle moves with the body
    EP::State z;
    z(0) = 0.8 * zb;
    CHECK(m.dz(z, v)(0) == v);
    z(0) = -0.8 * zs;
    CHECK(m.dz(z, v)(0) == v);
  }
}

TEST_CASE("elasto-plastic: steady sliding gives LuGre's Stribeck curve g(v) sign(v) + sigma2 v") {
  const EP m;
  const auto& p = m.params();
  for (const double v : {-0.5, -3e-3, -1e-3, -2e-4, 1e-5, 4e-4, 1e-3, 2e-3, 0.1, 2.0}) {
    const double rs = v / p.vs;
    const double expected = (p.Fc + (p.Fs - p.Fc) * std::exp(-rs * rs)) * (v > 0 ? 1.0 : -1.0) + p.sigma2 * v;
    const double T = 60.0 * m.z_ss(v) / std::abs(v);
    const auto z = rk4(m, EP::State::Zero(), v, T, 20000);
    CHECK(m.force(z, v) == rel(expected, 1e-9));
    CHECK(m.force(m.advance(EP::State::Zero(), v, T), v) == rel(expected, 1e-9));
    CHECK(m.steady_force(v) == rel(expected, 1e-14));
  }
}

TEST_CASE("elasto-plastic: a displacement cycle inside the elastic range leaves no permanent deflection") {
  // LuGre under the same cycle ends displaced (its z creeps at every |v| > 0); this one returns.
  const EP m;
  const fc::LuGre<double> lugre;
  const double A = 0.9 * m.params().z_ba, w = 2.0 * 3.14159265358979;
  EP::State z = EP::State::Zero();
  fc::LuGre<double>::State zl = fc::LuGre<double>::State::Zero();
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const double t = (k + 0.5) / n, v = A * w * std::cos(w * t);  // x = A sin(w t), one period
    z = m.advance(z, v, 1.0 / n);
    zl = lugre.advance(zl, v, 1.0 / n);
  }
  CHECK(std::abs(z(0)) < 1e-12 * A);
  CHECK(std::abs(zl(0)) > 1e-3 * A);
}

TEST_CASE("elasto-plastic: advance against a fine RK4 at constant v, across the transition band") {
  const EP m;
  for (const double v : {-2e-3, 5e-4, 0.3}) {
    for (const double z0 : {-1.2e-5, 0.0, 9.5e-6, 1.4e-5}) {
      for (const double frac : {0.1, 0.5, 1.0, 3.0}) {
        const double h = frac * m.z_ss(v) / std::abs(v);
        EP::State zi;
        zi(0) = z0;
        const auto zr = rk4(m, zi, v, h, 20000);
        CHECK(m.advance(zi, v, h)(0) == doctest::Approx(zr(0)).epsilon(2e-5).scale(1e-5));
      }
    }
  }
}
