// Static Stribeck friction, eq. (3) in its standard exponential form.
//
//   F(v) = [Fc + (Fs - Fc) exp(-(|v|/vs)^ds)] sign(v) + Fv v
//
// The chapter prints (3) with unbalanced parentheses; this is the form of Olsson et al. (1998)
// that it cites (see docs/friction.md).
#pragma once

#include <cmath>

#include "frictionctl/core/math.hpp"
#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"

namespace frictionctl {

template <typename Scalar = double>
struct StribeckParams {
  Scalar Fc = Scalar(1.0);   ///< Coulomb (kinetic) level [N]
  Scalar Fs = Scalar(1.5);   ///< breakaway (static) level [N], Fs >= Fc
  Scalar vs = Scalar(1e-3);  ///< Stribeck velocity [m/s]
  Scalar ds = Scalar(2.0);   ///< Stribeck shape exponent [-]
  Scalar Fv = Scalar(0.4);   ///< viscous coefficient [N s/m]

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::nonneg("Fc", "N", "Coulomb (kinetic) friction level"), s.Fc);
    f(field::nonneg("Fs", "N", "breakaway (static) friction level, >= Fc"), s.Fs);
    f(field::positive("vs", "m/s", "Stribeck velocity"), s.vs);
    f(field::positive("ds", "-", "Stribeck shape exponent"), s.ds);
    f(field::nonneg("Fv", "N s/m", "viscous friction coefficient"), s.Fv);
  }

  ParamError validate() const noexcept {
    ParamError e = check_fields(*this);
    if (!e.ok()) return e;
    return require(Fs >= Fc, "Fs", "must be >= Fc", static_cast<double>(Fs));
  }
};

/// Stribeck curve: a static model (no internal state).
template <typename Scalar = double>
class Stribeck {
 public:
  using scalar_type = Scalar;
  using Params = StribeckParams<Scalar>;
  static constexpr int nz = 0;
  using State = Vec<Scalar, nz>;
  static constexpr const char* name = "stribeck";

  Stribeck() = default;
  explicit Stribeck(const Params& p) noexcept : p_(p) {}

  const Params& params() const noexcept { return p_; }
  ParamError validate() const noexcept { return p_.validate(); }

  /// Magnitude of the rate-independent part at speed |v|: Fc + (Fs - Fc) exp(-(|v|/vs)^ds).
  Scalar stribeck_level(Scalar v) const noexcept {
    using std::abs;
    using std::exp;
    using std::pow;
    return p_.Fc + (p_.Fs - p_.Fc) * exp(-pow(abs(v) / p_.vs, p_.ds));
  }

  /// Friction force at relative velocity v (q and the applied force do not enter this model).
  Scalar force(const State& /*z*/, Scalar v, Scalar /*q*/ = Scalar(0), Scalar /*f_applied*/ = Scalar(0)) const noexcept {
    return force(v);
  }
  Scalar force(Scalar v) const noexcept { return stribeck_level(v) * sign(v) + p_.Fv * v; }

  /// No internal state: the derivative is empty.
  State dz(const State& /*z*/, Scalar /*v*/) const noexcept { return State(); }

  /// Friction in steady sliding at constant v (equals force(v) for a static model).
  Scalar steady_force(Scalar v) const noexcept { return force(v); }

  struct Partials {
    Mat<Scalar, nz> ddz_dz;
    Vec<Scalar, nz> ddz_dv;
    Eigen::Matrix<Scalar, 1, nz> dF_dz;
    Scalar dF_dv;
  };

  /// dF/dv for v != 0; at v = 0 only the viscous slope Fv (the sign jump contributes 0).
  Partials partials(const State& /*z*/, Scalar v) const noexcept {
    using std::abs;
    using std::exp;
    using std::pow;
    Partials P;
    P.dF_dv = p_.Fv;
    if (v != Scalar(0)) {
      const Scalar r = abs(v) / p_.vs;
      P.dF_dv -= (p_.Fs - p_.Fc) * exp(-pow(r, p_.ds)) * p_.ds * pow(r, p_.ds - Scalar(1)) / p_.vs;
    }
    return P;
  }

 private:
  Params p_{};
};

}  // namespace frictionctl
