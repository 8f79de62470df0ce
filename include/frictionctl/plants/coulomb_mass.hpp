// Mass on a spring with dry friction, eq. (18)-(19) (Alvarez-Ramirez et al. 1995, dimensionless).
//
//   x1' = x2
//   x2' = (-F - alpha x1 + tau_l + u) / m
//
// The chapter writes the friction law (19) as a function of the position x1; the branches
// (-mu_k, [-mu_s, mu_s], mu_k) are those of a Coulomb law with stiction in the velocity, so F is
// evaluated at x2 (see docs/scenarios.md). The default friction is Coulomb<S> with stiction,
// Fc = phi mu_k and Fs = phi mu_s; any model of the friction layer can replace it.
#pragma once

#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"
#include "frictionctl/friction/coulomb.hpp"
#include "frictionctl/plants/body_friction.hpp"

namespace frictionctl {

template <typename Scalar = double>
struct CoulombMassParams {
  Scalar m = Scalar(1.0);      ///< mass [-] (dimensionless model)
  Scalar alpha = Scalar(1.0);  ///< spring stiffness [-]
  Scalar x10 = Scalar(0.0);    ///< initial position [-]
  Scalar x20 = Scalar(0.0);    ///< initial velocity [-]

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::positive("m", "-", "mass"), s.m);
    f(field::nonneg("alpha", "-", "linear spring stiffness"), s.alpha);
    f(field::real("x10", "-", "initial position x1(0)"), s.x10);
    f(field::real("x20", "-", "initial velocity x2(0)"), s.x20);
  }

  ParamError validate() const noexcept { return check_fields(*this); }
};

/// State [x1, x2, z...]: position, velocity, then the friction model's internal states.
template <typename Scalar = double, typename Friction = Coulomb<Scalar>>
class CoulombMass {
 public:
  using scalar_type = Scalar;
  using friction_type = Friction;
  using Params = CoulombMassParams<Scalar>;
  static constexpr int n_chain = 2;
  static constexpr int nz = Friction::nz;
  static constexpr int nx = n_chain + nz;
  using State = Vec<Scalar, nx>;
  static constexpr const char* name = "coulomb-mass";
  /// The state component friction acts on (stick/slip events watch it).
  static constexpr int velocity_index = 1;

  explicit CoulombMass(const Params& p = {}, const Friction& fr = {}) noexcept : p_(p), fr_(fr) {}

  const Params& params() const noexcept { return p_; }
  const Friction& friction() const noexcept { return fr_; }
  Friction& friction() noexcept { return fr_; }

  /// Plant parameters first, then the friction model's (whose field names are unprefixed).
  ParamError validate() const noexcept {
    const ParamError e = p_.validate();
    return e.ok() ? fr_.validate() : e;
  }

  /// Non-friction force on the mass: what stiction has to balance.
  Scalar applied_force(const State& x, Scalar u, Scalar d) const noexcept { return u + d - p_.alpha * x(0); }

  Scalar friction_force(const State& x, Scalar u, Scalar d) const noexcept {
    return fr_.force(z_of(x), x(1), x(0), applied_force(x, u, d));
  }
  /// The friction force with the friction states' rates given (the integrator's, at an output
  /// time): see LuGre::force_at_rate. Models without a rate term give friction_force.
  Scalar friction_force_at_rate(const State& x, const State& dx, Scalar u, Scalar d) const noexcept {
    return detail::force_at_rate_or(fr_, z_of(x), z_of(dx), x(1), [&] { return friction_force(x, u, d); });
  }


  /// d is the external force tau_l of eq. (18).
  void deriv(const State& x, Scalar u, Scalar d, State& dx) const noexcept {
    const auto z = z_of(x);
    const Scalar fa = applied_force(x, u, d);
    dx(0) = x(1);
    dx(1) = (fa - fr_.force(z, x(1), x(0), fa)) / p_.m;
    if constexpr (nz > 0) dx.template tail<nz>() = fr_.dz(z, x(1));
  }

  void jacobian(const State& x, Scalar u, Scalar d, Mat<Scalar, nx>& J) const noexcept {
    const auto z = z_of(x);
    const Scalar fa = applied_force(x, u, d);
    const auto P = fr_.partials(z, x(1));
    const Scalar hold = detail::applied_force_gain(fr_, x(1), x(0), fa);
    const Scalar dF_dq = detail::position_gain(fr_, x(1), x(0), fa);
    J.setZero();
    J(0, 1) = Scalar(1);
    J(1, 0) = (-p_.alpha * (Scalar(1) - hold) - dF_dq) / p_.m;
    J(1, 1) = -P.dF_dv / p_.m;
    if constexpr (nz > 0) {
      J.template block<1, nz>(1, 2) = -P.dF_dz / p_.m;
      J.template block<nz, 1>(2, 1) = P.ddz_dv;
      J.template block<nz, nz>(2, 2) = P.ddz_dz;
    }
  }

  /// Eq. (7) with x1' = x2 and x2' = f2 + u/m.
  Vec<Scalar, n_chain> nominal_gains() const noexcept { return Vec<Scalar, n_chain>(Scalar(1), Scalar(1) / p_.m); }

  /// Friction states start at zero (unloaded contact).
  State initial_state() const noexcept {
    State x = State::Zero();
    x(0) = p_.x10;
    x(1) = p_.x20;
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
