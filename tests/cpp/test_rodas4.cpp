// RODAS (rodas4.hpp) against truths nobody here chose: the matrix exponential of a stiff linear
// system, the Prothero-Robinson problem (stiff and time-dependent: its exact solution is cos t),
// the method's order 4 and its dense output's order 3, and what a step costs.
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Core>
#include <Eigen/LU>

#include <doctest/doctest.h>

#include "frictionctl/core/types.hpp"
#include "frictionctl/integrate/rodas4.hpp"

namespace {
using V1 = frictionctl::Vec<double, 1>;
using V2 = frictionctl::Vec<double, 2>;
using V3 = frictionctl::Vec<double, 3>;
using M1 = Eigen::Matrix<double, 1, 1>;
using M2 = Eigen::Matrix<double, 2, 2>;
using M3 = Eigen::Matrix<double, 3, 3>;
using frictionctl::Dop853Status;
using frictionctl::Rodas4;
using frictionctl::Rodas4Options;

struct Oscillator {
  using State = V2;
  void operator()(double, const V2& x, V2& dx) const noexcept { dx << x(1), -x(0); }
  void jacobian(double, const V2&, M2& J) const noexcept { J << 0.0, 1.0, -1.0, 0.0; }
};

// x' = A x with A = V diag(-1, -1e3, -1e6) V^-1: stiffness ratio 1e6, exact by the eigenvectors.
struct StiffLinear {
  M3 V, Vinv, A;
  V3 lambda{-1.0, -1e3, -1e6};
  StiffLinear() {
    V << 1, 1, 0, 0, 1, 1, 1, 0, 1;
    Vinv = V.inverse();
    A = V * lambda.asDiagonal() * Vinv;
  }
  void operator()(double, const V3& x, V3& dx) const noexcept { dx = A * x; }
  void jacobian(double, const V3&, M3& J) const noexcept { J = A; }
  V3 exact(double t, const V3& x0) const {
    const V3 e(std::exp(lambda(0) * t), std::exp(lambda(1) * t), std::exp(lambda(2) * t));
    return V * e.asDiagonal() * Vinv * x0;
  }
};

// Prothero-Robinson: y' = L (y - cos t) - sin t, y(0) = 1, exact y = cos t, with L = -1e6: the
// df/dt terms of the stages matter (the forcing is in t), and stiff accuracy keeps the order.
struct ProtheroRobinson {
  double L = -1e6;
  void operator()(double t, const V1& y, V1& dy) const noexcept { dy(0) = L * (y(0) - std::cos(t)) - std::sin(t); }
  void jacobian(double, const V1&, M1& J) const noexcept { J(0, 0) = L; }
};

// y' = -y + sin 5t, y(0) = 1: y = (31 e^-t + sin 5t - 5 cos 5t) / 26. Forced in t, not stiff: the
// stage times alpha_i and the df/dt weights gamma_i enter the order (and f(0, y0) != 0, so a badly
// scaled difference for df/dt shows).
struct Forced {
  void operator()(double t, const V1& y, V1& dy) const noexcept { dy(0) = -y(0) + std::sin(5.0 * t); }
  void jacobian(double, const V1&, M1& J) const noexcept { J(0, 0) = -1.0; }
  static double exact(double t) { return (31.0 * std::exp(-t) + std::sin(5.0 * t) - 5.0 * std::cos(5.0 * t)) / 26.0; }
};

Rodas4Options<double> with_tol(double rtol) {
  Rodas4Options<double> o;
  o.rtol = rtol;
  return o;
}
}  // namespace

