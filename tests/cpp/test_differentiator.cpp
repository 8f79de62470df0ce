// Levant's differentiator against what the papers state: the published non-recursive coefficients,
// exactness of the discrete form on polynomials, the accuracy orders in the sampling step and in
// the noise amplitude, and the filtering version's noise rejection.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "frictionctl/control/differentiator.hpp"
#include "frictionctl/control/sensor.hpp"

using namespace frictionctl;

namespace {

DifferentiatorParams<double> params(int nd, int nf = 0, double L = 1.5, bool taylor = true) {
  DifferentiatorParams<double> p;
  p.order = nd;
  p.filter = nf;
  p.L = L;
  p.taylor = taylor;
  return p;
}

/// max |z_i - d^i/dt^i sin t| over [T/2, T], sampling sin t (+ uniform noise in [-eps, eps]) every tau.
double sine_error(const DifferentiatorParams<double>& p, double tau, double eps, int i, double T = 20.0) {
  Differentiator<double> d(p);
  d.reset(0.0);
  std::mt19937_64 gen(1);
  std::uniform_real_distribution<double> noise(-1.0, 1.0);
  double err = 0.0;
  const long n = std::lround(T / tau);
  for (long k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) * tau;
    const double exact[4] = {std::sin(t), std::cos(t), -std::sin(t), -std::cos(t)};
    if (t > T / 2) err = std::max(err, std::abs(d.estimate(i) - exact[i % 4]));
    d.step(std::sin(t) + eps * noise(gen), tau);
  }
  return err;
}

}  // namespace

TEST_CASE("differentiator: non-recursive coefficients are the published ones") {
  // Levant's standard recursive sequence rewritten non-recursively, as tabulated (to the digits
  // given) in the Robust Exact Differentiator toolbox (Andritsch et al. 2021), n = 2..7.
  const std::vector<std::vector<double>> table = {
      {1.1, 2.12, 2},
      {1.1, 3.06, 4.16, 3},
      {1.1, 4.57, 9.30, 10.03, 5},
      {1.1, 6.75, 20.26, 32.24, 23.72, 7},
      {1.1, 9.91, 43.65, 101.96, 110.08, 47.69, 10},
      {1.1, 14.13, 88.78, 295.74, 455.40, 281.37, 84.14, 12}};
  for (int n = 2; n <= 7; ++n) {
    const Differentiator<double> d(params(n));
    for (int k = 0; k <= n; ++k) CHECK(d.coefficient(k) == doctest::Approx(table[n - 2][k]).epsilon(0.003));
  }
  // the filtering differentiator uses the coefficients of its total order
  const Differentiator<double> f(params(1, 2));
  CHECK(f.size() == 4);
  CHECK(f.coefficient(2) == doctest::Approx(4.16).epsilon(0.003));
}

namespace {
/// max |z_1 - p'| over the second half of 4000 samples of a degree-nd polynomial (coefficients
/// times `scale`), the differentiator started on its exact derivatives.
double polynomial_error(int nd, double scale, double L, bool taylor) {
  std::vector<double> a(nd + 1);
  for (int k = 0; k <= nd; ++k) a[k] = scale * 0.3 * (k + 1) * (k % 2 ? -1 : 1);
  auto deriv = [&](int i, double t) {
    double s = 0.0;
    for (int k = i; k <= nd; ++k) {
      double c = a[k];
      for (int m = 0; m < i; ++m) c *= (k - m);
      s += c * std::pow(t, k - i);
    }
    return s;
  };
  Differentiator<double> d(params(nd, 0, L, taylor));
  Vec<double, kMaxDifferentiatorOrder + 1> init = Vec<double, kMaxDifferentiatorOrder + 1>::Zero();
  for (int i = 0; i <= nd; ++i) init(i) = deriv(i, 0.0);
  d.reset_to(init);
  const double tau = 1e-3;
  double worst = 0.0;
  for (int k = 0; k < 4000; ++k) {
    const double t = k * tau;
    if (k > 2000) worst = std::max(worst, std::abs(d.estimate(1) - deriv(1, t)));
    d.step(deriv(0, t), tau);
  }
  return worst;
}
}  // namespace

TEST_CASE("differentiator: on a polynomial of its order the discrete form adds no error of its own") {
  // With the Taylor terms the step is exact for the polynomial: what remains is the band that the
  // sign term's corrections keep (round-off starts them), proportional to L and independent of the
  // polynomial. The Euler step's error grows with the polynomial instead.
  for (int nd = 2; nd <= 3; ++nd) {
    const double base = polynomial_error(nd, 1.0, 10.0, true);
    CHECK(polynomial_error(nd, 100.0, 10.0, true) == doctest::Approx(base).epsilon(0.1));
    CHECK(polynomial_error(nd, 1.0, 1.0, true) == doctest::Approx(base / 10).epsilon(0.1));
    CHECK(polynomial_error(nd, 100.0, 10.0, false) > 50 * polynomial_error(nd, 1.0, 10.0, false));
    CHECK(polynomial_error(nd, 1.0, 10.0, false) > 20 * base);
  }
  CHECK(polynomial_error(4, 1.0, 10.0, false) > 1e6 * polynomial_error(4, 1.0, 10.0, true));
}

