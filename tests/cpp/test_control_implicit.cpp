// The implicit discretisations solve the inclusions they claim to solve (checked on random states
// against the defining relations, not against our own numbers), and at steady state the implicit
// sampled input is constant where the explicit one switches.
#include <cmath>
#include <random>

#include <doctest/doctest.h>

#include "frictionctl/control/cascade.hpp"
#include "frictionctl/control/super_twisting.hpp"
#include "frictionctl/control/twisting.hpp"
#include "frictionctl/integrate/rk4.hpp"

using namespace frictionctl;

namespace {
/// Is u in -r1 Sgn(a) - r2 Sgn(b) (Sgn(0) = [-1, 1]), up to tol?
bool in_twisting_set(double u, double a, double b, double r1, double r2, double tol) {
  auto range = [](double x, double r, double& lo, double& hi) {
    if (x > 0) lo = hi = -r;
    else if (x < 0) lo = hi = r;
    else {
      lo = -r;
      hi = r;
    }
  };
  double l1, h1, l2, h2;
  range(a, r1, l1, h1);
  range(b, r2, l2, h2);
  return u >= l1 + l2 - tol && u <= h1 + h2 + tol;
}
double snap(double x, double scale) { return std::abs(x) <= 1e-9 * scale ? 0.0 : x; }
}  // namespace

TEST_CASE("implicit twisting: u solves the set-valued inclusion for the predicted errors") {
  TwistingParams<double> p;
  p.r1 = 6.0;
  p.r2 = 3.0;
  p.g = 0.7;
  p.implicit = true;
  const Twisting<double> tw(p);
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> mag(-6.0, 1.0), sgn(-1.0, 1.0);
  int reached = 0;
  for (int k = 0; k < 20000; ++k) {
    const double h = std::pow(10.0, -1.0 - 2.0 * (k % 3) / 2.0);
    const double e = std::copysign(std::pow(10.0, mag(gen)), sgn(gen)), de = std::copysign(std::pow(10.0, mag(gen)), sgn(gen));
    const double u = tw.implicit_input(e, de, h);
    const double e1 = e + h * de + h * h * p.g * u, e2 = de + h * p.g * u;
    const double scale = std::abs(e) + std::abs(de) * h + h * h;
    CHECK(in_twisting_set(u, snap(e1, scale), snap(e2, scale / h), p.r1, p.r2, 1e-9 * (p.r1 + p.r2)));
    reached += std::abs(e1) <= 1e-9 * scale;
  }
  CHECK(reached > 100);  // the set-valued cases are exercised
}

TEST_CASE("implicit super-twisting: the step satisfies its implicit Euler relations") {
  SuperTwistingParams<double> p;
  p.c = 2.0;
  p.k1 = 3.0;
  p.k2 = 2.0;
  p.g = 1.3;
  p.implicit = true;
  p.anti_windup = false;
  const SuperTwisting<double> st(p);
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> x(-1.0, 1.0);
  int at_zero = 0;
  for (int k = 0; k < 20000; ++k) {
    const double h = k % 2 ? 1e-3 : 1e-2;
    Vec<double, 2> y(x(gen) * 1e-3 * (k % 7), x(gen) * 1e-2 * (k % 5));
    Vec<double, 1> xc(x(gen));
    const Vec<double, 1> v0 = xc;
    const double s = y(1) + p.c * y(0);
    const auto out = st.discrete_step(0.0, xc, y, 0.0, 0.0, h);
    const double u = out.u, v1 = xc(0);
    const double s1 = s + h * (p.c * y(1) + p.g * u);  // the model's s_{k+1}
    // u = -k1 sig(s1)^(1/2) + v1 and v1 in v0 - h k2 Sgn(s1)
    const double xi = (v0(0) - v1) / (h * p.k2);
    if (std::abs(s1) <= 1e-12) {  // s_{k+1} = 0 (to rounding, which the square root would magnify)
      CHECK(u == doctest::Approx(v1).epsilon(1e-9));
      CHECK(std::abs(xi) <= 1.0 + 1e-9);
      ++at_zero;
    } else {
      CHECK(u == doctest::Approx(-p.k1 * std::sqrt(std::abs(s1)) * sign(s1) + v1).epsilon(1e-9));
      CHECK(xi == doctest::Approx(sign(s1)).epsilon(1e-9));
    }
  }
  CHECK(at_zero > 100);
}

TEST_CASE("implicit IHOSMC step: e_{k+1} is the root of the implicit loop equation") {
  for (double p : {2.0, 3.0, 1.5}) {
    const IhosmcLoop<double> L{25.0, 2.3, 1.0, 1.0 / p, 1.0};
    for (double h : {1e-3, 1e-2})
      for (double e : {-3.0, -1e-4, 1e-9, 0.02, 5.0})
        for (double sigma : {-1.0, 0.0, 0.3}) {
          const double x = L.implicit_error(e, sigma, h);
          const double lhs = (1.0 + h * L.delta1) * x + h * h * L.delta2 * sig(x, 1.0 / p);
          CHECK(lhs == doctest::Approx(e - h * L.delta2 * sigma).epsilon(1e-10).scale(1e-12));
        }
  }
}