TEST_CASE("rodas4: order 4 for the steps, order 3 for the dense output") {
  // Steps forced to h by max_step with a tolerance that never rejects them.
  auto run = [](double h, double& err_end, double& err_mid) {
    auto o = with_tol(1.0);
    o.max_step = h;
    Rodas4<Oscillator, V2> s(Oscillator{}, 0.0, V2(1.0, 0.0), V2::Constant(1.0), o);
    V2 x;
    REQUIRE(s.advance(4.0, 4.0, x) == Dop853Status::ok);
    CHECK(s.stats().rejected == 0);
    err_end = std::hypot(x(0) - std::cos(4.0), x(1) + std::sin(4.0));
    const double tm = s.t_old() + 0.37 * (s.t() - s.t_old());
    V2 xm;
    s.interpolate(tm, xm);
    err_mid = std::hypot(xm(0) - std::cos(tm), xm(1) + std::sin(tm));
  };
  double e1, m1, e2, m2;
  run(0.1, e1, m1);
  run(0.05, e2, m2);
  CHECK(std::log2(e1 / e2) == doctest::Approx(4.0).epsilon(0.06));
  // the dense output's own error is O(h^4) locally (order 3)
  CHECK(std::log2(m1 / m2) > 3.5);
}

TEST_CASE("rodas4: order 4 on a problem forced in t (the stage times and the df/dt terms)") {
  auto run = [](double h) {
    auto o = with_tol(1.0);
    o.max_step = h;
    Rodas4<Forced, V1> s(Forced{}, 0.0, V1(1.0), V1::Constant(1.0), o);
    V1 y = V1::Zero();
    REQUIRE(s.advance(2.0, 2.0, y) == Dop853Status::ok);
    CHECK(s.stats().rejected == 0);
    return std::abs(y(0) - Forced::exact(2.0));
  };
  CHECK(std::log2(run(0.05) / run(0.025)) == doctest::Approx(4.0).epsilon(0.08));
}

TEST_CASE("rodas4: max_step bounds every step, and a step grows at most 6-fold") {
  auto o = with_tol(1e-3);
  o.max_step = 0.3;
  o.guess_first_step = false;
  o.first_step = 1e-6;  // far below what the tolerance allows: the step grows at the limit
  Rodas4<Oscillator, V2> s(Oscillator{}, 0.0, V2(1.0, 0.0), V2::Constant(1e-3), o);
  double h_prev = 0.0, longest = 0.0, most_growth = 0.0;
  while (s.t() < 20.0) {
    REQUIRE(s.step(20.0) == Dop853Status::ok);
    const double h = s.t() - s.t_old();
    longest = std::max(longest, h);
    if (h_prev > 0.0) most_growth = std::max(most_growth, h / h_prev);
    h_prev = h;
  }
  CHECK(longest <= 0.3 * (1.0 + 1e-12));
  CHECK(longest > 0.29);  // the bound is what limits the steps here
  CHECK(most_growth <= 6.0 * (1.0 + 1e-12));
  CHECK(most_growth > 5.99);
}

TEST_CASE("rodas4: a step cut short to end on a stop time leaves the step proposed before the cut") {
  Rodas4<Oscillator, V2> s(Oscillator{}, 0.0, V2(1.0, 0.0), V2::Constant(1e-8), with_tol(1e-8));
  for (int k = 0; k < 5; ++k) REQUIRE(s.step(100.0) == Dop853Status::ok);
  const double h = s.next_step();
  const double t_stop = s.t() + 0.1 * h;
  REQUIRE(s.step(t_stop) == Dop853Status::ok);
  CHECK(s.t() == t_stop);
  CHECK(s.next_step() == h);  // a restart at t_stop (a sample) goes on with it
  s.reinit(s.t(), s.state());
  CHECK(s.next_step() == h);
}

TEST_CASE("rodas4: a matrix I / (h gamma) - J that stays singular ends the step after five halvings") {
  // J = 1e30 (1 1; 1 1): I / (h gamma) - J rounds to -J, singular, for every step tried here
  struct Singular {
    void operator()(double, const V2& x, V2& dx) const noexcept { dx.setConstant(1e30 * (x(0) + x(1))); }
    void jacobian(double, const V2&, M2& J) const noexcept { J.setConstant(1e30); }
  };
  auto o = with_tol(1e-6);
  o.guess_first_step = false;
  o.first_step = 1e-3;
  Rodas4<Singular, V2> s(Singular{}, 0.0, V2(1e-30, -1e-30), V2::Constant(1e-6), o);
  CHECK(s.step(1.0) == Dop853Status::step_too_small);
  CHECK(s.stats().decompositions == 6);
  CHECK(s.next_step() == doctest::Approx(1e-3 / 32.0));
}

