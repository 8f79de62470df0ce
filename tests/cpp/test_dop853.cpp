// DOP853 against truths nobody here chose: closed-form solutions, the method's orders (8 for the
// step, 7 for the dense output), the periodicity of the Arenstorf orbit, Hairer's stiffness test, and
// the root finder on the dense output against the closed-form crossing times.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <doctest/doctest.h>

#include "frictionctl/core/types.hpp"
#include "frictionctl/integrate/dop853.hpp"
#include "frictionctl/integrate/dop853_roots.hpp"

namespace {
using V1 = frictionctl::Vec<double, 1>;
using V2 = frictionctl::Vec<double, 2>;
using V4 = frictionctl::Vec<double, 4>;
using frictionctl::Dop853;
using frictionctl::Dop853Options;
using frictionctl::Dop853Status;

auto oscillator = [](double, const V2& x, V2& dx) noexcept { dx << x(1), -x(0); };
using Osc = Dop853<decltype(oscillator), V2>;

Dop853Options<double> with_tol(double rtol) {
  Dop853Options<double> o;
  o.rtol = rtol;
  return o;
}

// Largest error of x(t) = (cos t, -sin t) on a grid of dense outputs over [0, 20].
double oscillator_error(double tol, Osc::Scalar max_step = std::numeric_limits<double>::infinity()) {
  auto o = with_tol(tol);
  o.max_step = max_step;
  Osc s(oscillator, 0.0, V2(1.0, 0.0), V2::Constant(tol), o);
  double err = 0.0;
  V2 x;
  for (int k = 1; k <= 400; ++k) {
    const double t = 0.05 * k;
    REQUIRE(s.advance(t, 20.0, x) == Dop853Status::ok);
    err = std::max(err, std::hypot(x(0) - std::cos(t), x(1) + std::sin(t)));
  }
  return err;
}
}  // namespace

TEST_CASE("dop853: the global error follows the tolerance on the harmonic oscillator") {
  for (double tol : {1e-5, 1e-7, 1e-9, 1e-11}) {
    const double err = oscillator_error(tol);
    CHECK(err < 10.0 * tol);
    CHECK(err > 0.01 * tol);  // and it is not a far more expensive run than asked for
  }
}

TEST_CASE("dop853: order 8 for the steps, order 7 for the dense output") {
  // Steps forced to h by max_step with a tolerance that never rejects them.
  auto run = [](double h, double& err_end, double& err_mid) {
    auto o = with_tol(1.0);
    o.max_step = h;
    Osc s(oscillator, 0.0, V2(1.0, 0.0), V2::Constant(1.0), o);
    V2 x;
    REQUIRE(s.advance(4.0, 4.0, x) == Dop853Status::ok);
    CHECK(s.stats().rejected == 0);
    err_end = std::hypot(x(0) - std::cos(4.0), x(1) + std::sin(4.0));
    // within the last step: the dense output against the exact solution
    const double tm = s.t_old() + 0.37 * (s.t() - s.t_old());
    V2 xm;
    s.interpolate(tm, xm);
    err_mid = std::hypot(xm(0) - std::cos(tm), xm(1) + std::sin(tm));
  };
  double e1, m1, e2, m2;
  run(0.4, e1, m1);
  run(0.2, e2, m2);
  CHECK(std::log2(e1 / e2) == doctest::Approx(8.0).epsilon(0.08));
  // the interpolant's own error is O(h^8) locally (order 7), on top of the propagated O(h^8) one
  CHECK(std::log2(m1 / m2) > 7.0);
}

TEST_CASE("dop853: the Arenstorf orbit closes after one period") {
  // Restricted three-body problem (Hairer, Norsett, Wanner, Sec. II.0): periodic with period T.
  const double mu = 0.012277471, mup = 1.0 - mu;
  auto f = [=](double, const V4& y, V4& dy) noexcept {
    const double d1 = std::pow((y(0) + mu) * (y(0) + mu) + y(1) * y(1), 1.5);
    const double d2 = std::pow((y(0) - mup) * (y(0) - mup) + y(1) * y(1), 1.5);
    dy << y(2), y(3), y(0) + 2.0 * y(3) - mup * (y(0) + mu) / d1 - mu * (y(0) - mup) / d2,
        y(1) - 2.0 * y(2) - mup * y(1) / d1 - mu * y(1) / d2;
  };
  const double T = 17.0652165601579625588917206249;
  const V4 y0(0.994, 0.0, 0.0, -2.00158510637908252240537862224);
  double prev = 1.0;
  for (double tol : {1e-8, 1e-10, 1e-12}) {
    Dop853<decltype(f), V4> s(f, 0.0, y0, V4::Constant(tol), with_tol(tol));
    V4 y;
    REQUIRE(s.advance(T, T, y) == Dop853Status::ok);
    const double err = (y - y0).norm();
    CHECK(err < 1e5 * tol);  // the orbit's close approaches amplify local errors
    CHECK(err < prev);
    prev = err;
    // 12 right-hand sides for an accepted step, 11 for a rejected one, 2 for the start; no dense
    // output, the last step ending at T exactly.
    const auto& st = s.stats();
    CHECK(st.rhs_evals == 12 * st.accepted + 11 * (st.steps - st.accepted) + 2);
    CHECK(st.dense_steps == 0);
  }
}

