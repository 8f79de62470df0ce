// The step-size control of the three adaptive one-step integrators, as docs/integrators.md states it
// (and Hairer's codes dop853.f, dopri5.f and rodas.f have it): the safety factor 0.9, the bounds on
// the ratio of a new step to the last, the smaller bound from RODAS's third rejection in a row on,
// and no increase right after a rejection. Each test records every right-hand side the integrator
// asks for; the attempted steps follow from the stage times t0 + c_i h, and the error each step
// measured from the stages recorded, so the rule is checked on what the integrator computed.
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include <doctest/doctest.h>

#include "frictionctl/core/types.hpp"
#include "frictionctl/integrate/dop853.hpp"
#include "frictionctl/integrate/dopri5.hpp"
#include "frictionctl/integrate/rodas4.hpp"

namespace {
using V2 = frictionctl::Vec<double, 2>;
using M2 = Eigen::Matrix<double, 2, 2>;
using frictionctl::Dop853Status;

struct Call {
  double t;
  V2 x, f;
};

// x'' = -w^2 x as a first-order system, every call recorded; w = 10 makes a long first step fail.
struct Recorded {
  using State = V2;
  std::vector<Call>* calls;
  double w = 10.0;
  void operator()(double t, const V2& x, V2& dx) const {
    dx << x(1), -w * w * x(0);
    calls->push_back({t, x, dx});
  }
  void jacobian(double, const V2&, M2& J) const { J << 0.0, 1.0, -w * w, 0.0; }
};

// x' = (1, 1): every method here is exact on it, its error estimate is 0, and the step grows by the
// largest ratio allowed.
struct Constant {
  using State = V2;
  void operator()(double, const V2&, V2& dx) const noexcept { dx << 1.0, 1.0; }
  void jacobian(double, const V2&, M2& J) const noexcept { J.setZero(); }
};

// The RMS norm of e scaled by atol + rtol max(|x0|, |x1|), as all three integrators take it.
double rms(const V2& e, const V2& x0, const V2& x1, double atol, double rtol) {
  double s = 0.0;
  for (int i = 0; i < 2; ++i) {
    const double sk = atol + rtol * std::max(std::abs(x0(i)), std::abs(x1(i)));
    s += (e(i) / sk) * (e(i) / sk);
  }
  return std::sqrt(s / 2.0);
}

// The steps attempted from t0: the calls at t0 + c h (c the first stage time after 0), one every
// `per_attempt` calls from `first`, `count` of them.
std::vector<double> attempts(const std::vector<Call>& calls, std::size_t first, std::size_t per_attempt,
                             std::size_t count, double t0, double c) {
  std::vector<double> h;
  for (std::size_t k = 0; k < count; ++k) h.push_back((calls[first + k * per_attempt].t - t0) / c);
  return h;
}
}  // namespace

TEST_CASE("step control, RODAS: rejections cut the step to 0.2 of it, to 0.1 from the third in a row on") {
  std::vector<Call> calls;
  frictionctl::Rodas4Options<double> o;
  o.rtol = 1e-8;
  o.guess_first_step = false;
  o.first_step = 10.0;  // w h = 100: every estimate is far beyond the tolerance at first
  const V2 atol = V2::Constant(1e-10);
  frictionctl::Rodas4<Recorded, V2> ode(Recorded{&calls}, 0.0, V2(1.0, 0.0), atol, o);
  REQUIRE(ode.step(100.0) == Dop853Status::ok);
  // f(0, x0), the df/dt difference at 0 + 4.7e-11, then 5 stages an attempt, the first at 0.386 h
  REQUIRE(calls.size() > 2);
  CHECK(calls[0].t == 0.0);
  CHECK(calls[1].t < 1e-9);
  REQUIRE((calls.size() - 2) % 5 == 0);
  const std::vector<double> h = attempts(calls, 2, 5, (calls.size() - 2) / 5, 0.0, 0.386);
  REQUIRE(h.size() >= 5);
  // w h = 100 and 20: the estimates are far off, the ratio is the bound 0.2; from the third
  // rejection in a row on it is 0.1 whatever the estimate
  CHECK(h[0] == doctest::Approx(10.0).epsilon(1e-12));
  CHECK(h[1] / h[0] == doctest::Approx(0.2).epsilon(1e-12));
  CHECK(h[2] / h[1] == doctest::Approx(0.2).epsilon(1e-12));
  for (std::size_t k = 3; k < h.size(); ++k) CHECK(h[k] / h[k - 1] == doctest::Approx(0.1).epsilon(1e-12));
  // the accepted step came after the rejections: the next one proposed is no longer
  CHECK(ode.t() == doctest::Approx(h.back()).epsilon(1e-12));
  CHECK(ode.stats().rejected == 0);  // no step accepted before them: Hairer counts none
  CHECK(ode.stats().steps == static_cast<long>(h.size()));
  CHECK(ode.next_step() <= h.back() * (1.0 + 1e-12));
}