TEST_CASE("rodas4: the global error follows the tolerance on the harmonic oscillator") {
  double prev = 1.0;
  for (double tol : {1e-4, 1e-6, 1e-8, 1e-10}) {
    Rodas4<Oscillator, V2> s(Oscillator{}, 0.0, V2(1.0, 0.0), V2::Constant(tol), with_tol(tol));
    double err = 0.0;
    V2 x;
    for (int k = 1; k <= 400; ++k) {
      const double t = 0.05 * k;
      REQUIRE(s.advance(t, 20.0, x) == Dop853Status::ok);
      err = std::max(err, std::hypot(x(0) - std::cos(t), x(1) + std::sin(t)));
    }
    CAPTURE(tol);
    CHECK(err < 100.0 * tol);
    CHECK(err < prev);
    prev = err;
  }
}

TEST_CASE("rodas4: a stiff linear system (stiffness ratio 1e6) against its matrix exponential") {
  const StiffLinear sys;
  const V3 x0(1.0, -2.0, 0.5);
  for (double tol : {1e-5, 1e-7, 1e-9}) {
    Rodas4<StiffLinear, V3> s(sys, 0.0, x0, V3::Constant(tol * 1e-3), with_tol(tol));
    double err = 0.0;
    V3 x = V3::Zero();
    for (int k = 1; k <= 100; ++k) {
      const double t = 0.1 * k;
      REQUIRE(s.advance(t, 10.0, x) == Dop853Status::ok);
      err = std::max(err, (x - sys.exact(t, x0)).cwiseAbs().maxCoeff());
    }
    CAPTURE(tol);
    CHECK(err < 10.0 * tol);
    // an explicit method would need |h lambda| < 4, i.e. some 2.5e6 steps over the 10 s
    CHECK(s.stats().steps < 2000);
  }
}

TEST_CASE("rodas4: Prothero-Robinson (stiff, forced in t) at the tolerance, and its cost") {
  for (double tol : {1e-4, 1e-6, 1e-8}) {
    // from y = 2, off the solution cos t: a transient of time constant 1e-6 first
    Rodas4<ProtheroRobinson, V1> s(ProtheroRobinson{}, 0.0, V1(2.0), V1::Constant(tol), with_tol(tol));
    double err = 0.0;
    V1 y = V1::Zero();
    // Steps end on the outputs: here the error estimate sees only the stiff component, which a
    // stiffly accurate method puts on cos t at every step's end, so steps grow to the length of
    // the interval, far beyond what a 3rd-order dense output follows.
    for (int k = 1; k <= 100; ++k) {
      const double t = 0.1 * k;
      REQUIRE(s.advance(t, t, y) == Dop853Status::ok);
      err = std::max(err, std::abs(y(0) - std::cos(t)));
    }
    CAPTURE(tol);
    CHECK(err < tol);
    // 2 for the start (the derivative, the first-step guess); each step f at its start (but the
    // first), a Jacobian, a df/dt and 5 stages per attempt; one factorisation per attempt
    const auto& st = s.stats();
    CHECK(st.rhs_evals == 2 + (st.jac_evals - 1) + st.jac_evals + 5 * st.steps);
    CHECK(st.jac_evals == st.accepted);
    CHECK(st.decompositions == st.steps);
  }
}

