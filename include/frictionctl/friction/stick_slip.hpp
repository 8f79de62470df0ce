// Composite stick-slip friction, eq. (5) with the position-dependent term of eq. (6).
//
//   sliding: tau = tau_st sign(v) + k_vis v - tau_c (1 - exp(-T0 |v|)) sign(v) + tau_pm(q) sign(v)
//   at rest: tau = (1 - |sign(v)|) tau_i = clamp(tau_i, -Fb(q), Fb(q)),  Fb(q) = tau_st + tau_pm(q)
//   tau_pm(q) = beta1 sin(beta2 q + beta3)
//
// The chapter prints the static factor as (1 - sign(v)), which doubles the input torque for v < 0;
// (1 - |sign(v)|) switches it on only at rest. Read literally, the static term would return the
// whole input torque however large; the chapter's own words (static friction equals the applied
// torque below the breakaway torque) bound it, and the bound used is the v -> 0 limit of the
// sliding law, Fb(q), so breakaway happens exactly where sliding friction can take over.
// Symbols follow eq. (5); for a rotary joint read N m and rad where the units say N and m.
#pragma once

#include <cmath>

#include "frictionctl/core/math.hpp"
#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"

namespace frictionctl {

template <typename Scalar = double>
struct StickSlipParams {
  Scalar tau_st = Scalar(1.5);  ///< maximum static friction (breakaway at beta1 = 0) [N]
  Scalar k_vis = Scalar(0.4);   ///< viscous coefficient [N s/m]
  Scalar tau_c = Scalar(0.5);   ///< Stribeck drop from tau_st towards the kinetic level [N]
  Scalar T0 = Scalar(1e3);      ///< inverse Stribeck velocity of the drop [s/m]
  Scalar beta1 = Scalar(0.1);   ///< amplitude of the position-dependent term, eq. (6) [N]
  Scalar beta2 = Scalar(1.0);   ///< spatial frequency of eq. (6) [rad/m]
  Scalar beta3 = Scalar(0.0);   ///< phase of eq. (6) [rad]
  Scalar dv = Scalar(0.0);      ///< Karnopp band half-width [m/s]; |v| <= dv counts as rest

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::nonneg("tau_st", "N", "maximum static friction"), s.tau_st);
    f(field::nonneg("k_vis", "N s/m", "viscous friction coefficient"), s.k_vis);
    f(field::nonneg("tau_c", "N", "Stribeck drop below tau_st, <= tau_st"), s.tau_c);
    f(field::positive("T0", "s/m", "rate of the Stribeck drop (1 / Stribeck velocity)"), s.T0);
    f(field::nonneg("beta1", "N", "amplitude of the position-dependent friction, <= tau_st - tau_c"), s.beta1);
    f(field::real("beta2", "rad/m", "spatial frequency of the position-dependent friction"), s.beta2);
    f(field::real("beta3", "rad", "phase of the position-dependent friction"), s.beta3);
    f(field::nonneg("dv", "m/s", "Karnopp zero-velocity band: |v| <= dv counts as rest (0: only v = 0)"), s.dv);
  }

  /// The cross-field rules keep the sliding force opposed to motion at every position
  /// (tau_st - tau_c - beta1 >= 0), i.e. the model stays dissipative.
  ParamError validate() const noexcept {
    ParamError e = check_fields(*this);
    if (!e.ok()) return e;
    e = require(tau_c <= tau_st, "tau_c", "must be <= tau_st", static_cast<double>(tau_c));
    if (!e.ok()) return e;
    return require(beta1 <= tau_st - tau_c, "beta1", "must be <= tau_st - tau_c", static_cast<double>(beta1));
  }
};

/// Static stick-slip law (no internal state); needs the position q and, at rest, the applied force.
template <typename Scalar = double>
class StickSlip {
 public:
  using scalar_type = Scalar;
  using Params = StickSlipParams<Scalar>;
  static constexpr int nz = 0;
  using State = Vec<Scalar, nz>;
  static constexpr const char* name = "stick-slip";

  struct Partials {
    Mat<Scalar, nz> ddz_dz;
    Vec<Scalar, nz> ddz_dv;
    Eigen::Matrix<Scalar, 1, nz> dF_dz;
    Scalar dF_dv;
  };

  StickSlip() = default;
  explicit StickSlip(const Params& p) noexcept : p_(p) {}

  const Params& params() const noexcept { return p_; }
  ParamError validate() const noexcept { return p_.validate(); }

  /// eq. (6).
  Scalar tau_pm(Scalar q) const noexcept {
    using std::sin;
    return p_.beta1 * sin(p_.beta2 * q + p_.beta3);
  }

  /// Breakaway level at position q: the v -> 0+ limit of the sliding law.
  Scalar breakaway(Scalar q) const noexcept { return p_.tau_st + tau_pm(q); }

  bool at_rest(Scalar v) const noexcept {
    using std::abs;
    return abs(v) <= p_.dv;
  }

  bool sticks(Scalar v, Scalar q, Scalar f_applied) const noexcept {
    using std::abs;
    return at_rest(v) && abs(f_applied) <= breakaway(q);
  }

  Scalar force(const State& /*z*/, Scalar v, Scalar q = Scalar(0), Scalar f_applied = Scalar(0)) const noexcept {
    return force(v, q, f_applied);
  }
  Scalar force(Scalar v, Scalar q = Scalar(0), Scalar f_applied = Scalar(0)) const noexcept {
    if (at_rest(v)) {
      const Scalar fb = breakaway(q);
      return clamp(f_applied, -fb, fb);
    }
    return sliding_level(v) * sign(v) + tau_pm(q) * sign(v) + p_.k_vis * v;
  }

  /// Steady sliding at constant v sweeps q, and tau_pm averages to zero over a period, so the
  /// steady curve is the position-free part: (tau_st - tau_c (1 - exp(-T0 |v|))) sign(v) + k_vis v.
  Scalar steady_force(Scalar v) const noexcept { return sliding_level(v) * sign(v) + p_.k_vis * v; }

  State dz(const State& /*z*/, Scalar /*v*/) const noexcept { return State(); }

  /// dF/dv while sliding (the sign terms jump only at v = 0); 0 in the rest band.
  Partials partials(const State& /*z*/, Scalar v) const noexcept {
    using std::abs;
    using std::exp;
    Partials P;
    P.dF_dv = at_rest(v) ? Scalar(0) : p_.k_vis - p_.tau_c * p_.T0 * exp(-p_.T0 * abs(v));
    return P;
  }

  /// dF/dq while sliding; 0 in the rest band.
  Scalar dforce_dq(Scalar v, Scalar q) const noexcept {
    using std::cos;
    if (at_rest(v)) return Scalar(0);
    return p_.beta1 * p_.beta2 * cos(p_.beta2 * q + p_.beta3) * sign(v);
  }

 private:
  Scalar sliding_level(Scalar v) const noexcept {
    using std::abs;
    using std::exp;
    return p_.tau_st - p_.tau_c * (Scalar(1) - exp(-p_.T0 * abs(v)));
  }

  Params p_{};
};

}  // namespace frictionctl
