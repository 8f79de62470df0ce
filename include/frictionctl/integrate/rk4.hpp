// Classical fixed-step Runge-Kutta of order 4: header-only, allocation-free, exception-free.
#pragma once

#include <utility>

namespace frictionctl {

namespace detail {
/// True when the right-hand side f(t, x, dx) is declared not to throw. The RK4 functions are
/// noexcept exactly then: the embedded core stays no-throw, while a right-hand side that may
/// throw (a Python callback, a user functor) propagates its exception instead of terminating.
template <typename F, typename Scalar, typename State>
inline constexpr bool rhs_nothrow_v =
    noexcept(std::declval<F&>()(std::declval<Scalar>(), std::declval<const State&>(), std::declval<State&>()));
}  // namespace detail

/// One RK4 step of size h from (t, x) in place. `f(t, x, dx)` writes dx = x'(t); State is a
/// fixed-size Eigen vector (or anything with +, scalar * and assignment that does not allocate).
/// If f throws, x is left unchanged.
template <typename Scalar, typename State, typename F>
void rk4_step(F&& f, Scalar t, State& x, Scalar h) noexcept(detail::rhs_nothrow_v<F, Scalar, State>) {
  State k1, k2, k3, k4, tmp;
  f(t, x, k1);
  tmp = x + (h / Scalar(2)) * k1;
  f(t + h / Scalar(2), tmp, k2);
  tmp = x + (h / Scalar(2)) * k2;
  f(t + h / Scalar(2), tmp, k3);
  tmp = x + h * k3;
  f(t + h, tmp, k4);
  x += (h / Scalar(6)) * (k1 + Scalar(2) * k2 + Scalar(2) * k3 + k4);
}

/// Integrates from t0 to t1 with n equal RK4 steps; x holds x(t1) on return.
template <typename Scalar, typename State, typename F>
void rk4_integrate(F&& f, Scalar t0, Scalar t1, State& x, int n) noexcept(detail::rhs_nothrow_v<F, Scalar, State>) {
  const Scalar h = (t1 - t0) / static_cast<Scalar>(n);
  for (int i = 0; i < n; ++i) rk4_step(f, t0 + static_cast<Scalar>(i) * h, x, h);
}

}  // namespace frictionctl