TEST_CASE("step control, RODAS: an accepted step proposes 0.9 err^(-1/4) times itself, between 0.2 and 6") {
  std::vector<Call> calls;
  frictionctl::Rodas4Options<double> o;
  o.rtol = 1e-6;
  const V2 atol = V2::Constant(1e-9);
  frictionctl::Rodas4<Recorded, V2> ode(Recorded{&calls}, 0.0, V2(1.0, 0.0), atol, o);
  int checked = 0;
  for (int k = 0; k < 40; ++k) {
    const double t0 = ode.t(), h_before = ode.next_step();
    const V2 x0 = ode.state();
    const long rejected = ode.stats().rejected;
    calls.clear();
    REQUIRE(ode.step(100.0) == Dop853Status::ok);
    if (ode.stats().rejected != rejected) continue;  // after a rejection the rule is min(., h)
    const double h = ode.t() - t0;
    CHECK(h == doctest::Approx(h_before).epsilon(1e-12));
    // the calls of this step: f(t0) (unless the first-step guess took it), df/dt, 5 stages
    REQUIRE(calls.size() == (k == 0 ? 6u : 7u));
    CHECK(calls[calls.size() - 5].t == doctest::Approx(t0 + 0.386 * h).epsilon(1e-12));
    // stiffly accurate: the 6th stage's argument is x_new - k6, and k6 is the error estimate
    const V2 k6 = ode.state() - calls.back().x;
    const double err = rms(k6, x0, ode.state(), 1e-9, 1e-6);
    const double fac = 0.9 / std::pow(err, 0.25);
    REQUIRE(err <= 1.0);
    if (fac > 0.2 && fac < 6.0) {
      CHECK(ode.next_step() == doctest::Approx(fac * h).epsilon(1e-9));
      ++checked;
    }
  }
  CHECK(checked >= 20);
}

TEST_CASE("step control, RODAS, DOP853, DOPRI5: the most a step grows is 6, 6 and 10 times") {
  const V2 x0(0.0, 0.0), atol = V2::Constant(1e-9);
  frictionctl::Rodas4Options<double> r;
  r.guess_first_step = false;
  r.first_step = 1e-3;
  frictionctl::Rodas4<Constant, V2> ros(Constant{}, 0.0, x0, atol, r);
  frictionctl::Dop853Options<double> d8;
  d8.guess_first_step = false;
  d8.first_step = 1e-3;
  frictionctl::Dop853<Constant, V2> dop(Constant{}, 0.0, x0, atol, d8);
  frictionctl::Dopri5Options<double> d5;
  d5.guess_first_step = false;
  d5.first_step = 1e-3;
  frictionctl::Dopri5<Constant, V2> dp5(Constant{}, 0.0, x0, atol, d5);
  for (int k = 0; k < 3; ++k) {
    const double hr = ros.next_step(), h8 = dop.next_step(), h5 = dp5.next_step();
    REQUIRE(ros.step(1e6) == Dop853Status::ok);
    REQUIRE(dop.step(1e6) == Dop853Status::ok);
    REQUIRE(dp5.step(1e6) == Dop853Status::ok);
    CHECK(ros.next_step() / hr == doctest::Approx(6.0).epsilon(1e-12));
    CHECK(dop.next_step() / h8 == doctest::Approx(6.0).epsilon(1e-12));
    CHECK(dp5.next_step() / h5 == doctest::Approx(10.0).epsilon(1e-12));
  }
}

