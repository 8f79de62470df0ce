// Pendulum with viscous and Coulomb friction and an external disturbance, eq. (20)
// (Poznyak et al. 2006).
//
//   x1' = x2
//   x2' = -g sin(x1)/l - v_s x2/J - p_s sign(x2)/J + tau_d + u/J,   J = m l^2
//
// The chapter calls it inverted, but -g sin(x1)/l makes x1 = 0 the hanging (stable) equilibrium;
// the equation is implemented as printed. Its friction is part of (20), so there is no friction
// template; tau_d enters as an angular acceleration, as printed.
#pragma once

#include <cmath>

#include "frictionctl/core/math.hpp"
#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"
#include "frictionctl/plants/body_friction.hpp"

namespace frictionctl {

template <typename Scalar = double>
struct PendulumParams {
  Scalar m = Scalar(1.0);     ///< mass [kg]
  Scalar l = Scalar(1.0);     ///< pivot to centre of gravity [m]
  Scalar g = Scalar(9.81);    ///< gravitational acceleration [m/s^2]
  Scalar v_s = Scalar(0.2);   ///< viscous friction coefficient [N m s/rad]
  Scalar p_s = Scalar(0.5);   ///< Coulomb friction torque [N m]
  Scalar x10 = Scalar(0.0);   ///< initial angle [rad]
  Scalar x20 = Scalar(0.0);   ///< initial angular velocity [rad/s]

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::positive("m", "kg", "pendulum mass"), s.m);
    f(field::positive("l", "m", "distance from the pivot to the centre of gravity"), s.l);
    f(field::nonneg("g", "m/s^2", "gravitational acceleration"), s.g);
    f(field::nonneg("v_s", "N m s/rad", "viscous friction coefficient"), s.v_s);
    f(field::nonneg("p_s", "N m", "Coulomb friction torque"), s.p_s);
    f(field::real("x10", "rad", "initial angle"), s.x10);
    f(field::real("x20", "rad/s", "initial angular velocity"), s.x20);
  }

  ParamError validate() const noexcept { return check_fields(*this); }
};

/// State [x1, x2]. d is tau_d of eq. (20) [rad/s^2].
template <typename Scalar = double>
class Pendulum {
 public:
  using scalar_type = Scalar;
  using friction_type = BuiltinFriction;
  using Params = PendulumParams<Scalar>;
  static constexpr int n_chain = 2;
  static constexpr int nx = 2;
  using State = Vec<Scalar, nx>;
  static constexpr const char* name = "pendulum";

  explicit Pendulum(const Params& p = {}) noexcept : p_(p) {}

  const Params& params() const noexcept { return p_; }
  ParamError validate() const noexcept { return p_.validate(); }

  /// Moment of inertia J = m l^2 [kg m^2].
  Scalar inertia() const noexcept { return p_.m * p_.l * p_.l; }

  /// Friction torque v_s x2 + p_s sign(x2) [N m] (opposes the motion).
  Scalar friction_force(const State& x, Scalar /*u*/ = Scalar(0), Scalar /*d*/ = Scalar(0)) const noexcept {
    return p_.v_s * x(1) + p_.p_s * sign(x(1));
  }

  void deriv(const State& x, Scalar u, Scalar d, State& dx) const noexcept {
    using std::sin;
    const Scalar J = inertia();
    dx(0) = x(1);
    dx(1) = -p_.g * sin(x(0)) / p_.l - friction_force(x) / J + d + u / J;
  }

  /// d sign(x2)/dx2 is taken as 0 (the jump is left to the solver's error control or to events).
  void jacobian(const State& x, Scalar /*u*/, Scalar /*d*/, Mat<Scalar, nx>& Jm) const noexcept {
    using std::cos;
    Jm(0, 0) = Scalar(0);
    Jm(0, 1) = Scalar(1);
    Jm(1, 0) = -p_.g * cos(x(0)) / p_.l;
    Jm(1, 1) = -p_.v_s / inertia();
  }

  /// Eq. (7): x1' = x2, x2' = f2 + u/J.
  Vec<Scalar, n_chain> nominal_gains() const noexcept { return Vec<Scalar, n_chain>(Scalar(1), Scalar(1) / inertia()); }

  State initial_state() const noexcept { return State(p_.x10, p_.x20); }

 private:
  Params p_{};
};

}  // namespace frictionctl
