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

/// Which side of its actuator limits a controller is on, when a hybrid simulator decides it instead
/// of the sign of u_unsat - limit (options.saturation = "events", sim/simulate.hpp). In `automatic`
/// (the default, and the only mode of the embedded and sampled forms) the limits act as written
/// above. A fixed side makes the law smooth up to the next located crossing:
/// - `free`: every integral runs, and u is clamped as usual (it leaves the limits only in a step
///   that CVODE cuts back at the located crossing);
/// - `at_min`, `at_max`: u at that limit, and the integrals that would wind it further run at
///   `windup_scale` times their rate: 0 while saturated, the Filippov fraction in (0, 1) while the
///   state slides along the limit (the rate that keeps u_unsat on it).
enum class LimitSide : signed char { automatic, free, at_min, at_max };

template <typename Scalar>
struct LimitMode {
  LimitSide side = LimitSide::automatic;
  Scalar windup_scale = Scalar(0);
};

/// The input the plant gets under limit mode m.
template <typename Scalar>
constexpr Scalar limited(Scalar u_unsat, Scalar u_min, Scalar u_max, const LimitMode<Scalar>& m) noexcept {
  switch (m.side) {
    case LimitSide::at_min: return u_min;
    case LimitSide::at_max: return u_max;
    default: return saturate(u_unsat, u_min, u_max);
  }
}

/// Whether a controller reports its input as saturated: under `automatic`, when the limits changed
/// u; under a fixed side, when the simulator holds it at a limit (not while `free`).
template <typename Scalar>
constexpr bool is_saturated(Scalar u, Scalar u_unsat, const LimitMode<Scalar>& m) noexcept {
  return m.side == LimitSide::automatic ? u != u_unsat : m.side != LimitSide::free;
}

/// The factor on an integral's rate under conditional integration and limit mode m: 1 (runs),
/// 0 (frozen) or, at a limit, windup_scale for an integral whose contribution du_dt winds it up.
template <typename Scalar>
constexpr Scalar integration_factor(Scalar u_unsat, Scalar u_min, Scalar u_max, Scalar du_dt,
                                    const LimitMode<Scalar>& m) noexcept {
  switch (m.side) {
    case LimitSide::free: return Scalar(1);
    case LimitSide::at_min: return du_dt < Scalar(0) ? m.windup_scale : Scalar(1);
    case LimitSide::at_max: return du_dt > Scalar(0) ? m.windup_scale : Scalar(1);
    default: return winds_up(u_unsat, u_min, u_max, du_dt) ? Scalar(0) : Scalar(1);
  }
}

}  // namespace frictionctl
