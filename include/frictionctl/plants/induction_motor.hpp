// Field-oriented induction motor with dynamic friction, eq. (21)-(23) (Tan et al. 2003).
//
//   x1' = x2                               rotor angle [rad]
//   x2' = (K_T x3 - F - tau_l) / J         rotor speed [rad/s]
//   x3' = a1 x2 + a2 x3 + b u              torque-producing stator current [A]
//
// F comes from the friction template (LuGre by default, eq. 22-23), whose states follow x3. With
// the stiff LuGre bristles (sigma0 = 1e5) the pre-sliding mode is three to four decades faster
// than the mechanics: an implicit integrator (CVODE's BDF) is the intended solver.
#pragma once

#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"
#include "frictionctl/friction/lugre.hpp"
#include "frictionctl/plants/body_friction.hpp"

namespace frictionctl {

/// Defaults: a small servo-class motor (documented in docs/scenarios.md): R = 2 ohm, L = 20 mH,
/// K_T = K_e = 1, so a1 = -K_e/L, a2 = -R/L, b = 1/L.
template <typename Scalar = double>
struct InductionMotorParams {
  Scalar J = Scalar(0.01);    ///< rotor inertia [kg m^2]
  Scalar K_T = Scalar(1.0);   ///< torque constant [N m/A]
  Scalar a1 = Scalar(-50.0);  ///< back-EMF coupling of the current loop, -K_e/L [A/rad]
  Scalar a2 = Scalar(-100.0); ///< electrical pole of the current loop, -R/L [1/s]
  Scalar b = Scalar(50.0);    ///< input gain, 1/L [A/(V s)]
  Scalar x10 = Scalar(0.0);   ///< initial angle [rad]
  Scalar x20 = Scalar(0.0);   ///< initial speed [rad/s]
  Scalar x30 = Scalar(0.0);   ///< initial current [A]

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::positive("J", "kg m^2", "rotor inertia"), s.J);
    f(field::positive("K_T", "N m/A", "torque constant"), s.K_T);
    f(field::real("a1", "A/rad", "speed coupling of the current loop (-K_e/L)"), s.a1);
    f(field::real("a2", "1/s", "current-loop pole (-R/L)"), s.a2);
    f(field::positive("b", "A/(V s)", "voltage-to-current-rate gain (1/L)"), s.b);
    f(field::real("x10", "rad", "initial rotor angle"), s.x10);
    f(field::real("x20", "rad/s", "initial rotor speed"), s.x20);
    f(field::real("x30", "A", "initial stator current"), s.x30);
  }

  ParamError validate() const noexcept { return check_fields(*this); }
};

/// State [x1, x2, x3, z...]. d is the load torque tau_l [N m].
template <typename Scalar = double, typename Friction = LuGre<Scalar>>
class InductionMotor {
 public:
  using scalar_type = Scalar;
  using friction_type = Friction;
  using Params = InductionMotorParams<Scalar>;
  static constexpr int n_chain = 3;
  static constexpr int nz = Friction::nz;
  static constexpr int nx = n_chain + nz;
  using State = Vec<Scalar, nx>;
  static constexpr const char* name = "induction-motor";

  explicit InductionMotor(const Params& p = {}, const Friction& fr = {}) noexcept : p_(p), fr_(fr) {}

  /// The state component friction acts on (stick/slip events watch it).
  static constexpr int velocity_index = 1;

  const Params& params() const noexcept { return p_; }
  const Friction& friction() const noexcept { return fr_; }
  Friction& friction() noexcept { return fr_; }

  /// Plant parameters first, then the friction model's (whose field names are unprefixed).
  ParamError validate() const noexcept {
    const ParamError e = p_.validate();
    return e.ok() ? fr_.validate() : e;
  }

  /// Electromagnetic torque minus load: the torque stiction has to balance.
  Scalar applied_torque(const State& x, Scalar d) const noexcept { return p_.K_T * x(2) - d; }

  /// The torque stiction has to balance, under the name the stick/slip events use.
  Scalar applied_force(const State& x, Scalar /*u*/, Scalar d) const noexcept { return applied_torque(x, d); }

  Scalar friction_force(const State& x, Scalar /*u*/, Scalar d) const noexcept {
    return fr_.force(z_of(x), x(1), x(0), applied_torque(x, d));
  }
  /// The friction force with the friction states' rates given (the integrator's, at an output
  /// time): see LuGre::force_at_rate. Models without a rate term give friction_force.
  Scalar friction_force_at_rate(const State& x, const State& dx, Scalar u, Scalar d) const noexcept {
    return detail::force_at_rate_or(fr_, z_of(x), z_of(dx), x(1), [&] { return friction_force(x, u, d); });
  }


  void deriv(const State& x, Scalar u, Scalar d, State& dx) const noexcept {
    const auto z = z_of(x);
    const Scalar ta = applied_torque(x, d);
    dx(0) = x(1);
    dx(1) = (ta - fr_.force(z, x(1), x(0), ta)) / p_.J;
    dx(2) = p_.a1 * x(1) + p_.a2 * x(2) + p_.b * u;
    if constexpr (nz > 0) dx.template tail<nz>() = fr_.dz(z, x(1));
  }

  /// Exact except at the friction model's own kinks (|v| at v = 0), where the one-sided value
  /// of the friction layer's partials is used.
  void jacobian(const State& x, Scalar /*u*/, Scalar d, Mat<Scalar, nx>& Jm) const noexcept {
    const auto z = z_of(x);
    const auto P = fr_.partials(z, x(1));
    const Scalar ta = applied_torque(x, d);
    const Scalar hold = detail::applied_force_gain(fr_, x(1), x(0), ta);
    Jm.setZero();
    Jm(0, 1) = Scalar(1);
    Jm(1, 0) = -detail::position_gain(fr_, x(1), x(0), ta) / p_.J;
    Jm(1, 1) = -P.dF_dv / p_.J;
    Jm(1, 2) = p_.K_T * (Scalar(1) - hold) / p_.J;
    Jm(2, 1) = p_.a1;
    Jm(2, 2) = p_.a2;
    if constexpr (nz > 0) {
      Jm.template block<1, nz>(1, 3) = -P.dF_dz / p_.J;
      Jm.template block<nz, 1>(3, 1) = P.ddz_dv;
      Jm.template block<nz, nz>(3, 3) = P.ddz_dz;
    }
  }

  /// Eq. (7): x1' = x2, x2' = f2 + (K_T/J) x3, x3' = f3 + b u.
  Vec<Scalar, n_chain> nominal_gains() const noexcept {
    return Vec<Scalar, n_chain>(Scalar(1), p_.K_T / p_.J, p_.b);
  }

  /// Friction states start at zero (relaxed bristles).
  State initial_state() const noexcept {
    State x = State::Zero();
    x(0) = p_.x10;
    x(1) = p_.x20;
    x(2) = p_.x30;
    return x;
  }

 private:
  typename Friction::State z_of(const State& x) const noexcept {
    if constexpr (nz > 0) {
      return x.template tail<nz>();
    } else {
      (void)x;
      return typename Friction::State();
    }
  }

  Params p_{};
  Friction fr_{};
};

}  // namespace frictionctl