TEST_CASE("dop853: a given first step is used, without the first-step guess") {
  auto o = with_tol(1e-8);
  o.guess_first_step = false;
  o.first_step = 1e-3;
  Osc s(oscillator, 0.0, V2(1.0, 0.0), V2::Constant(1e-8), o);
  CHECK(s.next_step() == 1e-3);
  REQUIRE(s.step(10.0) == Dop853Status::ok);
  CHECK(s.t() == 1e-3);
  CHECK(s.stats().rhs_evals == 13);  // no first-step guess: 1 for the start, 12 for the step
  s.reinit(1.0, V2(std::cos(1.0), -std::sin(1.0)));  // a restart uses it too
  CHECK(s.next_step() == 1e-3);
  V2 x;
  REQUIRE(s.advance(20.0, 20.0, x) == Dop853Status::ok);
  CHECK(std::hypot(x(0) - std::cos(20.0), x(1) + std::sin(20.0)) < 1e-6);
}

TEST_CASE("dop853: outputs inside a step come from the dense output, not from shorter steps") {
  Osc coarse(oscillator, 0.0, V2(1.0, 0.0), V2::Constant(1e-8), with_tol(1e-8));
  V2 x;
  REQUIRE(coarse.advance(20.0, 20.0, x) == Dop853Status::ok);
  Osc fine(oscillator, 0.0, V2(1.0, 0.0), V2::Constant(1e-8), with_tol(1e-8));
  for (int k = 1; k <= 2000; ++k) REQUIRE(fine.advance(0.01 * k, 20.0, x) == Dop853Status::ok);
  CHECK(fine.stats().accepted == coarse.stats().accepted);
  CHECK(std::hypot(x(0) - std::cos(20.0), x(1) + std::sin(20.0)) < 1e-7);
}

TEST_CASE("dop853: a stiff problem is reported, not ground through") {
  // y' = -1e6 (y - cos t): the step is held at |h lambda| ~ 6 by stability, not by accuracy.
  auto f = [](double t, const V1& y, V1& dy) noexcept { dy(0) = -1e6 * (y(0) - std::cos(t)); };
  Dop853<decltype(f), V1> s(f, 0.0, V1(0.0), V1::Constant(1e-9), with_tol(1e-6));
  V1 y;
  CHECK(s.advance(10.0, 10.0, y) == Dop853Status::stiff);
  CHECK(s.stiff());
  CHECK(s.stiff_time() < 0.1);
  CHECK(s.stiffness_estimate() > 6.1);
  auto o = with_tol(1e-6);
  o.stop_when_stiff = false;
  o.max_steps = 1000;
  Dop853<decltype(f), V1> t(f, 0.0, V1(0.0), V1::Constant(1e-9), o);
  CHECK(t.advance(10.0, 10.0, y) == Dop853Status::too_much_work);
}

TEST_CASE("dop853: a blow-up stops with a status near the singularity") {
  // y' = y^2, y(0) = 1: y = 1 / (1 - t), singular at t = 1.
  auto f = [](double, const V1& y, V1& dy) noexcept { dy(0) = y(0) * y(0); };
  Dop853<decltype(f), V1> s(f, 0.0, V1(1.0), V1::Constant(1e-10), with_tol(1e-10));
  V1 y;
  const Dop853Status st = s.advance(2.0, 2.0, y);
  CAPTURE(std::string(frictionctl::to_string(st)));
  CHECK(st != Dop853Status::ok);
  CHECK(std::abs(s.t() - 1.0) < 1e-3);
}

