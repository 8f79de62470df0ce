// The multi-element models, Maxwell-slip and GMS: parameters, partials against finite
// differences, steady sliding on the given curve, exact steps and the element modes.
#include <cmath>
#include <string>

#include <doctest/doctest.h>

#include "frictionctl/friction/gms.hpp"
#include "frictionctl/friction/maxwell_slip.hpp"
#include "frictionctl/friction/stribeck.hpp"
#include "frictionctl/integrate/rk4.hpp"
#include "frictionctl/io/params_io.hpp"

namespace fc = frictionctl;

namespace {

doctest::Approx rel(double x, double eps) { return doctest::Approx(x).epsilon(eps).scale(0.0); }

using MS = fc::MaxwellSlip<double, 8>;
using GMS = fc::Gms<double, 8>;

fc::GmsParams<double, 8> gms_params(int n) {
  fc::GmsParams<double, 8> p;
  p.k.resize(n);
  p.alpha.resize(n);
  for (int i = 0; i < n; ++i) {
    p.k(i) = 3e4 / (1.0 + 0.7 * i);
    p.alpha(i) = (i + 1.0) / (n * (n + 1) / 2.0);
  }
  return p;
}

// RK4 on dz with the modes settled after every step: an integrator independent of advance().
template <typename M>
typename M::State rk4_settled(const M& m, typename M::State z, double v, double T, int steps) {
  using S = typename M::State;
  auto f = [&](double, const S& zz, S& d) { d = m.dz(zz, v); };
  const double h = T / steps;
  for (int i = 0; i < steps; ++i) {
    fc::rk4_integrate(f, i * h, (i + 1) * h, z, 1);
    if constexpr (M::nz == 2 * M::capacity) m.settle(z, v);
  }
  return z;
}

}  // namespace

TEST_CASE("maxwell-slip: defaults and parameter errors name the field and the rule") {
  const MS m;
  REQUIRE(m.validate().ok());
  CHECK(m.elements() == 4);
  CHECK(m.total_level() == rel(1.5, 1e-15));
  CHECK(m.params().k.sum() == rel(5e4 * (1 + 0.5 + 1.0 / 3 + 0.25), 1e-15));
  CHECK(fc::MaxwellSlip<float, 2>().elements() == 2);  // capacity below the default count

  auto err = [](auto p) { return fc::io::format_error(p.validate()); };
  fc::MaxwellSlipParams<double, 8> p;
  p.W.resize(3);
  p.W.setConstant(0.5);
  CHECK(err(p) == "len(W) = 3: must equal len(k) = 4");
  CHECK(fc::io::format_error(p.validate(), "friction.") == "len(friction.W) = 3: must equal len(k) = 4");
  p = {};
  p.k(2) = -1.0;
  CHECK(err(p) == "k[2] = -1: must be > 0");
  p = {};
  p.k.resize(0);
  p.W.resize(0);
  CHECK(err(p) == "len(k) = 0: must be >= 1");
  p = {};
  p.sigma2 = -0.1;
  CHECK(err(p) == "sigma2 = -0.1: must be >= 0");
}

TEST_CASE("gms: defaults and parameter errors name the field and the rule") {
  const GMS m;
  REQUIRE(m.validate().ok());
  CHECK(m.elements() == 4);
  CHECK(m.active_states() == 8);
  auto err = [](auto p) { return fc::io::format_error(p.validate()); };
  fc::GmsParams<double, 8> p;
  p.alpha(0) = 0.175;
  CHECK(err(p) == "sum(alpha) = 0.925: must be 1 (within 1e-6)");
  p = {};
  p.Fs = 0.5;
  CHECK(err(p) == "Fs = 0.5: must be >= Fc");
  p = {};
  p.alpha.resize(2);
  CHECK(err(p) == "len(alpha) = 2: must equal len(k) = 4");
  p = {};
  p.C = 0.0;
  CHECK(err(p) == "C = 0: must be > 0");
  p = gms_params(3);
  CHECK(p.validate().ok());
}

