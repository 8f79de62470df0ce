// IHOSMC loops and cascades closing the loop on chained plants with known nonlinearities.
#include <cmath>
#include <vector>

#include <doctest/doctest.h>

#include "frictionctl/control/cascade.hpp"
#include "test_control_plants.hpp"

namespace fc = frictionctl;
using namespace ctltest;

TEST_CASE("control: single IHOSMC loop tracks a velocity sine despite unknown Coulomb friction, observer helps") {
  const Reference vr{0.5, 1.0};
  fc::CascadeParams<double, 1> p;
  p.delta1(0) = 10.0;
  p.delta2(0) = 1.0;
  const Run with = run_continuous(fc::Ihosmc<double>(p), CoulombVelocity{}, fc::Vec<double, 1>(0.2), vr, 30.0,
                                  1e-4, 10.0);
  p.observer = false;
  const Run without = run_continuous(fc::Ihosmc<double>(p), CoulombVelocity{}, fc::Vec<double, 1>(0.2), vr,
                                     30.0, 1e-4, 10.0);
  // stated bound: after 10 s, |e| < 0.06 (12 % of the amplitude) and RMS < 0.02 with the observer
  CHECK(with.max_err < 0.06);
  CHECK(with.rms_err < 0.02);
  // without it the RMS error is more than twice the observer's bound
  CHECK(without.rms_err > 0.03);
  CHECK(without.rms_err > 2.0 * with.rms_err);
}

TEST_CASE("control: two-loop cascade on a double integrator with unknown Coulomb friction, observer helps") {
  const Reference ref;  // 0.3 sin(0.5 t), the chapter's reference for (18)
  fc::CascadeParams<double, 2> p;  // the chapter's gains
  const fc::Vec<double, 2> x0(0.2, 0.0);
  const Run early = run_continuous(fc::Cascade2<double>(p), CoulombMass{}, x0, ref, 5.0, 1e-4, 0.0);
  const Run with = run_continuous(fc::Cascade2<double>(p), CoulombMass{}, x0, ref, 40.0, 1e-4, 10.0);
  p.observer = false;
  const Run without = run_continuous(fc::Cascade2<double>(p), CoulombMass{}, x0, ref, 40.0, 1e-4, 10.0);
  CHECK(early.max_err >= 0.2);  // the error starts large...
  // ...and stays within the stated bound 0.003 (1 % of the amplitude) from t = 10 on
  CHECK(with.max_err < 0.003);
  CHECK(without.max_err > 0.003);
  CHECK(without.rms_err > 1.4 * with.rms_err);
}

TEST_CASE("control: two-loop cascade tracks a sine on a nonlinear chain with wrong nominal gains") {
  const Run r = run_continuous(fc::Cascade2<double>(), Chain2{}, fc::Vec<double, 2>(0.2, 0.0), Reference{}, 40.0,
                               1e-4, 15.0);
  REQUIRE(r.finite);
  CHECK(r.max_err < 0.005);
}

TEST_CASE("control: three-loop cascade tracks a sine on an order-3 nonlinear chain") {
  const Run r = run_continuous(fc::Cascade3<double>(), Chain3{}, fc::Vec<double, 3>(0.2, 0.0, 0.0), Reference{},
                               40.0, 1e-4, 15.0);
  REQUIRE(r.finite);
  CHECK(r.max_err < 0.003);
  // the inner loops' references are the outer loops' outputs: the whole chain is in use
  fc::CascadeParams<double, 3> p;
  p.delta1 << 25.0, 10.0, 8.0;  // third loop slower than the first: the chain loses stability
  p.delta2 << 2.3, 1.0, 0.8;
  const Run slow = run_continuous(fc::Cascade3<double>(p), Chain3{}, fc::Vec<double, 3>(0.2, 0.0, 0.0),
                                  Reference{}, 40.0, 1e-4, 15.0);
  CHECK((!slow.finite || slow.max_err > 0.1));
}

TEST_CASE("control: sampled form converges to the continuous form as dt -> 0 (first order)") {
  Chain2 plant;
  plant.smooth = true;
  const fc::Vec<double, 2> x0(0.2, 0.0);
  const double h = 1e-4, grid = 8e-3;
  std::vector<double> truth;
  run_continuous(fc::Cascade2<double>(), plant, x0, Reference{}, 5.0, h, 0.0,
                 [&](double t, const auto& z, const auto&) {
                   if (std::lround(t / h) % std::lround(grid / h) == 0) truth.push_back(z(0));
                 });
  std::vector<double> errs;
  for (double dt : {8e-3, 4e-3, 2e-3, 1e-3}) {
    fc::Cascade2<double> c;
    double err = 0.0;
    const long per = std::lround(grid / dt);
    long k = 0;
    run_sampled(c, plant, x0, Reference{}, 5.0, dt, static_cast<int>(std::lround(dt / h)), 0.0,
                [&](double, const auto& x, double) {
                  if (k % per == 0) err = std::fmax(err, std::abs(x(0) - truth[static_cast<std::size_t>(k / per)]));
                  ++k;
                });
    errs.push_back(err);
  }
  for (std::size_t i = 1; i < errs.size(); ++i) {
    CAPTURE(i);
    CHECK(errs[i] < 0.6 * errs[i - 1]);  // halving dt roughly halves the gap
    CHECK(errs[i] > 0.4 * errs[i - 1]);
  }
  CHECK(errs.back() < 2e-3);
}