TEST_CASE("rodas4: a restart keeps the proposed step unless asked to guess anew") {
  Rodas4<Oscillator, V2> s(Oscillator{}, 0.0, V2(1.0, 0.0), V2::Constant(1e-8), with_tol(1e-8));
  V2 x;
  REQUIRE(s.advance(1.0, 1.0, x) == Dop853Status::ok);
  const double h = s.next_step();
  const long rhs = s.stats().rhs_evals;
  s.reinit(1.0, x);
  CHECK(s.next_step() == h);
  CHECK(s.stats().rhs_evals == rhs);  // no guess; the derivative there comes with the next step
  CHECK(s.stats().restarts == 1);

  auto o = with_tol(1e-8);
  o.keep_step_on_reinit = false;
  Rodas4<Oscillator, V2> g(Oscillator{}, 0.0, V2(1.0, 0.0), V2::Constant(1e-8), o);
  REQUIRE(g.advance(1.0, 1.0, x) == Dop853Status::ok);
  const long rhs_g = g.stats().rhs_evals;
  g.reinit(1.0, x);
  CHECK(g.stats().rhs_evals == rhs_g + 2);  // the derivative and the first-step guess
  REQUIRE(g.advance(2.0, 2.0, x) == Dop853Status::ok);
  CHECK(std::hypot(x(0) - std::cos(2.0), x(1) + std::sin(2.0)) < 1e-6);
}

TEST_CASE("rodas4: a given first step is used, a stop time is stepped onto exactly") {
  auto o = with_tol(1e-8);
  o.guess_first_step = false;
  o.first_step = 1e-3;
  Rodas4<Oscillator, V2> s(Oscillator{}, 0.0, V2(1.0, 0.0), V2::Constant(1e-8), o);
  CHECK(s.next_step() == 1e-3);
  REQUIRE(s.step(10.0) == Dop853Status::ok);
  CHECK(s.t() == 1e-3);
  V2 x;
  REQUIRE(s.advance(0.75, 0.75, x) == Dop853Status::ok);
  CHECK(s.t() == 0.75);
}

TEST_CASE("rodas4: a non-finite right-hand side and a blow-up end with a status") {
  struct Nan {
    void operator()(double t, const V1& y, V1& dy) const noexcept {
      dy(0) = t > 0.5 ? std::nan("") : -y(0);
    }
    void jacobian(double, const V1&, M1& J) const noexcept { J(0, 0) = -1.0; }
  };
  Rodas4<Nan, V1> s(Nan{}, 0.0, V1(1.0), V1::Constant(1e-8), with_tol(1e-8));
  V1 y = V1::Zero();
  const Dop853Status st = s.advance(1.0, 1.0, y);
  CAPTURE(std::string(frictionctl::to_string(st)));
  CHECK(st == Dop853Status::non_finite);
  CHECK(s.t() <= 0.5);

  // a Jacobian that is not finite does not depend on the step: the step ends at once
  struct BadJacobian {
    void operator()(double, const V1& y, V1& dy) const noexcept { dy(0) = -y(0); }
    void jacobian(double, const V1&, M1& J) const noexcept { J(0, 0) = std::nan(""); }
  };
  Rodas4<BadJacobian, V1> bj(BadJacobian{}, 0.0, V1(1.0), V1::Constant(1e-8), with_tol(1e-8));
  CHECK(bj.step(1.0) == Dop853Status::non_finite);
  CHECK(bj.stats().decompositions == 0);

  struct Blowup {
    void operator()(double, const V1& y, V1& dy) const noexcept { dy(0) = y(0) * y(0); }
    void jacobian(double, const V1& y, M1& J) const noexcept { J(0, 0) = 2.0 * y(0); }
  };
  Rodas4<Blowup, V1> b(Blowup{}, 0.0, V1(1.0), V1::Constant(1e-10), with_tol(1e-10));
  const Dop853Status sb = b.advance(2.0, 2.0, y);
  CHECK(sb != Dop853Status::ok);
  CHECK(std::abs(b.t() - 1.0) < 1e-3);
}

TEST_CASE("rodas4: too much work is a status") {
  auto o = with_tol(1e-10);
  o.max_steps = 10;
  Rodas4<Oscillator, V2> s(Oscillator{}, 0.0, V2(1.0, 0.0), V2::Constant(1e-10), o);
  V2 x;
  CHECK(s.advance(100.0, 100.0, x) == Dop853Status::too_much_work);
}

