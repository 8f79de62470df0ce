// Actuator saturation and the anti-windup rule shared by every controller with an integrator.
//
// Anti-windup scheme: conditional integration (clamping). An integrator state is frozen while the
// unsaturated command lies outside [u_min, u_max] AND integrating would push it further out; it keeps
// integrating when that drives the command back inside. Chosen over back-calculation because it
// needs no extra tuning gain, behaves identically in the continuous and the sampled form, and cannot
// fight the sign-based integrand of eq. (12) (see docs/control.md).
#pragma once

#include "frictionctl/core/math.hpp"

namespace frictionctl {

/// The input that actually reaches the plant: u clamped into [u_min, u_max].
template <typename Scalar>
constexpr Scalar saturate(Scalar u, Scalar u_min, Scalar u_max) noexcept {
  return clamp(u, u_min, u_max);
}

/// True when u_unsat is saturated and the integrator's contribution `du_dt` (the rate at which the
/// integral term moves the unsaturated command) would wind it up further.
template <typename Scalar>
constexpr bool winds_up(Scalar u_unsat, Scalar u_min, Scalar u_max, Scalar du_dt) noexcept {
  return (u_unsat > u_max && du_dt > Scalar(0)) || (u_unsat < u_min && du_dt < Scalar(0));
}

}  // namespace frictionctl