TEST_CASE("control: anti-windup lets the saturated cascade recover from a large initial error") {
  fc::CascadeParams<double, 2> p;
  p.u_min = -1.0;
  p.u_max = 1.0;
  const fc::Vec<double, 2> x0(3.0, 0.0);
  const Run aw = run_continuous(fc::Cascade2<double>(p), CoulombMass{}, x0, Reference{}, 15.0, 1e-4, 10.0);
  p.anti_windup = false;
  const Run wound = run_continuous(fc::Cascade2<double>(p), CoulombMass{}, x0, Reference{}, 15.0, 1e-4, 10.0);
  CHECK(aw.max_err < 0.005);
  CHECK(wound.max_err > 0.05);
}

TEST_CASE("control: saturation bounds the applied input and the observer sees the applied one") {
  fc::CascadeParams<double, 2> p;
  p.u_min = -0.8;
  p.u_max = 1.2;
  const fc::Cascade2<double> c(p);
  fc::Cascade2<double>::CState xc = c.initial_state({3.0, 0.0}, 0.0), dxc;
  const auto out = c.evaluate(0.0, xc, {3.0, 0.0}, 0.0, 0.0, dxc);
  CHECK(out.u_unsat < -0.8);
  CHECK(out.u == -0.8);
  CHECK(out.saturated);
  // eq. (16) fed with the saturated u: w' = -g u - eta_hat with eta_hat = 0 at start
  CHECK(dxc(3) == doctest::Approx(0.8));
  // both integrals would push u further down: frozen
  CHECK(dxc(0) == 0.0);
  CHECK(dxc(1) == 0.0);
}

TEST_CASE("control: float and double cascades agree in the sampled form") {
  fc::Cascade3<double> cd;
  fc::Cascade3<float> cf;
  cd.reset({0.2, 0.0, 0.0}, 0.0);
  cf.reset({0.2f, 0.0f, 0.0f}, 0.0f);
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double t = 1e-3 * k;
    const fc::Vec<double, 3> y(0.2 * std::cos(t), -0.2 * std::sin(t), 0.1 * std::sin(3.0 * t));
    const double ud = cd.step(y, 0.3 * std::sin(t), 0.3 * std::cos(t), 1e-3);
    const float uf = cf.step(y.cast<float>(), 0.3f * std::sin(static_cast<float>(t)),
                             0.3f * std::cos(static_cast<float>(t)), 1e-3f);
    worst = std::fmax(worst, std::abs(static_cast<double>(uf) - ud) / (1.0 + std::abs(ud)));
  }
  CHECK(worst < 1e-3);
}

TEST_CASE("control: evaluate implements eq. (17) with the inverse of g and eq. (16) at a hand-computed point") {
  fc::CascadeParams<double, 2> p;
  p.g << 2.0, 4.0;
  p.lambda << 3.0, 7.0;
  p.ff << 1.0, 0.0;
  const fc::Cascade2<double> c(p);
  const fc::Vec<double, 2> y(0.5, -0.2);
  fc::Cascade2<double>::CState xc, dxc;
  xc << 0.1, -0.3, 0.2, 0.4;  // sigma_0, sigma_1, w_0, w_1
  const double r = 0.25, dr = 0.6;
  const auto out = c.evaluate(0.0, xc, y, r, dr, dxc);
  const double e0 = 0.25, eta0 = 3.0 * (0.2 + 0.5);
  const double r1 = -(1.0 / 2.0) * (eta0 - dr + 25.0 * e0 + 2.3 * 0.1);
  const double e1 = -0.2 - r1, eta1 = 7.0 * (0.4 - 0.2);
  const double u = -(1.0 / 4.0) * (eta1 + 10.0 * e1 + 1.0 * -0.3);
  CHECK(out.ref(1) == doctest::Approx(r1).epsilon(1e-14));
  CHECK(out.u == doctest::Approx(u).epsilon(1e-14));
  CHECK(dxc(0) == doctest::Approx(std::sqrt(e0)).epsilon(1e-14));
  CHECK(dxc(1) == doctest::Approx(std::copysign(std::sqrt(std::abs(e1)), e1)).epsilon(1e-14));
  CHECK(dxc(2) == doctest::Approx(-2.0 * y(1) - eta0).epsilon(1e-14));  // virtual loop: applied input is y_1
  CHECK(dxc(3) == doctest::Approx(-4.0 * u - eta1).epsilon(1e-14));     // last loop: the actuator input
}

