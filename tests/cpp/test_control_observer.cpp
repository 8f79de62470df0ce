// The reduced-order observer (16) against the exact first-order lag (15) it must realise.
#include <cmath>

#include <doctest/doctest.h>

#include <initializer_list>

#include "frictionctl/control/uncertainty_observer.hpp"
#include "frictionctl/core/types.hpp"
#include "frictionctl/integrate/rk4.hpp"

namespace fc = frictionctl;

namespace {

// Scalar plant y' = eta(t) + g_true u(t) with eta(t) = A sin(w t) + B and a known input u(t).
struct Case {
  double A = 2.0, w = 3.0, B = 1.0, g_true = 2.0;
  double eta(double t) const { return A * std::sin(w * t) + B; }
  double u(double t) const { return std::cos(0.7 * t) + 0.5; }
};

// Solution of x' = lambda (A sin(w t) + B - x), x(0) = 0: the estimate eq. (15) promises.
double lagged(const Case& c, double lambda, double t) {
  const double d = lambda * lambda + c.w * c.w;
  const double xp = c.A * lambda * (lambda * std::sin(c.w * t) - c.w * std::cos(c.w * t)) / d;
  const double C = c.A * lambda * c.w / d - c.B;
  return xp + c.B + C * std::exp(-lambda * t);
}

// Integrates (y, w) from y(0) = 0.3 with the observer started at eta_hat = 0; calls f(t, eta_hat).
template <typename F>
void simulate(const Case& c, const fc::UncertaintyObserver<double>& obs, double t_end, F&& f) {
  fc::Vec<double, 2> z(0.3, obs.state_for(0.0, 0.3));
  auto rhs = [&](double t, const fc::Vec<double, 2>& s, fc::Vec<double, 2>& dz) {
    dz(0) = c.eta(t) + c.g_true * c.u(t);
    dz(1) = obs.dw(s(1), s(0), c.u(t));
  };
  const double h = 1e-3;
  const int n = static_cast<int>(t_end / h);
  for (int k = 0; k <= n; ++k) {
    f(k * h, obs.estimate(z(1), z(0)));
    fc::rk4_step(rhs, k * h, z, h);
  }
}

}  // namespace

TEST_CASE("control: observer estimate follows eta(t) through the first-order lag 1/lambda") {
  const Case c;
  for (double lambda : {0.5, 2.0, 10.0}) {
    const fc::UncertaintyObserver<double> obs{lambda, c.g_true};
    double worst = 0.0;
    simulate(c, obs, 10.0, [&](double t, double eta_hat) {
      worst = std::fmax(worst, std::abs(eta_hat - lagged(c, lambda, t)));
    });
    CAPTURE(lambda);
    CHECK(worst < 1e-8);
  }
}

TEST_CASE("control: a larger lambda shrinks the observer's steady tracking error as the lag predicts") {
  const Case c;
  double previous = 1e9;
  for (double lambda : {1.0, 4.0, 16.0, 64.0}) {
    const fc::UncertaintyObserver<double> obs{lambda, c.g_true};
    double worst = 0.0;
    simulate(c, obs, 20.0, [&](double t, double eta_hat) {
      if (t > 10.0) worst = std::fmax(worst, std::abs(eta_hat - c.eta(t)));
    });
    // |1 - lambda/(lambda + i w)| A = A w / sqrt(lambda^2 + w^2): the lag's error amplitude.
    const double predicted = c.A * c.w / std::sqrt(lambda * lambda + c.w * c.w);
    CAPTURE(lambda);
    CHECK(worst == doctest::Approx(predicted).epsilon(1e-3));
    CHECK(worst < previous);
    previous = worst;
  }
}

TEST_CASE("control: with a wrong nominal g the observer estimates the lumped uncertainty f + (g_true - g) u") {
  const Case c;
  const double lambda = 50.0, g_nominal = 1.0;
  const fc::UncertaintyObserver<double> obs{lambda, g_nominal};
  double worst = 0.0;
  simulate(c, obs, 8.0, [&](double t, double eta_hat) {
    if (t > 2.0) {
      const double lumped = c.eta(t) + (c.g_true - g_nominal) * c.u(t);
      worst = std::fmax(worst, std::abs(eta_hat - lumped));
    }
  });
  // lag error of the sine part only (the u part varies slowly): A w / lambda plus a little
  CHECK(worst < 0.15);
  CHECK(worst > 0.05);  // the lag is real: the estimate is not the instantaneous value
}