TEST_CASE("rodas4: noexcept follows the system, and its exception propagates") {
  static_assert(noexcept(std::declval<Rodas4<Oscillator, V2>&>().step(1.0)), "a noexcept system gives a noexcept step");
  struct Boom : std::runtime_error {
    using std::runtime_error::runtime_error;
  };
  struct Throwing {
    int* calls;
    void operator()(double, const V2& x, V2& dx) const {
      if (++*calls > 30) throw Boom("from the right-hand side");
      dx << x(1), -x(0);
    }
    void jacobian(double, const V2&, M2& J) const noexcept { J << 0.0, 1.0, -1.0, 0.0; }
  };
  using G = Rodas4<Throwing, V2>;
  static_assert(!noexcept(std::declval<G&>().step(1.0)), "a throwing right-hand side gives a throwing step");
  int calls = 0;
  G s(Throwing{&calls}, 0.0, V2(1.0, 0.0), V2::Constant(1e-8), with_tol(1e-8));
  V2 x;
  CHECK_THROWS_AS(s.advance(100.0, 100.0, x), Boom);
}

TEST_CASE("rodas4: a runtime-sized state with a fixed capacity, and float") {
  using VC = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 8, 1>;
  using MC = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 8, 8>;
  struct Osc {
    void operator()(double, const VC& x, VC& dx) const noexcept {
      dx.resize(2);
      dx << x(1), -x(0);
    }
    void jacobian(double, const VC&, MC& J) const noexcept {
      J.resize(2, 2);
      J << 0.0, 1.0, -1.0, 0.0;
    }
  };
  VC x0(2), atol(2), x(2);
  x0 << 1.0, 0.0;
  atol.setConstant(1e-9);
  Rodas4<Osc, VC> s(Osc{}, 0.0, x0, atol, with_tol(1e-9));
  REQUIRE(s.advance(3.0, 3.0, x) == Dop853Status::ok);
  CHECK(std::hypot(x(0) - std::cos(3.0), x(1) + std::sin(3.0)) < 1e-7);

  using F2 = frictionctl::Vec<float, 2>;
  using FM = Eigen::Matrix<float, 2, 2>;
  struct OscF {
    void operator()(float, const F2& y, F2& dy) const noexcept { dy << y(1), -y(0); }
    void jacobian(float, const F2&, FM& J) const noexcept { J << 0.0f, 1.0f, -1.0f, 0.0f; }
  };
  Rodas4Options<float> of;
  of.rtol = 1e-5f;
  Rodas4<OscF, F2> sf(OscF{}, 0.0f, F2(1.0f, 0.0f), F2::Constant(1e-5f), of);
  F2 xf = F2::Zero();
  REQUIRE(sf.advance(2.0f, 2.0f, xf) == Dop853Status::ok);
  CHECK(std::hypot(xf(0) - std::cos(2.0f), xf(1) + std::sin(2.0f)) < 1e-3f);

  // float on a problem forced in t (df/dt by a difference in float), at several output times
  using F1 = frictionctl::Vec<float, 1>;
  using FM1 = Eigen::Matrix<float, 1, 1>;
  struct ForcedF {
    void operator()(float t, const F1& y, F1& dy) const noexcept { dy(0) = -y(0) + std::sin(5.0f * t); }
    void jacobian(float, const F1&, FM1& J) const noexcept { J(0, 0) = -1.0f; }
  };
  Rodas4Options<float> o1;
  o1.rtol = 1e-4f;
  Rodas4<ForcedF, F1> s1(ForcedF{}, 0.0f, F1(1.0f), F1::Constant(1e-5f), o1);
  F1 y1 = F1::Zero();
  double err = 0.0;
  for (int k = 1; k <= 20; ++k) {
    const float t = 0.25f * static_cast<float>(k);
    REQUIRE(s1.advance(t, 5.0f, y1) == Dop853Status::ok);
    err = std::max(err, std::abs(static_cast<double>(y1(0)) - Forced::exact(static_cast<double>(t))));
  }
  CHECK(err < 5e-5);  // 1.5e-5 measured at rtol 1e-4
}
