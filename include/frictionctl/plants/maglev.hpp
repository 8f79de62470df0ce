// Magnet levitated over a high-Tc superconductor, eq. (25)-(26) (Femat 1998), dimensionless.
//
//   x1' = x2                               gap from the superconductor surface
//   x2' = -delta x2 - x1 + x3 + tau_l + u
//   x3' = -gamma (x3 - F(x1, x2))          levitation force relaxing to its hysteretic target
//
// The printed (26) is garbled: it multiplies by exp(-x1) twice, labels both factors F_x1, and its
// band row does not meet the outer rows. This header reads it as
//
//   F(x1, x2) = F0 exp(-x1) (1 - h(x2))
//   h(x2) =  mu1                                        for x2 >= eps   (gap growing)
//         = -mu2                                        for x2 <= -eps  (gap shrinking)
//         = (mu1 - mu2)/2 + (mu1 + mu2) x2 / (2 eps)    in between
//
// i.e. the exponential force-displacement law times a velocity-direction switch that is linear
// (hence continuous) across the band |x2| < eps. The signs are chosen so that for mu1, mu2 > 0 the
// force is larger on approach than on retreat, as in measured superconductor force-gap loops: the
// hysteresis then dissipates energy. Taken literally, the printed signs make it feed energy in and
// the unforced magnet oscillate with growing amplitude. See docs/scenarios.md.
#pragma once

#include <cmath>

#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"
#include "frictionctl/plants/body_friction.hpp"

namespace frictionctl {

template <typename Scalar = double>
struct MaglevParams {
  Scalar delta = Scalar(0.2);  ///< mechanical damping [-]
  Scalar gamma = Scalar(10.0); ///< relaxation rate of the levitation force [-]
  Scalar F0 = Scalar(2.0);     ///< force at zero gap without hysteresis [-]
  Scalar mu1 = Scalar(0.2);    ///< force reduction while the gap grows [-]
  Scalar mu2 = Scalar(0.2);    ///< force increase while the gap shrinks [-]
  Scalar eps = Scalar(0.01);   ///< half-width of the linear velocity band [-]
  Scalar x10 = Scalar(0.0);    ///< initial gap [-]
  Scalar x20 = Scalar(0.0);    ///< initial velocity [-]
  Scalar x30 = Scalar(0.0);    ///< initial levitation force [-]

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::nonneg("delta", "-", "mechanical damping coefficient"), s.delta);
    f(field::positive("gamma", "-", "relaxation rate of the levitation force"), s.gamma);
    f(field::nonneg("F0", "-", "maximum force between superconductor and magnet (zero gap)"), s.F0);
    f(field::real("mu1", "-", "hysteresis for x2 >= eps (force factor 1 - mu1), < 1"), s.mu1);
    f(field::real("mu2", "-", "hysteresis for x2 <= -eps (force factor 1 + mu2), > -1"), s.mu2);
    f(field::positive("eps", "-", "half-width of the linear band of the velocity switch"), s.eps);
    f(field::real("x10", "-", "initial gap x1(0)"), s.x10);
    f(field::real("x20", "-", "initial velocity x2(0)"), s.x20);
    f(field::real("x30", "-", "initial levitation force x3(0)"), s.x30);
  }

  /// The force factor 1 - h must stay positive on both branches (the force is repulsive).
  ParamError validate() const noexcept {
    ParamError e = check_fields(*this);
    if (!e.ok()) return e;
    e = require(mu1 < Scalar(1), "mu1", "must be < 1", static_cast<double>(mu1));
    if (!e.ok()) return e;
    return require(mu2 > Scalar(-1), "mu2", "must be > -1", static_cast<double>(mu2));
  }
};

/// State [x1, x2, x3]; x3 is the j+1 state of eq. (7), outside the chain. d is tau_l.
template <typename Scalar = double>
class Maglev {
 public:
  using scalar_type = Scalar;
  using friction_type = BuiltinFriction;
  using Params = MaglevParams<Scalar>;
  static constexpr int n_chain = 2;
  static constexpr int nx = 3;
  using State = Vec<Scalar, nx>;
  static constexpr const char* name = "maglev";

  explicit Maglev(const Params& p = {}) noexcept : p_(p) {}

  const Params& params() const noexcept { return p_; }
  ParamError validate() const noexcept { return p_.validate(); }

  /// The velocity-direction switch h(x2) of eq. (26), continuous across |x2| < eps.
  Scalar hysteresis(Scalar v) const noexcept {
    if (v >= p_.eps) return p_.mu1;
    if (v <= -p_.eps) return -p_.mu2;
    return (p_.mu1 - p_.mu2) / Scalar(2) + (p_.mu1 + p_.mu2) * v / (Scalar(2) * p_.eps);
  }

  /// Target levitation force F(x1, x2) = F0 exp(-x1) (1 - h(x2)).
  Scalar levitation_force(Scalar x1, Scalar x2) const noexcept {
    using std::exp;
    return p_.F0 * exp(-x1) * (Scalar(1) - hysteresis(x2));
  }

  /// The hysteretic force law F that x3 relaxes to (the plant's "friction" channel).
  Scalar friction_force(const State& x, Scalar /*u*/ = Scalar(0), Scalar /*d*/ = Scalar(0)) const noexcept {
    return levitation_force(x(0), x(1));
  }

  void deriv(const State& x, Scalar u, Scalar d, State& dx) const noexcept {
    dx(0) = x(1);
    dx(1) = -p_.delta * x(1) - x(0) + x(2) + d + u;
    dx(2) = -p_.gamma * (x(2) - levitation_force(x(0), x(1)));
  }

  /// Exact away from |x2| = eps, where h has corners.
  void jacobian(const State& x, Scalar /*u*/, Scalar /*d*/, Mat<Scalar, nx>& Jm) const noexcept {
    using std::abs;
    using std::exp;
    const Scalar dh = abs(x(1)) < p_.eps ? (p_.mu1 + p_.mu2) / (Scalar(2) * p_.eps) : Scalar(0);
    Jm.setZero();
    Jm(0, 1) = Scalar(1);
    Jm(1, 0) = Scalar(-1);
    Jm(1, 1) = -p_.delta;
    Jm(1, 2) = Scalar(1);
    Jm(2, 0) = -p_.gamma * levitation_force(x(0), x(1));
    Jm(2, 1) = -p_.gamma * p_.F0 * exp(-x(0)) * dh;
    Jm(2, 2) = -p_.gamma;
  }

  /// Eq. (7): x1' = x2 and x2' = f2 + u.
  Vec<Scalar, n_chain> nominal_gains() const noexcept { return Vec<Scalar, n_chain>(Scalar(1), Scalar(1)); }

  State initial_state() const noexcept { return State(p_.x10, p_.x20, p_.x30); }

 private:
  Params p_{};
};

}  // namespace frictionctl