TEST_CASE("implicit twisting: constant input at steady state, where the explicit one switches") {
  // x'' = -9.81 sin(x) + u held to r = 0.5 (a pendulum against gravity), sampled at 1 kHz.
  for (bool implicit : {false, true}) {
    TwistingParams<double> p;
    p.r1 = 30.0;
    p.r2 = 15.0;
    p.implicit = implicit;
    Twisting<double> tw(p);
    Vec<double, 2> x(0.0, 0.0);
    double u = 0.0;
    auto f = [&u](double, const Vec<double, 2>& s, Vec<double, 2>& ds) { ds << s(1), -9.81 * std::sin(s(0)) + u; };
    tw.reset(x, 0.5);
    double umin = 1e9, umax = -1e9;
    for (int k = 0; k < 10000; ++k) {
      u = tw.step(x, 0.5, 0.0, 1e-3);
      if (k >= 5000) {
        umin = std::min(umin, u);
        umax = std::max(umax, u);
      }
      rk4_integrate(f, k * 1e-3, (k + 1) * 1e-3, x, 10);
    }
    if (implicit) {
      CHECK(umax - umin < 1e-9);
      CHECK(umin == doctest::Approx(9.81 * std::sin(0.5)).epsilon(1e-4));  // the gravity torque
      CHECK(std::abs(x(0) - 0.5) < 1e-5);
    } else {
      CHECK(umax - umin == doctest::Approx(90.0));  // between -(r1 + r2) and r1 + r2
    }
  }
}

TEST_CASE("cascade with known drifts: the law cancels them and the observer estimates only the rest") {
  // x1' = x2, x2' = -0.5 sign(x2) + 0.2 + u: the known part is -0.5 sign(x2), the rest the 0.2.
  Cascade2<double> c;
  Vec<double, 4> xc_plain = c.initial_state(Vec<double, 2>(0.2, 0.0), 0.0), xc_known = xc_plain;
  Vec<double, 2> xa(0.2, 0.0), xb(0.2, 0.0);
  double ua = 0.0, ub = 0.0;
  auto plant = [](const double& u) {
    return [u](double, const Vec<double, 2>& s, Vec<double, 2>& ds) { ds << s(1), -0.5 * sign(s(1)) + 0.2 + u; };
  };
  double eta_plain = 0.0, eta_known = 0.0, worst_known = 0.0;
  const double h = 1e-3;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * h, r = 0.3 * std::sin(0.5 * t), dr = 0.15 * std::cos(0.5 * t);
    Vec<double, 4> d;
    const auto oa = c.evaluate(t, xc_plain, xa, r, dr, d);
    xc_plain += h * d;
    Vec<double, 2> known(0.0, -0.5 * sign(xb(1)));
    const auto ob = c.evaluate(t, xc_known, xb, r, dr, d, known);
    xc_known += h * d;
    ua = oa.u;
    ub = ob.u;
    rk4_integrate(plant(ua), t, t + h, xa, 1);
    rk4_integrate(plant(ub), t, t + h, xb, 1);
    if (t > 10.0) {
      worst_known = std::max(worst_known, std::abs(xb(0) - r));
      eta_plain = oa.eta(1);
      eta_known = ob.eta(1);
    }
  }
  CHECK(std::abs(eta_known - 0.2) < 0.05);   // the rest only
  CHECK(std::abs(eta_plain - 0.2) > 0.2);    // without: the friction too (+-0.5 around it)
  CHECK(worst_known < 0.01);
  // no known drift: exactly the plain law
  Vec<double, 4> d1, d2;
  const auto p1 = c.evaluate(0.3, xc_plain, xa, 0.1, 0.2, d1);
  const auto p2 = c.evaluate(0.3, xc_plain, xa, 0.1, 0.2, d2, Vec<double, 2>::Zero());
  CHECK(p1.u == p2.u);
  CHECK((d1 - d2).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("implicit twisting: stable near rest while the true gain is below twice the nominal g") {
  // x'' = kappa u held at r = 0 from a small offset, sampled at 1 ms; the law's nominal g = 1.
  auto chattering = [](double kappa) {
    TwistingParams<double> p;
    p.r1 = 30.0;
    p.r2 = 15.0;
    p.implicit = true;
    Twisting<double> tw(p);
    Vec<double, 2> x(1e-3, 0.0);
    double u = 0.0, tv = 0.0, prev = 0.0;
    auto f = [&u, kappa](double, const Vec<double, 2>& s, Vec<double, 2>& ds) { ds << s(1), kappa * u; };
    tw.reset(x, 0.0);
    for (int k = 0; k < 4000; ++k) {
      u = tw.step(x, 0.0, 0.0, 1e-3);
      if (k >= 2000) tv += std::abs(u - prev);
      prev = u;
      rk4_integrate(f, k * 1e-3, (k + 1) * 1e-3, x, 4);
    }
    return tv / 2.0;  // per second
  };
  CHECK(chattering(1.0) < 1e-6);
  CHECK(chattering(1.9) < 1e-6);
  CHECK(chattering(2.1) > 1e3);
}
