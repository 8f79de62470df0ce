// Friction acting on one rigid-body coordinate: the coupling every friction-template plant shares.
//
// A plant hands the friction model the body's velocity v, its position q and the sum f_applied of
// every other force on the body; the model returns F, which the plant subtracts. The friction
// model's internal states z sit at the end of the plant state.
#pragma once

#include <type_traits>
#include <utility>

#include "frictionctl/core/types.hpp"

namespace frictionctl {
namespace detail {

template <typename Fr, typename Scalar, typename = void>
struct has_sticks : std::false_type {};
template <typename Fr, typename Scalar>
struct has_sticks<Fr, Scalar, std::void_t<decltype(std::declval<const Fr&>().sticks(Scalar(0), Scalar(0)))>>
    : std::true_type {};
template <typename Fr, typename Scalar, typename = void>
struct has_sticks_at : std::false_type {};
template <typename Fr, typename Scalar>
struct has_sticks_at<Fr, Scalar,
                     std::void_t<decltype(std::declval<const Fr&>().sticks(Scalar(0), Scalar(0), Scalar(0)))>>
    : std::true_type {};
template <typename Fr, typename Scalar, typename = void>
struct has_dforce_dq : std::false_type {};
template <typename Fr, typename Scalar>
struct has_dforce_dq<Fr, Scalar, std::void_t<decltype(std::declval<const Fr&>().dforce_dq(Scalar(0), Scalar(0)))>>
    : std::true_type {};

template <typename Fr, typename = void>
struct has_force_at_rate : std::false_type {};
template <typename Fr>
struct has_force_at_rate<Fr, std::void_t<decltype(std::declval<const Fr&>().force_at_rate(
                                 std::declval<const typename Fr::State&>(), std::declval<const typename Fr::State&>(),
                                 typename Fr::scalar_type(0)))>> : std::true_type {};

/// The friction force with the friction states' rates dz given (see LuGre::force_at_rate), for a
/// model that has such a form; otherwise what `fallback()` (the plant's friction_force) returns.
template <typename Friction, typename Z, typename Scalar, typename Fallback>
Scalar force_at_rate_or(const Friction& fr, const Z& z, const Z& dz, Scalar v, Fallback&& fallback) noexcept {
  if constexpr (has_force_at_rate<Friction>::value) {
    return fr.force_at_rate(z, dz, v);
  } else {
    (void)fr;
    (void)z;
    (void)dz;
    (void)v;
    return fallback();
  }
}

/// dF/d(f_applied): 1 while a stiction model holds the body (F cancels the applied force exactly),
/// 0 for models whose force does not depend on the applied force.
template <typename Friction, typename Scalar>
Scalar applied_force_gain(const Friction& fr, Scalar v, Scalar q, Scalar f_applied) noexcept {
  if constexpr (has_sticks_at<Friction, Scalar>::value) {
    return fr.sticks(v, q, f_applied) ? Scalar(1) : Scalar(0);
  } else if constexpr (has_sticks<Friction, Scalar>::value) {
    (void)q;
    return fr.sticks(v, f_applied) ? Scalar(1) : Scalar(0);
  } else {
    (void)fr;
    (void)v;
    (void)q;
    (void)f_applied;
    return Scalar(0);
  }
}

/// dF/dq of position-dependent friction (eq. 6) while it slides; 0 for the other models.
template <typename Friction, typename Scalar>
Scalar position_gain(const Friction& fr, Scalar v, Scalar q, Scalar f_applied) noexcept {
  if constexpr (has_dforce_dq<Friction, Scalar>::value) {
    return applied_force_gain(fr, v, q, f_applied) > Scalar(0) ? Scalar(0) : fr.dforce_dq(v, q);
  } else {
    (void)fr;
    (void)v;
    (void)q;
    (void)f_applied;
    return Scalar(0);
  }
}

template <typename Fr, typename = void>
struct has_friction_modes : std::false_type {};
template <typename Fr>
struct has_friction_modes<Fr, std::void_t<decltype(Fr::n_roots),
                                          decltype(std::declval<const Fr&>().settle(
                                              std::declval<typename Fr::State&>(), typename Fr::scalar_type(0)))>>
    : std::true_type {};

}  // namespace detail

/// True for a plant whose friction model switches discrete element modes at events (GMS): whoever
/// integrates the plant calls settle_friction_modes after each step, or at the roots of
/// friction_mode_roots (the simulators do).
template <typename Plant, typename = void>
struct has_friction_modes : std::false_type {};
template <typename Plant>
struct has_friction_modes<Plant, std::void_t<typename Plant::friction_type>>
    : detail::has_friction_modes<typename Plant::friction_type> {};

/// Number of root functions of friction_mode_roots (0 without modes).
template <typename Plant>
constexpr int friction_mode_root_count() noexcept {
  if constexpr (has_friction_modes<Plant>::value) {
    return Plant::friction_type::n_roots;
  } else {
    return 0;
  }
}

/// The friction model's mode root functions at plant state x (friction states last, velocity at
/// Plant::velocity_index): each crosses zero downwards at an element's next mode change.
template <typename Plant, typename X, typename Scalar>
void friction_mode_roots(const Plant& plant, const X& x, Scalar* g) noexcept {
  if constexpr (has_friction_modes<Plant>::value) {
    using Fr = typename Plant::friction_type;
    const typename Fr::State z = x.template segment<Fr::nz>(Plant::nx - Fr::nz);
    plant.friction().mode_roots(z, x(Plant::velocity_index), g);
  } else {
    (void)plant;
    (void)x;
    (void)g;
  }
}

/// Re-decides the friction element modes in plant state x; returns whether any changed.
template <typename Plant, typename X>
bool settle_friction_modes(const Plant& plant, X& x) noexcept {
  if constexpr (has_friction_modes<Plant>::value) {
    using Fr = typename Plant::friction_type;
    typename Fr::State z = x.template segment<Fr::nz>(Plant::nx - Fr::nz);
    const bool changed = plant.friction().settle(z, x(Plant::velocity_index));
    if (changed) x.template segment<Fr::nz>(Plant::nx - Fr::nz) = z;
    return changed;
  } else {
    (void)plant;
    (void)x;
    return false;
  }
}

/// Placeholder friction type of plants whose friction is written into their own equations
/// (the pendulum's eq. (20), the maglev's hysteresis eq. (26)): no internal states.
struct BuiltinFriction {
  static constexpr int nz = 0;
  static constexpr const char* name = "builtin";
};

}  // namespace frictionctl