TEST_CASE("differentiator: error O(L tau^(nd+1-i)) in the sampling step") {
  for (int nd = 1; nd <= 3; ++nd)
    for (int i = 1; i <= nd; ++i) {
      const double e1 = sine_error(params(nd), 1e-3, 0.0, i), e2 = sine_error(params(nd), 5e-4, 0.0, i);
      CHECK(e1 / e2 == doctest::Approx(std::pow(2.0, nd + 1 - i)).epsilon(0.1));
    }
  // the Taylor terms buy accuracy at the same step (second order: 50 times here)
  CHECK(sine_error(params(2, 0, 1.5, false), 1e-3, 0.0, 1) > 20 * sine_error(params(2), 1e-3, 0.0, 1));
}

TEST_CASE("differentiator: error O(eps^((nd+1-i)/(nd+1))) under noise of amplitude eps") {
  // Sampling fast enough that the noise dominates: the slope of log(error) against log(eps).
  for (int nd = 1; nd <= 3; ++nd)
    for (int i = 1; i <= nd; ++i) {
      const double e1 = sine_error(params(nd), 1e-5, 1e-3, i, 10.0), e2 = sine_error(params(nd), 1e-5, 1e-5, i, 10.0);
      const double slope = std::log10(e1 / e2) / 2.0;
      CHECK(slope == doctest::Approx(double(nd + 1 - i) / (nd + 1)).epsilon(0.08));
    }
}

TEST_CASE("differentiator: the filtering version rejects large noise better") {
  const double plain = sine_error(params(1, 0), 1e-4, 0.05, 1), filtered = sine_error(params(1, 1), 1e-4, 0.05, 1);
  CHECK(filtered < 0.7 * plain);
  CHECK(sine_error(params(1, 2), 1e-4, 0.05, 1) < 0.7 * plain);
}

TEST_CASE("differentiator: continuous form is the derivative the Euler step takes") {
  for (int nf = 0; nf <= 2; ++nf) {
    Differentiator<double> d(params(2, nf, 3.0, false));
    Vec<double, 8> c = Vec<double, 8>::Zero();
    for (int j = 0; j < d.size(); ++j) c(j) = 0.1 * (j + 1) * (j % 2 ? -1 : 1);
    d.set_state(c);
    Vec<double, 8> dc;
    d.deriv(c, 0.37, dc);
    const double tau = 1e-4;
    d.step(0.37, tau);
    for (int j = 0; j < d.size(); ++j) CHECK(d.state()(j) == doctest::Approx(c(j) + tau * dc(j)).epsilon(1e-12));
  }
}

TEST_CASE("differentiator: float agrees with double") {
  DifferentiatorParams<float> pf;
  pf.order = 2;
  pf.L = 1.5f;
  Differentiator<float> f(pf);
  Differentiator<double> d(params(2));
  f.reset(0.0f);
  d.reset(0.0);
  for (int k = 0; k < 5000; ++k) {
    const double t = k * 1e-3;
    f.step(static_cast<float>(std::sin(t)), 1e-3f);
    d.step(std::sin(t), 1e-3);
  }
  CHECK(std::abs(f.estimate(1) - d.estimate(1)) < 1e-3);
  CHECK(std::abs(d.estimate(1) - std::cos(5.0)) < 1e-3);
}

TEST_CASE("differentiator: invalid orders are named") {
  auto p = params(5, 3);
  CHECK(std::string(p.validate().field) == "filter");
  p = params(0);
  CHECK(std::string(p.validate().field) == "order");
  p = params(2);
  p.L = 0.0;
  CHECK(std::string(p.validate().field) == "L");
}

TEST_CASE("sensor: quantisation, delay and seeded noise") {
  SensorParams<double> p;
  p.quantize = true;
  p.counts_per_unit = 4096.0 / (2.0 * M_PI);
  Sensor<double> s(p);
  s.reset(0.0);
  const double q = 1.0 / p.counts_per_unit;
  for (double y : {0.1234, -2.5, 3.14159}) {
    const double m = s.sample(y);
    CHECK(std::abs(m - y) <= q / 2 + 1e-15);
    CHECK(std::abs(m / q - std::round(m / q)) < 1e-9);
  }
  SensorParams<double> pd;
  pd.delay = 3;
  Sensor<double> sd(pd);
  sd.reset(0.0);
  double out[6];
  for (int k = 0; k < 6; ++k) out[k] = sd.sample(k + 1.0);
  CHECK(out[0] == 0.0);
  CHECK(out[2] == 0.0);
  CHECK(out[3] == 1.0);
  CHECK(out[5] == 3.0);
  SensorParams<double> pn;
  pn.noise_sd = 0.5;
  pn.seed = 7;
  Sensor<double> a(pn), b(pn);
  a.reset(0.0);
  b.reset(0.0);
  double sum = 0.0, sq = 0.0;
  const int n = 200000;
  int differ = 0;
  for (int k = 0; k < n; ++k) {
    const double x = a.sample(1.0);
    differ += x != b.sample(1.0);  // same seed, same stream
    sum += x - 1.0;
    sq += (x - 1.0) * (x - 1.0);
  }
  CHECK(differ == 0);
  CHECK(std::abs(sum / n) < 4 * 0.5 / std::sqrt(double(n)));
  CHECK(std::sqrt(sq / n) == doctest::Approx(0.5).epsilon(0.01));
}

