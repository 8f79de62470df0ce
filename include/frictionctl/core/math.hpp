// Small nonlinearities used throughout sliding-mode control and friction laws.
#pragma once

#include <cmath>
#include <limits>

namespace frictionctl {

/// sign(x) with sign(0) = 0, as the chapter's friction laws and the twisting controller use it.
template <typename Scalar>
constexpr Scalar sign(Scalar x) noexcept {
  return x > Scalar(0) ? Scalar(1) : (x < Scalar(0) ? Scalar(-1) : Scalar(0));
}

/// sig(x, a) = |x|^a sign(x): the signed power of eq. (12)'s integrand with a = 1/p.
template <typename Scalar>
Scalar sig(Scalar x, Scalar a) noexcept {
  using std::abs;
  using std::pow;
  return x == Scalar(0) ? Scalar(0) : sign(x) * pow(abs(x), a);
}

/// exp(-a) for a >= 0, the same value as std::exp, without its slow path where the result
/// underflows: beyond (digits - min_exponent + 2) ln 2 (745.8 for double, 104.7 for float) exp(-a)
/// is below half the smallest subnormal and rounds to 0. A Stribeck curve exp(-(v/vs)^2) lands
/// there at every sliding speed above 27.3 vs, i.e. on most right-hand sides of a run.
template <typename Scalar>
Scalar exp_neg(Scalar a) noexcept {
  using std::exp;
  constexpr Scalar beyond = static_cast<Scalar>(
      (std::numeric_limits<Scalar>::digits - std::numeric_limits<Scalar>::min_exponent + 2) * 0.6931471805599453);
  return a > beyond ? Scalar(0) : exp(-a);
}

/// Clamps x into [lo, hi]; requires lo <= hi.
template <typename Scalar>
constexpr Scalar clamp(Scalar x, Scalar lo, Scalar hi) noexcept {
  return x < lo ? lo : (x > hi ? hi : x);
}

/// Symmetric saturation into [-limit, limit].
template <typename Scalar>
constexpr Scalar sat(Scalar x, Scalar limit) noexcept {
  return clamp(x, -limit, limit);
}

}  // namespace frictionctl
