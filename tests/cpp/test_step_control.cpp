// The step-size control of the three adaptive one-step integrators, as docs/integrators.md states it
// (and Hairer's codes dop853.f, dopri5.f and rodas.f have it): the safety factor 0.9, the bounds on
// the ratio of a new step to the last, the smaller bound from RODAS's third rejection in a row on,
// and no increase right after a rejection. Each test records every right-hand side the integrator
// asks for; the attempted steps follow from the stage times t0 + c_i h, and the error each step
// measured from the stages recorded, so the rule is checked on what the integrator computed.
#include <algorithm>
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

// x1' = 0 before t = 0.3 and 1e3 after it: a step across the jump is rejected, and the step that
// ends before it is exact, so its proposal is the largest growth allowed.
struct Kink {
  using State = V2;
  std::vector<Call>* calls;
  void operator()(double t, const V2& x, V2& dx) const {
    dx << (t < 0.3 ? 0.0 : 1e3), 0.0;
    calls->push_back({t, x, dx});
  }
  void jacobian(double, const V2&, M2& J) const { J.setZero(); }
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

// The step each integrator proposes after an accepted step h from (x0, k0 = f(t0, x0)) to x1, from
// the calls of that step's accepted attempt (`c` points at its first), before the rule that no
// step grows right after a rejection; the error norm as each integrator takes it.
double rodas4_proposal(const Call* c, const V2& x0, const V2& x1, double h, double atol, double rtol) {
  // stiffly accurate: the last stage's argument (c[4]) is x1 - k6, and k6 is the estimate
  const double err = rms(x1 - c[4].x, x0, x1, atol, rtol);
  return h * std::min(6.0, std::max(0.2, 0.9 / std::pow(std::max(err, 1e-10), 0.25)));
}
double dop853_proposal(const Call* c, const V2& k0, const V2& x0, const V2& x1, double h, double atol,
                       double rtol) {
  using T = frictionctl::dop853_detail::Tableau<double>;
  V2 K[12];
  K[0] = k0;
  for (int s = 1; s < 12; ++s) K[s] = c[s - 1].f;
  V2 e5 = V2::Zero(), inc8 = V2::Zero();
  for (int s = 0; s < 12; ++s) {
    e5 += T::e5[s] * K[s];
    inc8 += T::a[12][s] * K[s];
  }
  const V2 e3 = inc8 - T::e3adj[0] * K[0] - T::e3adj[8] * K[8] - T::e3adj[11] * K[11];
  // err = h err5 / sqrt(n (err5 + 0.01 err3)), err5 and err3 the sums of squares, and a vanishing
  // denominator taken as 1 (dop853.f)
  const double n5 = rms(e5, x0, x1, atol, rtol), n3 = rms(e3, x0, x1, atol, rtol);
  const double s5 = 2.0 * n5 * n5, s3 = 2.0 * n3 * n3;
  const double deno = s5 + 0.01 * s3 > 0.0 ? s5 + 0.01 * s3 : 1.0;
  const double err = h * s5 / std::sqrt(2.0 * deno);
  return h / std::max(1.0 / 6.0, std::min(1.0 / 0.333, std::pow(err, 0.125) / 0.9));
}
double dopri5_proposal(const Call* c, const V2& k1, const V2& x0, const V2& x1, double h, double atol,
                       double rtol) {
  using T = frictionctl::dopri5_detail::Tableau<double>;
  // k2 .. k7 are the calls in order; the estimate is h (e1 k1 + e3 k3 + ... + e7 k7); beta = 0
  const V2 e = h * (T::e1 * k1 + T::e3 * c[1].f + T::e4 * c[2].f + T::e5 * c[3].f + T::e6 * c[4].f + T::e7 * c[5].f);
  return h / std::max(0.1, std::min(5.0, std::pow(rms(e, x0, x1, atol, rtol), 0.2) / 0.9));
}
doctest::Approx relative(double v, double eps) { return doctest::Approx(v).epsilon(eps).scale(0.0); }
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
  CHECK(h[0] == relative(10.0, 1e-12));
  CHECK(h[1] / h[0] == relative(0.2, 1e-12));
  CHECK(h[2] / h[1] == relative(0.2, 1e-12));
  for (std::size_t k = 3; k < h.size(); ++k) CHECK(h[k] / h[k - 1] == relative(0.1, 1e-12));
  CHECK(ode.t() == relative(h.back(), 1e-12));
  CHECK(ode.stats().rejected == 0);  // no step accepted before them: Hairer counts none
  CHECK(ode.stats().steps == static_cast<long>(h.size()));
}

