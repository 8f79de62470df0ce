// Small nonlinearities used throughout sliding-mode control and friction laws.
#pragma once

#include <cmath>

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