TEST_CASE("maxwell-slip: elements stick up to W_i, then slip, advance is exact") {
  const MS m;
  const auto& p = m.params();
  // Monotone motion from rest: F(x) = sum min(k_i x, W_i), the virgin curve of the model.
  for (const double x : {2e-6, 7.5e-6, 1.2e-5, 2.9e-5, 5e-5}) {
    double expected = 0.0;
    for (int i = 0; i < 4; ++i) expected += std::min(p.k(i) * x, p.W(i));
    const double v = 1e-4;
    const auto z = m.advance(MS::State::Zero(), v, x / v);
    CHECK(m.force(z, v) == rel(expected, 1e-12));
    const auto zr = rk4_settled(m, MS::State::Zero(), v, x / v, 20000);
    CHECK(m.force(zr, v) == doctest::Approx(expected).epsilon(1e-4));
  }
  CHECK(m.steady_force(-0.3) == rel(-1.5, 1e-15));
  const auto zs = m.steady_state(0.2);
  CHECK(m.dz(zs, 0.2).norm() == 0.0);
  CHECK(m.force(zs, 0.2) == rel(m.steady_force(0.2), 1e-15));
  // Rate independence: the same displacement at another speed gives the same state.
  const auto a = m.advance(MS::State::Zero(), 1e-5, 2.0), b = m.advance(MS::State::Zero(), 1e-2, 2e-3);
  CHECK((a - b).norm() < 1e-15);
}

TEST_CASE("maxwell-slip and gms: analytic partials agree with central finite differences") {
  const MS ms;
  GMS gms(gms_params(5));
  {
    fc::GmsParams<double, 8> p = gms_params(5);
    p.sigma1 = 40.0;  // the damping term couples every element rate into F
    gms = GMS(p);
  }
  for (const double v : {-0.03, -2.3e-3, -6e-4, 1.7e-4, 9e-4, 2.2e-3, 0.4}) {
    // Maxwell-slip: elements below their level (sticking) and one saturated.
    MS::State z = MS::State::Zero();
    z.head(4) << 0.1, -0.2, 0.05, 0.375 * (v > 0 ? 1.0 : -1.0);
    auto P = ms.partials(z, v);
    const double hv = 1e-6 * std::abs(v);
    for (int i = 0; i < 4; ++i) {
      const double fd = (ms.dz(z, v + hv)(i) - ms.dz(z, v - hv)(i)) / (2 * hv);
      CHECK(P.ddz_dv(i) == doctest::Approx(fd).epsilon(1e-7).scale(ms.params().k(i)));
      MS::State zp = z, zm = z;
      zp(i) += 1e-7;
      zm(i) -= 1e-7;
      CHECK(P.dF_dz(0, i) == doctest::Approx((ms.force(zp, v) - ms.force(zm, v)) / 2e-7).epsilon(1e-7));
    }
    CHECK(P.ddz_dv(3) == 0.0);

    // GMS: two elements slipping in the direction of v, three sticking.
    const double sg = v > 0 ? 1.0 : -1.0;
    GMS::State g = GMS::State::Zero();
    const auto& gp = gms.params();
    for (int i = 0; i < 5; ++i) {
      const bool slip = i == 1 || i == 3;
      g(2 * i) = slip ? sg * gp.alpha(i) * gms.s(v) * 0.97 : -0.3 * gp.alpha(i) + 0.01 * i;
      g(2 * i + 1) = slip ? sg : 0.0;
    }
    const auto Q = gms.partials(g, v);
    const double Fscale = 1.0 + std::abs(Q.dF_dv * v);
    const double dFv = (gms.force(g, v + hv) - gms.force(g, v - hv)) / (2 * hv);
    CHECK(Q.dF_dv * v == doctest::Approx(dFv * v).epsilon(1e-6).scale(Fscale));
    for (int j = 0; j < GMS::nz; ++j) {
      const double dzv = (gms.dz(g, v + hv)(j) - gms.dz(g, v - hv)(j)) / (2 * hv);
      CHECK(Q.ddz_dv(j) * v == doctest::Approx(dzv * v).epsilon(1e-6).scale(1e-3 + std::abs(dzv * v)));
      if (j % 2 == 1) continue;  // modes are not differentiated: constant between events
      GMS::State gp1 = g, gm1 = g;
      const double h = 1e-7;
      gp1(j) += h;
      gm1(j) -= h;
      const auto dcol = ((gms.dz(gp1, v) - gms.dz(gm1, v)) / (2 * h)).eval();
      for (int r = 0; r < GMS::nz; ++r)
        CHECK(Q.ddz_dz(r, j) == doctest::Approx(dcol(r)).epsilon(1e-6).scale(1e-6 + std::abs(dcol(r))));
      CHECK(Q.dF_dz(0, j) == doctest::Approx((gms.force(gp1, v) - gms.force(gm1, v)) / (2 * h)).epsilon(1e-6));
    }
  }
}