TEST_CASE("dop853: restarts and stop times: a kink at t = 1 is stepped onto exactly") {
  // x' = -x for t < 1 and x' = +1 after: exact x(2) = e^-1 + 1.
  double kick = 0.0;
  auto f = [&kick](double, const V1& x, V1& dx) noexcept { dx(0) = kick > 0 ? 1.0 : -x(0); };
  Dop853<decltype(f), V1> s(f, 0.0, V1(1.0), V1::Constant(1e-12), with_tol(1e-12));
  V1 x;
  REQUIRE(s.advance(1.0, 1.0, x) == Dop853Status::ok);
  CHECK(s.t() == 1.0);
  kick = 1.0;
  s.reinit(1.0, x);
  REQUIRE(s.advance(2.0, 2.0, x) == Dop853Status::ok);
  CHECK(x(0) == doctest::Approx(std::exp(-1.0) + 1.0).epsilon(1e-11));
  CHECK(s.stats().restarts == 1);
}

TEST_CASE("dop853: noexcept follows the right-hand side, and its exception propagates") {
  static_assert(noexcept(std::declval<Osc&>().step(1.0)), "a noexcept right-hand side gives a noexcept step");
  struct Boom : std::runtime_error {
    using std::runtime_error::runtime_error;
  };
  int calls = 0;
  auto g = [&calls](double, const V2& x, V2& dx) {
    if (++calls > 30) throw Boom("from the right-hand side");
    dx << x(1), -x(0);
  };
  using G = Dop853<decltype(g), V2>;
  static_assert(!noexcept(std::declval<G&>().step(1.0)), "a throwing right-hand side gives a throwing step");
  G s(g, 0.0, V2(1.0, 0.0), V2::Constant(1e-8), with_tol(1e-8));
  V2 x;
  CHECK_THROWS_AS(s.advance(100.0, 100.0, x), Boom);
}

TEST_CASE("dop853: float") {
  using F2 = frictionctl::Vec<float, 2>;
  auto f = [](float, const F2& x, F2& dx) noexcept { dx << x(1), -x(0); };
  Dop853Options<float> o;
  o.rtol = 1e-5f;
  Dop853<decltype(f), F2> s(f, 0.0f, F2(1.0f, 0.0f), F2::Constant(1e-5f), o);
  F2 x = F2::Zero();
  REQUIRE(s.advance(2.0f, 2.0f, x) == Dop853Status::ok);
  CHECK(std::hypot(x(0) - std::cos(2.0f), x(1) + std::sin(2.0f)) < 1e-4f);
}

// ---- root finding on the dense output (Dop853Roots) ----

namespace {
using frictionctl::Dop853Roots;
const double kPi = std::acos(-1.0);

// Steps the oscillator x = (cos t, -sin t) from 0 and returns the times of the first `n`
// crossings `roots` reports, going on after each (no restart: resume() looks at the rest of the
// step), with the indices found there.
std::vector<double> steps;  // the ends of the steps the last crossings() call took

template <typename G>
std::vector<std::pair<double, int>> crossings(G g, int n_fn, int n, double rtol, double t_end = 20.0) {
  Osc s(oscillator, 0.0, V2(1.0, 0.0), V2::Constant(rtol), with_tol(rtol));
  Dop853Roots<V2, 4> roots(n_fn);
  roots.start(0.0, V2(1.0, 0.0), g);
  std::vector<std::pair<double, int>> out;
  steps.clear();
  while (static_cast<int>(out.size()) < n && s.t() < t_end) {
    REQUIRE(s.step(t_end) == Dop853Status::ok);
    steps.push_back(s.t());
    for (bool crossed = roots.check(s, g); crossed; crossed = roots.resume(s, g)) {
      int which = 0;
      for (int i = 0; i < n_fn; ++i)
        if (roots.found(i)) which |= 1 << i;
      // the state reported is the interpolant's there, which is the closed form to the tolerance
      CHECK(std::abs(roots.state()(0) - std::cos(roots.t())) < 100 * rtol);
      CHECK(roots.t() > s.t_old());
      CHECK(roots.t() <= s.t());
      out.emplace_back(roots.t(), which);
    }
  }
  return out;
}
}  // namespace

TEST_CASE("dop853 roots: falling crossings of cos t and -cos t, at their closed-form times") {
  // g0 = x0 = cos t falls through 0 at pi/2 + 2 pi k; g1 = -cos t at 3 pi/2 + 2 pi k. The rising
  // crossings in between are not roots.
  auto g = [](double, const V2& x, double* out) {
    out[0] = x(0);
    out[1] = -x(0);
  };
  const auto c = crossings(g, 2, 4, 1e-10);
  REQUIRE(c.size() == 4);
  const double expect[] = {kPi / 2, 3 * kPi / 2, 5 * kPi / 2, 7 * kPi / 2};
  const int which[] = {1, 2, 1, 2};
  for (int i = 0; i < 4; ++i) {
    CHECK(std::abs(c[i].first - expect[i]) < 1e-9);
    CHECK(c[i].second == which[i]);
  }
}