TEST_CASE("control: inner-loop feed-forward from the derivative-free estimate improves tracking") {
  fc::CascadeParams<double, 2> p2;
  const Run off2 = run_continuous(fc::Cascade2<double>(p2), Chain2{}, fc::Vec<double, 2>(0.2, 0.0), Reference{},
                                  40.0, 1e-4, 15.0);
  p2.ff(1) = 1.0;
  const Run on2 = run_continuous(fc::Cascade2<double>(p2), Chain2{}, fc::Vec<double, 2>(0.2, 0.0), Reference{},
                                 40.0, 1e-4, 15.0);
  fc::CascadeParams<double, 3> p3;
  const Run off3 = run_continuous(fc::Cascade3<double>(p3), Chain3{}, fc::Vec<double, 3>(0.2, 0.0, 0.0),
                                  Reference{}, 40.0, 1e-4, 15.0);
  p3.ff << 1.0, 1.0, 1.0;
  const Run on3 = run_continuous(fc::Cascade3<double>(p3), Chain3{}, fc::Vec<double, 3>(0.2, 0.0, 0.0),
                                 Reference{}, 40.0, 1e-4, 15.0);
  CHECK(on2.rms_err < 0.8 * off2.rms_err);
  CHECK(on3.rms_err < 0.85 * off3.rms_err);
}

TEST_CASE("control: limit modes fix the side of the limits: free runs every integral, at_min scales the winding ones") {
  fc::CascadeParams<double, 2> p;
  p.u_min = -1.0;
  p.u_max = 1.0;
  const fc::Cascade<double, 2> c(p);
  using CS = fc::Cascade<double, 2>::CState;
  const CS xc = CS::Zero();
  const fc::Vec<double, 2> y(5.0, 0.0), known = fc::Vec<double, 2>::Zero();
  CS d_auto, d_default, d_free, d_sat, d_slide;
  const auto o_auto = c.evaluate(0.0, xc, y, 0.0, 0.0, d_auto, known, fc::LimitMode<double>{});
  const auto o_default = c.evaluate(0.0, xc, y, 0.0, 0.0, d_default);
  REQUIRE(o_auto.u_unsat < -1.0);  // far below the lower limit, both integrals winding it further
  CHECK(o_auto.u == -1.0);
  CHECK(o_auto.u == o_default.u);
  CHECK((d_auto.array() == d_default.array()).all());
  CHECK(d_auto(0) == 0.0);
  CHECK(d_auto(1) == 0.0);

  const auto o_free = c.evaluate(0.0, xc, y, 0.0, 0.0, d_free, known, {fc::LimitSide::free, 1.0});
  CHECK(o_free.u == -1.0);  // clamped as usual; only the integrals run
  CHECK(!o_free.saturated);
  CHECK(d_free(0) == doctest::Approx(std::sqrt(5.0)));
  CHECK(d_free(1) > 0.0);

  const auto o_sat = c.evaluate(0.0, xc, y, 0.0, 0.0, d_sat, known, {fc::LimitSide::at_min, 0.0});
  CHECK(o_sat.u == -1.0);
  CHECK((d_sat.array() == d_auto.array()).all());

  // sliding: the winding integrals at a fraction of their rate, the observers as in either field
  const auto o_slide = c.evaluate(0.0, xc, y, 0.0, 0.0, d_slide, known, {fc::LimitSide::at_min, 0.25});
  CHECK(o_slide.u == -1.0);
  CHECK(d_slide(0) == doctest::Approx(0.25 * d_free(0)));
  CHECK(d_slide(1) == doctest::Approx(0.25 * d_free(1)));
  CHECK(d_slide(2) == d_sat(2));
  CHECK(d_slide(3) == d_sat(3));
  // an integral that would unwind the command runs at its full rate at the limit
  CS d_up;
  const fc::Vec<double, 2> y_up(-5.0, 0.0);
  const auto o_up = c.evaluate(0.0, xc, y_up, 0.0, 0.0, d_up, known, {fc::LimitSide::at_min, 0.0});
  CHECK(o_up.u == -1.0);
  CHECK(d_up(0) == doctest::Approx(-std::sqrt(5.0)));
}