TEST_CASE("step control, RODAS: an accepted step proposes 0.9 err^(-1/4) times itself, between 0.2 and 6") {
  std::vector<Call> calls;
  frictionctl::Rodas4Options<double> o;
  o.rtol = 1e-6;
  const V2 atol = V2::Constant(1e-9);
  frictionctl::Rodas4<Recorded, V2> ode(Recorded{&calls}, 0.0, V2(1.0, 0.0), atol, o);
  int inside = 0;
  for (int k = 0; k < 40; ++k) {
    const double t0 = ode.t();
    const V2 x0 = ode.state();
    const long rejected = ode.stats().rejected;
    calls.clear();
    REQUIRE(ode.step(100.0) == Dop853Status::ok);
    const double h = ode.t() - t0;
    // this step's calls: f(t0) (unless the first-step guess took it), df/dt, 5 stages an attempt
    REQUIRE(calls.size() >= 6);
    const Call* last = &calls[calls.size() - 5];
    CHECK(last->t == relative(t0 + 0.386 * h, 1e-12));
    const double proposed = rodas4_proposal(last, x0, ode.state(), h, 1e-9, 1e-6);
    const bool after_rejection = ode.stats().rejected != rejected;
    // k6 recovered as x1 - (x0 + sum a_6j k_j) carries the rounding of x (1e-16 of 1), about 1e-8 of
    // k6 itself here: the proposal to 1e-6
    CHECK(ode.next_step() == relative(after_rejection ? std::min(proposed, h) : proposed, 1e-6));
    const double ratio = proposed / h;
    if (ratio > 0.2 && ratio < 6.0) ++inside;
  }
  CHECK(inside >= 20);  // steps where the safety factor and the exponent, not a bound, set it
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
    CHECK(ros.next_step() / hr == relative(6.0, 1e-12));
    CHECK(dop.next_step() / h8 == relative(6.0, 1e-12));
    CHECK(dp5.next_step() / h5 == relative(10.0, 1e-12));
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
  CHECK(h[0] == relative(10.0, 1e-12));
  for (std::size_t k = 1; k < 4; ++k) CHECK(h[k] / h[k - 1] == relative(0.333, 1e-12));
  for (std::size_t k = 4; k < h.size(); ++k) CHECK((h[k] / h[k - 1] >= 0.333 * (1 - 1e-12) && h[k] < h[k - 1]));

  // accepted steps: Hairer's error norm from the recorded stages, and the proposal from it
  int inside = 0;
  for (int k = 0; k < 40; ++k) {
    const double t0 = ode.t();
    const V2 x0 = ode.state(), k0 = ode.derivative();
    const long rejected = ode.stats().rejected;
    calls.clear();
    REQUIRE(ode.step(100.0) == Dop853Status::ok);
    REQUIRE(calls.size() >= 12);  // 11 stages an attempt, f at the new point
    const double hk = ode.t() - t0;
    const double proposed = dop853_proposal(&calls[calls.size() - 12], k0, x0, ode.state(), hk, 1e-10, 1e-8);
    const bool after_rejection = ode.stats().rejected != rejected;
    CHECK(ode.next_step() == relative(after_rejection ? std::min(proposed, hk) : proposed, 1e-9));
    const double ratio = proposed / hk;
    if (ratio > 0.333 && ratio < 6.0) ++inside;
  }
  CHECK(inside >= 20);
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
  CHECK(h[0] == relative(10.0, 1e-12));
  for (std::size_t k = 1; k < 4; ++k) CHECK(h[k] / h[k - 1] == relative(0.2, 1e-12));
  for (std::size_t k = 4; k < h.size(); ++k) CHECK((h[k] / h[k - 1] >= 0.2 * (1 - 1e-12) && h[k] < h[k - 1]));

  int inside = 0;
  for (int k = 0; k < 40; ++k) {
    const double t0 = ode.t();
    const V2 x0 = ode.state(), k1 = ode.derivative();
    const long rejected = ode.stats().rejected;
    calls.clear();
    REQUIRE(ode.step(100.0) == Dop853Status::ok);
    REQUIRE(calls.size() >= 6);
    const double hk = ode.t() - t0;
    const double proposed = dopri5_proposal(&calls[calls.size() - 6], k1, x0, ode.state(), hk, 1e-10, 1e-8);
    const bool after_rejection = ode.stats().rejected != rejected;
    CHECK(ode.next_step() == relative(after_rejection ? std::min(proposed, hk) : proposed, 1e-9));
    const double ratio = proposed / hk;
    if (ratio > 0.2 && ratio < 10.0) ++inside;
  }
  CHECK(inside >= 20);
}

