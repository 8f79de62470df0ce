#include <cmath>

#include <doctest/doctest.h>

#include "frictionctl/core/signals.hpp"
#include "frictionctl/sim/metrics.hpp"

using frictionctl::MetricsAccumulator;

TEST_CASE("sim.metrics: closed forms for e = sin t, u = cos t over [0, 2 pi]") {
  const double pi = std::acos(-1.0);
  MetricsAccumulator<double> acc(0.0, 2 * pi);
  const int n = 20000;
  for (int k = 0; k <= n; ++k) {
    const double t = 2 * pi * k / n;
    acc.add(t, std::sin(t), std::cos(t), std::cos(t) > 0.5);
  }
  const auto m = acc.result();
  CHECK(m.iae == doctest::Approx(4.0).epsilon(1e-6));           // int |sin| = 4
  CHECK(m.ise == doctest::Approx(pi).epsilon(1e-6));            // int sin^2 = pi
  CHECK(m.itae == doctest::Approx(4 * pi).epsilon(1e-6));       // int t |sin t| = 4 pi over [0, 2pi]
  CHECK(m.rms == doctest::Approx(std::sqrt(0.5)).epsilon(1e-6));
  CHECK(m.max_abs_error == doctest::Approx(1.0).epsilon(1e-6));
  CHECK(m.chattering == doctest::Approx(4.0 / (2 * pi)).epsilon(1e-6));  // TV of cos = 4
  CHECK(m.control_energy == doctest::Approx(pi).epsilon(1e-6));
  CHECK(m.saturated_fraction == doctest::Approx(1.0 / 3.0).epsilon(1e-3));  // cos t > 1/2 on a third
  CHECK(m.samples == n + 1);
}

TEST_CASE("sim.metrics: samples outside the window are ignored") {
  MetricsAccumulator<double> acc(1.0, 2.0);
  for (int k = 0; k <= 300; ++k) acc.add(0.01 * k, 1.0, 0.0, false);
  const auto m = acc.result();
  CHECK(m.t_begin == doctest::Approx(1.0));
  CHECK(m.t_end == doctest::Approx(2.0));
  CHECK(m.iae == doctest::Approx(1.0));
}

TEST_CASE("sim.metrics: ITAE weights time from the first covered sample, so the default window is finite") {
  // e = 1 on [2, 4]: ITAE = int_2^4 (t - 2) dt = 2, whatever the window's requested start.
  MetricsAccumulator<double> open;            // (-inf, inf)
  MetricsAccumulator<double> early(-5.0, 10.0);
  for (int k = 0; k <= 200; ++k) {
    open.add(2.0 + 0.01 * k, 1.0, 0.0, false);
    early.add(2.0 + 0.01 * k, 1.0, 0.0, false);
  }
  CHECK(std::isfinite(open.result().itae));
  CHECK(open.result().itae == doctest::Approx(2.0));
  CHECK(early.result().itae == doctest::Approx(2.0));
}

TEST_CASE("core.signals: value and derivative of the chapter's signals") {
  using Sig = frictionctl::Signal<double, 2>;
  Sig::Params p;
  // eq. (24): 5.6 sin(0.4 pi t) sin(0.02 pi t)
  const double pi = std::acos(-1.0);
  p.amplitude << 5.6, 0.0;
  p.omega << 0.4 * pi, 0.0;
  p.envelope_omega = 0.02 * pi;
  const Sig s(p);
  for (double t : {0.3, 7.0, 33.3}) {
    double v, dv;
    s.eval(t, v, dv);
    CHECK(v == doctest::Approx(5.6 * std::sin(0.4 * pi * t) * std::sin(0.02 * pi * t)));
    const double h = 1e-6;
    CHECK(dv == doctest::Approx((s.value(t + h) - s.value(t - h)) / (2 * h)).epsilon(1e-6));
  }
  // 0.5 sin(2t) + 0.5 cos(5t) with a 20 % amplitude change at t = 75
  Sig::Params q;
  q.amplitude << 0.5, 0.5;
  q.omega << 2.0, 5.0;
  q.phase << 0.0, pi / 2;
  q.t_step = 75.0;
  q.step_fraction = 0.2;
  const Sig d(q);
  CHECK(d.value(1.0) == doctest::Approx(0.5 * std::sin(2.0) + 0.5 * std::cos(5.0)));
  CHECK(d.value(80.0) == doctest::Approx(1.2 * (0.5 * std::sin(160.0) + 0.5 * std::cos(400.0))));
  CHECK(d.validate().ok());
  q.step_fraction = -1.0;
  CHECK(std::string(Sig(q).validate().field) == "step_fraction");
}