TEST_CASE("dop853 roots: the earliest of two crossings in a step, then the other") {
  // cos t - 0.5 falls at pi/3, cos t - 0.2 at acos(0.2): with a loose tolerance one step covers
  // both, and the earlier one comes first.
  auto g = [](double, const V2& x, double* out) {
    out[0] = x(0) - 0.2;
    out[1] = x(0) - 0.5;
  };
  const auto c = crossings(g, 2, 2, 1e-5);
  REQUIRE(c.size() == 2);
  // one step covers both crossings (what this case is about)
  std::size_t in_one = 0;
  for (std::size_t i = 1; i < steps.size(); ++i)
    if (steps[i - 1] < c[0].first && c[1].first <= steps[i]) in_one = i;
  CHECK(in_one > 0);
  CHECK(std::abs(c[0].first - kPi / 3) < 1e-4);
  CHECK(c[0].second == 2);
  CHECK(std::abs(c[1].first - std::acos(0.2)) < 1e-4);
  CHECK(c[1].second == 1);
}

TEST_CASE("dop853 roots: a function that starts at 0 is masked until it leaves 0") {
  // x1 = -sin t starts at exactly 0 and falls: no root at t = 0; it rises through 0 at pi (not a
  // root) and falls through 0 at 2 pi, the first one reported.
  auto g = [](double, const V2& x, double* out) { out[0] = x(1); };
  const auto c = crossings(g, 1, 1, 1e-10);
  REQUIRE(c.size() == 1);
  CHECK(std::abs(c[0].first - 2 * kPi) < 1e-9);
}

TEST_CASE("dop853 roots: none, and float") {
  auto g = [](double, const V2& x, double* out) { out[0] = x(0) + 2.0; };  // never reaches 0
  CHECK(crossings(g, 1, 1, 1e-8).empty());
  using F2 = frictionctl::Vec<float, 2>;
  auto f = [](float, const F2& x, F2& dx) noexcept { dx << x(1), -x(0); };
  Dop853Options<float> o;
  o.rtol = 1e-5f;
  Dop853<decltype(f), F2> s(f, 0.0f, F2(1.0f, 0.0f), F2::Constant(1e-5f), o);
  auto gf = [](float, const F2& x, float* out) noexcept { out[0] = x(0); };
  Dop853Roots<F2, 1> roots(1);
  roots.start(0.0f, F2(1.0f, 0.0f), gf);
  bool found = false;
  while (!found && s.t() < 3.0f) {
    REQUIRE(s.step(3.0f) == Dop853Status::ok);
    found = roots.check(s, gf);
  }
  REQUIRE(found);
  CHECK(std::abs(roots.t() - 0.5f * static_cast<float>(kPi)) < 1e-4f);
}

TEST_CASE("dop853 roots: a crossing inside one long step, found with a maximum gap") {
  // x' = 0: the error estimate is 0 and the steps grow to the whole interval, while the root
  // function moves with t alone. (t - 2)^2 - 0.25 falls through 0 at t = 1.5 and rises at 2.5,
  // inside a step from 0 to 10 whose ends both see it positive.
  auto still = [](double, const V1&, V1& dx) noexcept { dx.setZero(); };
  auto g = [](double t, const V1&, double* out) { out[0] = (t - 2.0) * (t - 2.0) - 0.25; };
  for (const double gap : {std::numeric_limits<double>::infinity(), 0.1}) {
    Dop853Options<double> o;
    o.rtol = 1e-8;
    o.guess_first_step = false;
    o.first_step = 10.0;  // the one step from 0 to 10
    Dop853<decltype(still), V1> s(still, 0.0, V1::Zero(), V1::Constant(1e-10), o);
    Dop853Roots<V1, 1> roots(1);
    roots.set_max_gap(gap);
    roots.start(0.0, V1::Zero(), g);
    bool found = false;
    int steps_over_the_pair = 0;
    while (!found && s.t() < 10.0) {
      REQUIRE(s.step(10.0) == Dop853Status::ok);
      if (s.t_old() < 1.5 && s.t() > 2.5) ++steps_over_the_pair;
      found = roots.check(s, g);
    }
    REQUIRE(steps_over_the_pair == 1);  // one step spans both crossings: what this case is about
    if (std::isinf(gap)) {
      CHECK_FALSE(found);  // the step's ends alone miss the pair
    } else {
      REQUIRE(found);
      CHECK(std::abs(roots.t() - 1.5) < 1e-12);
    }
  }
}