TEST_CASE("step control, RODAS, DOP853, DOPRI5: no step grows right after a rejection") {
  // Steps across a jump in t are rejected until one ends before it; that one is exact, and its
  // proposal (the largest growth) is cut to the step itself. The oscillator's starts check the
  // rule where the proposal is below the step as well.
  int bites[3] = {0, 0, 0}, runs = 0;
  for (int kind = 0; kind < 2; ++kind) {
    for (double h0 = 0.5; h0 <= 20.0; h0 *= 1.25) {
      ++runs;
      const V2 x0(1.0, 0.0), atol = V2::Constant(1e-10);
      auto check = [&](auto& ode, std::vector<Call>& calls, int which, std::size_t per, auto proposal) {
        REQUIRE(ode.step(100.0) == Dop853Status::ok);
        REQUIRE(ode.stats().steps > 1);  // rejected at least once
        const double h = ode.t(), p = proposal(&calls[calls.size() - per], ode.state(), h);
        CHECK(ode.next_step() == relative(std::min(p, h), which == 0 ? 1e-6 : 1e-9));
        if (p > h * (1 + 1e-6)) ++bites[which];
      };
      auto run = [&](auto make) {
        std::vector<Call> calls;
        if (kind == 0) {
          make(Recorded{&calls}, calls);
        } else {
          make(Kink{&calls}, calls);
        }
      };
      run([&](auto sys, std::vector<Call>& calls) {
        frictionctl::Rodas4Options<double> o;
        o.rtol = 1e-8;
        o.guess_first_step = false;
        o.first_step = h0;
        frictionctl::Rodas4<decltype(sys), V2> ode(sys, 0.0, x0, atol, o);
        check(ode, calls, 0, 5, [&](const Call* c, const V2& x1, double h) {
          return rodas4_proposal(c, x0, x1, h, 1e-10, 1e-8);
        });
      });
      run([&](auto sys, std::vector<Call>& calls) {
        frictionctl::Dop853Options<double> o;
        o.rtol = 1e-8;
        o.guess_first_step = false;
        o.first_step = h0;
        frictionctl::Dop853<decltype(sys), V2> ode(sys, 0.0, x0, atol, o);
        const V2 k0 = ode.derivative();
        check(ode, calls, 1, 12, [&](const Call* c, const V2& x1, double h) {
          return dop853_proposal(c, k0, x0, x1, h, 1e-10, 1e-8);
        });
      });
      run([&](auto sys, std::vector<Call>& calls) {
        frictionctl::Dopri5Options<double> o;
        o.rtol = 1e-8;
        o.beta = 0.0;
        o.guess_first_step = false;
        o.first_step = h0;
        frictionctl::Dopri5<decltype(sys), V2> ode(sys, 0.0, x0, atol, o);
        const V2 k1 = ode.derivative();
        check(ode, calls, 2, 6, [&](const Call* c, const V2& x1, double h) {
          return dopri5_proposal(c, k1, x0, x1, h, 1e-10, 1e-8);
        });
      });
    }
  }
  CAPTURE(runs);
  CAPTURE(bites[0]);
  CAPTURE(bites[1]);
  CAPTURE(bites[2]);
  CHECK(bites[0] >= 3);
  CHECK(bites[1] >= 3);
  CHECK(bites[2] >= 3);
}
