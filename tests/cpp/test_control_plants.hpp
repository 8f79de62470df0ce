// Small plants in the chained form (7) and closed-loop drivers for the control tests. The real
// plants live in plants/ (another layer); these have known f_i so that the tests know the truth.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <initializer_list>
#include <type_traits>

#include "frictionctl/core/math.hpp"
#include "frictionctl/core/types.hpp"
#include "frictionctl/integrate/rk4.hpp"

namespace ctltest {

namespace fc = frictionctl;

/// x0' = x1, x1' = (-Fc sign(x1) + u) / m: a mass with Coulomb friction the controller does not know.
struct CoulombMass {
  static constexpr int n = 2;
  double Fc = 0.5, m = 1.0;
  double d_amp = 0.0;  ///< extra disturbance d_amp sin(1.25 t) on the force
  void rhs(double t, const fc::Vec<double, 2>& x, double u, fc::Vec<double, 2>& dx) const {
    dx(0) = x(1);
    dx(1) = (-Fc * fc::sign(x(1)) + d_amp * std::sin(1.25 * t) + u) / m;
  }
};

/// Velocity loop alone: v' = (-Fc sign(v) + u) / m.
struct CoulombVelocity {
  static constexpr int n = 1;
  double Fc = 0.5, m = 1.0;
  void rhs(double, const fc::Vec<double, 1>& x, double u, fc::Vec<double, 1>& dx) const {
    dx(0) = (-Fc * fc::sign(x(0)) + u) / m;
  }
};

/// Order-2 chain with known nonlinear f_i and input gains away from the nominal 1:
/// x0' = 0.4 sin(x0) + 1.2 x1,  x1' = -0.3 x0^2 - 0.5 sign(x1) - 0.2 x1 + 0.8 u.
struct Chain2 {
  static constexpr int n = 2;
  bool smooth = false;  ///< replace sign(x1) by tanh(x1 / 0.05) (for convergence studies)
  void rhs(double, const fc::Vec<double, 2>& x, double u, fc::Vec<double, 2>& dx) const {
    const double s = smooth ? std::tanh(x(1) / 0.05) : fc::sign(x(1));
    dx(0) = 0.4 * std::sin(x(0)) + 1.2 * x(1);
    dx(1) = -0.3 * x(0) * x(0) - 0.5 * s - 0.2 * x(1) + 0.8 * u;
  }
};

/// Order-3 chain (a motor-like actuator state x2):
/// x0' = x1 + 0.2 sin(x1),  x1' = -0.5 sign(x1) - 0.3 x0 + 1.5 x2,  x2' = -2 x2 + 0.3 cos(x0) + 2 u.
struct Chain3 {
  static constexpr int n = 3;
  void rhs(double, const fc::Vec<double, 3>& x, double u, fc::Vec<double, 3>& dx) const {
    dx(0) = x(1) + 0.2 * std::sin(x(1));
    dx(1) = -0.5 * fc::sign(x(1)) - 0.3 * x(0) + 1.5 * x(2);
    dx(2) = -2.0 * x(2) + 0.3 * std::cos(x(0)) + 2.0 * u;
  }
};

/// Scalar reference and its derivative.
struct Reference {
  double amp = 0.3, w = 0.5;
  double r(double t) const { return amp * std::sin(w * t); }
  double dr(double t) const { return amp * w * std::cos(w * t); }
};

/// What a closed-loop run reports.
struct Run {
  double max_err = 0.0;     ///< max |y0 - r| over [t_from, t_end]
  double rms_err = 0.0;     ///< RMS of y0 - r over the same window
  double variation = 0.0;   ///< total variation of u per unit time over the window (chattering)
  double u_end = 0.0;
  bool finite = true;
};

/// Continuous form: plant and controller states integrated together by RK4 with step h.
/// `observe(t, z, out)` is called after every step when given.
template <typename C, typename P, typename Obs = std::nullptr_t>
Run run_continuous(const C& c, const P& plant, fc::Vec<double, P::n> x0, const Reference& ref, double t_end,
                   double h, double t_from, Obs observe = nullptr) {
  static_assert(C::ny <= P::n, "the controller measures the first ny plant states");
  constexpr int n = P::n, nc = C::nc;
  using Z = fc::Vec<double, n + nc>;
  auto measure = [](const Z& z) { return typename C::Measurement(z.template head<C::ny>()); };
  Z z;
  z.template head<n>() = x0;
  z.template tail<nc>() = c.initial_state(measure(z), ref.r(0.0));
  auto f = [&](double t, const Z& zz, Z& dz) {
    typename C::CState xc = zz.template tail<nc>(), dxc;
    const auto out = c.evaluate(t, xc, measure(zz), ref.r(t), ref.dr(t), dxc);
    fc::Vec<double, n> x = zz.template head<n>(), dx;
    plant.rhs(t, x, out.u, dx);
    dz.template head<n>() = dx;
    dz.template tail<nc>() = dxc;
  };
  Run res;
  const int steps = static_cast<int>(std::lround(t_end / h));
  double u_prev = 0.0, sq = 0.0;
  int count = 0;
  for (int k = 0; k <= steps; ++k) {
    const double t = k * h;
    typename C::CState xc = z.template tail<nc>(), dxc;
    const auto out = c.evaluate(t, xc, measure(z), ref.r(t), ref.dr(t), dxc);
    if (t >= t_from) {
      const double e = z(0) - ref.r(t);
      res.max_err = std::max(res.max_err, std::abs(e));
      sq += e * e;
      ++count;
      if (count > 1) res.variation += std::abs(out.u - u_prev);
    }
    u_prev = out.u;
    if constexpr (!std::is_same_v<Obs, std::nullptr_t>) observe(t, z, out);
    if (k < steps) fc::rk4_step(f, t, z, h);
    if (!std::isfinite(z(0))) {
      res.finite = false;
      return res;
    }
  }
  res.rms_err = std::sqrt(sq / std::max(count, 1));
  res.variation /= (t_end - t_from);
  res.u_end = u_prev;
  return res;
}

/// Sampled form: the controller steps every dt (zero-order hold); the plant is integrated by RK4
/// with `sub` substeps per sample. Calls observe(t, x) at every sample when given.
template <typename C, typename P, typename Obs = std::nullptr_t>
Run run_sampled(C& c, const P& plant, fc::Vec<double, P::n> x, const Reference& ref, double t_end, double dt,
                int sub, double t_from, Obs observe = nullptr) {
  constexpr int n = P::n;
  using X = fc::Vec<double, n>;
  c.reset(typename C::Measurement(x.template head<C::ny>()), ref.r(0.0));
  Run res;
  const int steps = static_cast<int>(std::lround(t_end / dt));
  double u_prev = 0.0, sq = 0.0;
  int count = 0;
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    const double u = c.step(typename C::Measurement(x.template head<C::ny>()), ref.r(t), ref.dr(t), dt);
    if (t >= t_from) {
      const double e = x(0) - ref.r(t);
      res.max_err = std::max(res.max_err, std::abs(e));
      sq += e * e;
      ++count;
      if (count > 1) res.variation += std::abs(u - u_prev);
    }
    if constexpr (!std::is_same_v<Obs, std::nullptr_t>) observe(t, x, u);
    u_prev = u;
    auto f = [&](double tt, const X& xx, X& dx) { plant.rhs(tt, xx, u, dx); };
    fc::rk4_integrate(f, t, t + dt, x, sub);
    if (!std::isfinite(x(0))) {
      res.finite = false;
      return res;
    }
  }
  res.rms_err = std::sqrt(sq / std::max(count, 1));
  res.variation /= (t_end - t_from);
  res.u_end = u_prev;
  return res;
}

}  // namespace ctltest