TEST_CASE("gms: steady sliding reproduces the Stribeck curve it is given") {
  // The curve as the Stribeck model (an independent implementation) computes it.
  for (const double ds : {2.0, 0.8, 1.0}) {
    fc::GmsParams<double, 8> p = gms_params(4);
    p.ds = ds;
    p.Fc = 0.8;
    p.Fs = 1.9;
    p.vs = 2e-3;
    p.sigma2 = 0.7;
    const GMS m(p);
    fc::StribeckParams<double> sp;
    sp.Fc = p.Fc;
    sp.Fs = p.Fs;
    sp.vs = p.vs;
    sp.ds = p.ds;
    sp.Fv = p.sigma2;
    const fc::Stribeck<double> curve(sp);
    for (const double v : {-0.05, -4e-3, -1e-3, -3e-4, 1e-4, 7e-4, 2e-3, 6e-3, 0.1}) {
      // From rest: stick until each element reaches alpha_i s(v), then relax at rate C / s(v).
      const double T = 40.0 * p.Fs / p.C + 10.0 * 3e-5 / std::abs(v);
      const auto z = rk4_settled(m, GMS::State::Zero(), v, T, 200000);
      CHECK(m.force(z, v) == rel(curve.force(fc::Stribeck<double>::State(), v), 1e-9));
      const auto za = m.advance(GMS::State::Zero(), v, T);
      CHECK(m.force(za, v) == rel(curve.force(fc::Stribeck<double>::State(), v), 1e-12));
      CHECK(m.steady_force(v) == rel(curve.force(fc::Stribeck<double>::State(), v), 1e-14));
      const auto zs = m.steady_state(v);
      CHECK(m.dz(zs, v).norm() <= 1e-12);
    }
  }
}

TEST_CASE("gms: modes switch at the slip level and at velocity reversals, advance is exact") {
  const GMS m(gms_params(3));
  const auto& p = m.params();
  GMS::State z = GMS::State::Zero();
  double g[GMS::n_roots];
  m.mode_roots(z, 1e-3, g);
  for (int i = 0; i < 3; ++i) CHECK(g[i] == rel(p.alpha(i) * m.s(1e-3), 1e-15));
  for (int i = 3; i < GMS::n_roots; ++i) CHECK(g[i] == 1.0);  // unused elements never switch
  // Element 0 reaches its level: settle makes it slip, with its force at the level.
  z(0) = p.alpha(0) * m.s(1e-3) * (1 + 1e-15);
  CHECK(m.settle(z, 1e-3));
  CHECK(z(1) == 1.0);
  CHECK(z(0) == rel(p.alpha(0) * m.s(1e-3), 1e-15));
  CHECK_FALSE(m.settle(z, 1e-3));
  m.mode_roots(z, 1e-3, g);
  CHECK(g[0] == rel(1e-3, 1e-15));  // the reversal root, m_0 v
  // A slipping element keeps slipping while the speed drops (the force lags the curve)...
  CHECK_FALSE(m.settle(z, 2e-4));
  // ...until the velocity goes through zero.
  CHECK(m.settle(z, -1e-6));
  CHECK(z(1) == 0.0);

  // advance at constant v against RK4 with settle after each step, across both switches.
  GMS::State z0 = GMS::State::Zero();
  z0(0) = -0.2;
  z0(1) = -1.0;  // slipping backwards
  z0(2) = 0.1;
  const double v = 2e-4, T = 1.0;
  const auto za = m.advance(z0, v, T);
  const auto zr = rk4_settled(m, z0, v, T, 400000);
  for (int j = 0; j < 6; ++j) CHECK(za(j) == doctest::Approx(zr(j)).epsilon(1e-6).scale(1e-6));
  // In slip at constant v the force relaxes exponentially, rate C / s(v).
  GMS::State zs = GMS::State::Zero();
  zs(0) = 0.0;
  zs(1) = 1.0;
  const double h = 0.01;
  const double target = p.alpha(0) * m.s(v);
  CHECK(m.advance(zs, v, h)(0) == rel(target * (1.0 - std::exp(-p.C * h / m.s(v))), 1e-13));
}