TEST_CASE("step control, DOP853: a rejection cuts the step to 0.333 of it at most, an accepted step proposes "
          "h / clamp(err^(1/8) / 0.9, 1/6, 1/0.333)") {
  using T = frictionctl::dop853_detail::Tableau<double>;
  std::vector<Call> calls;
  frictionctl::Dop853Options<double> o;
  o.rtol = 1e-8;
  o.guess_first_step = false;
  o.first_step = 10.0;
  const V2 atol = V2::Constant(1e-10);
  frictionctl::Dop853<Recorded, V2> ode(Recorded{&calls}, 0.0, V2(1.0, 0.0), atol, o);
  // reinit called f(0, x0); then 11 stages an attempt, the first at c_1 h, and f at the accepted end
  REQUIRE(ode.step(100.0) == Dop853Status::ok);
  REQUIRE((calls.size() - 2) % 11 == 0);
  const std::vector<double> h = attempts(calls, 1, 11, (calls.size() - 2) / 11, 0.0, T::c[1]);
  REQUIRE(h.size() >= 5);
  // w h = 100, 33, 11, 3.7: far off, so the bound; later rejections cut less, never more
  CHECK(h[0] == doctest::Approx(10.0).epsilon(1e-12));
  for (std::size_t k = 1; k < 4; ++k) CHECK(h[k] / h[k - 1] == doctest::Approx(0.333).epsilon(1e-12));
  for (std::size_t k = 4; k < h.size(); ++k) CHECK((h[k] / h[k - 1] >= 0.333 * (1 - 1e-12) && h[k] < h[k - 1]));
  CHECK(ode.next_step() <= h.back() * (1.0 + 1e-12));  // no increase right after a rejection

  // accepted steps: Hairer's error norm from the recorded stages, and the proposal from it
  int checked = 0;
  for (int k = 0; k < 40; ++k) {
    const double t0 = ode.t();
    const V2 x0 = ode.state(), k0 = ode.derivative();
    const long rejected = ode.stats().rejected;
    calls.clear();
    REQUIRE(ode.step(100.0) == Dop853Status::ok);
    if (ode.stats().rejected != rejected) continue;
    REQUIRE(calls.size() == 12);
    const double hk = ode.t() - t0;
    V2 K[12];
    K[0] = k0;
    for (int s = 1; s < 12; ++s) K[s] = calls[static_cast<std::size_t>(s - 1)].f;
    V2 e5 = V2::Zero(), e3 = V2::Zero();
    for (int s = 0; s < 12; ++s) e5 += T::e5[s] * K[s];
    V2 inc8 = V2::Zero();
    for (int s = 0; s < 12; ++s) inc8 += T::a[12][s] * K[s];
    e3 = inc8 - T::e3adj[0] * K[0] - T::e3adj[8] * K[8] - T::e3adj[11] * K[11];
    const double n5 = rms(e5, x0, ode.state(), 1e-10, 1e-8), n3 = rms(e3, x0, ode.state(), 1e-10, 1e-8);
    // err = |h| err5 / sqrt(err5^2 + 0.01 err3^2) with the sums of squares (dop853.f)
    const double s5 = 2.0 * n5 * n5, s3 = 2.0 * n3 * n3;
    const double err = hk * s5 / std::sqrt(2.0 * (s5 + 0.01 * s3));
    const double q = std::pow(err, 0.125) / 0.9;
    if (q > 1.0 / 6.0 && q < 1.0 / 0.333) {
      CHECK(ode.next_step() == doctest::Approx(hk / q).epsilon(1e-9));
      ++checked;
    }
  }
  CHECK(checked >= 20);
}

TEST_CASE("step control, DOPRI5 (beta = 0): a rejection cuts the step to 0.2 of it at most, an accepted step "
          "proposes h / clamp(err^(1/5) / 0.9, 1/10, 5)") {
  using T = frictionctl::dopri5_detail::Tableau<double>;
  std::vector<Call> calls;
  frictionctl::Dopri5Options<double> o;
  o.rtol = 1e-8;
  o.beta = 0.0;  // the classical control: fac = err^(1/5) alone
  o.guess_first_step = false;
  o.first_step = 10.0;
  const V2 atol = V2::Constant(1e-10);
  frictionctl::Dopri5<Recorded, V2> ode(Recorded{&calls}, 0.0, V2(1.0, 0.0), atol, o);
  REQUIRE(ode.step(100.0) == Dop853Status::ok);
  // reinit called f(0, x0); then 6 calls an attempt, accepted or not, the first at 0.2 h
  REQUIRE((calls.size() - 1) % 6 == 0);
  const std::vector<double> h = attempts(calls, 1, 6, (calls.size() - 1) / 6, 0.0, T::c2);
  REQUIRE(h.size() >= 5);
  // w h = 100, 20, 4, 0.8: far off, so the bound; later rejections cut less, never more
  CHECK(h[0] == doctest::Approx(10.0).epsilon(1e-12));
  for (std::size_t k = 1; k < 4; ++k) CHECK(h[k] / h[k - 1] == doctest::Approx(0.2).epsilon(1e-12));
  for (std::size_t k = 4; k < h.size(); ++k) CHECK((h[k] / h[k - 1] >= 0.2 * (1 - 1e-12) && h[k] < h[k - 1]));
  CHECK(ode.next_step() <= h.back() * (1.0 + 1e-12));

  int checked = 0;
  for (int k = 0; k < 40; ++k) {
    const double t0 = ode.t();
    const V2 x0 = ode.state(), k1 = ode.derivative();
    const long rejected = ode.stats().rejected;
    calls.clear();
    REQUIRE(ode.step(100.0) == Dop853Status::ok);
    if (ode.stats().rejected != rejected) continue;
    REQUIRE(calls.size() == 6);
    const double hk = ode.t() - t0;
    // k2 .. k7 are the calls in order; the estimate is h (e1 k1 + e3 k3 + ... + e7 k7)
    const V2 e = hk * (T::e1 * k1 + T::e3 * calls[1].f + T::e4 * calls[2].f + T::e5 * calls[3].f +
                       T::e6 * calls[4].f + T::e7 * calls[5].f);
    const double err = rms(e, x0, ode.state(), 1e-10, 1e-8);
    const double q = std::pow(err, 0.2) / 0.9;
    if (q > 0.1 && q < 5.0) {
      CHECK(ode.next_step() == doctest::Approx(hk / q).epsilon(1e-9));
      ++checked;
    }
  }
  CHECK(checked >= 20);
}