TEST_CASE("measurement: position-only feedback through the differentiator") {
  MeasurementParams<double, 2> p;
  p.differentiate = true;
  p.channel = 1;
  p.differentiator = params(1, 0, 2.0);
  p.sensed[0] = true;
  p.sensor[0].quantize = true;
  p.sensor[0].counts_per_unit = 1e4;
  MeasurementChain<double, 2> m(p);
  CHECK(m.active());
  Vec<double, 2> y(0.0, 1.0);
  m.reset(y);
  const double tau = 1e-3;
  double worst = 0.0;
  for (int k = 0; k < 10000; ++k) {
    const double t = k * tau;
    y << std::sin(t), std::cos(t);
    const Vec<double, 2> seen = m.sample(y, tau);
    CHECK(std::abs(seen(0) - y(0)) <= 0.5e-4 + 1e-15);
    if (t > 5.0) worst = std::max(worst, std::abs(seen(1) - y(1)));
  }
  CHECK(worst < 0.05);
  MeasurementParams<double, 2> bad = p;
  bad.channel = 2;
  CHECK(std::string(bad.validate().field) == "channel");
}

TEST_CASE("measurement: the reset state is where a step with the first reading leaves it") {
  // reset(y0) puts z_0 on the first reading and every derivative estimate and filter state at 0:
  // the output error is 0 there, so each correction (sig(0) = sign(0) = 0) and each Taylor term
  // vanishes, and a step taken with that reading leaves the chain where it is. The controller's
  // estimates at t = Ts are therefore the same whether or not the chain steps at t = 0, for every
  // order, filter and form, and under noise (the reading, not the true value, is what z_0 takes).
  for (int nd = 1; nd <= 3; ++nd)
    for (int nf = 0; nf <= 2; ++nf)
      for (bool taylor : {true, false}) {
        MeasurementParams<double, 4> p;
        p.differentiate = true;
        p.channel = 1;
        p.differentiator = params(nd, nf, 3.0, taylor);
        p.sensed[0] = true;
        p.sensor[0].noise_sd = 1e-3;
        p.sensor[0].seed = 7;
        MeasurementChain<double, 4> m(p);
        const Vec<double, 4> y0(0.3, 0.7, -0.2, 0.1);  // a start in motion
        const Vec<double, 4> seen = m.reset(y0);
        Differentiator<double> d = m.differentiator();
        const auto before = d.state();
        d.step(seen(0), 1e-3);
        CHECK(d.state() == before);
        for (int k = 1; k <= nd; ++k) CHECK(seen(k) == 0.0);
      }
}

namespace {
/// Time after which every |z_i| stays below 1e-3 L^(i/(nd+1)), started with z_0 - f = 1 on f = 0
/// (thresholds homogeneous in L, so that the convergence time scales as L^(-1/(nd+1))).
double convergence_time(int nd, double L, double tau = 1e-4) {
  Differentiator<double> d(params(nd, 0, L));
  Vec<double, kMaxDifferentiatorOrder + 1> c = Vec<double, kMaxDifferentiatorOrder + 1>::Zero();
  c(0) = 1.0;
  d.reset_to(c);
  double last_out = 0.0;
  const long n = std::lround(50.0 / tau);
  for (long k = 0; k < n; ++k) {
    bool inside = true;
    for (int i = 0; i <= nd; ++i)
      if (std::abs(d.estimate(i)) > 1e-3 * std::pow(L, i / (nd + 1.0))) inside = false;
    if (!inside) last_out = static_cast<double>(k) * tau;
    d.step(0.0, tau);
  }
  return last_out;
}
}  // namespace

TEST_CASE("differentiator: finite-time convergence, its time scaling as L^(-1/(nd+1))") {
  // The error dynamics are homogeneous: L -> 16 L shortens the convergence from a given initial
  // error by 16^(1/(nd+1)) (Levant 2003, 2005).
  for (int nd = 1; nd <= 3; ++nd) {
    const double slow = convergence_time(nd, 1.0), fast = convergence_time(nd, 16.0);
    CHECK(slow > 0.0);
    CHECK(slow < 10.0);  // it does converge, within the run
    CHECK(slow / fast == doctest::Approx(std::pow(16.0, 1.0 / (nd + 1))).epsilon(0.02));
  }
}
