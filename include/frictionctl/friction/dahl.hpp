// Dahl dynamic friction, eq. (2), with the friction force itself as the internal state.
//
//   dF/dt = sigma0 |u|^delta sign(u) v,   u = 1 - (F / Fc) sign(v)
//
// The chapter writes (1 - sign(v) F/Fs)^delta: the bare power is undefined for negative bases
// and non-integer delta, so the signed power of Dahl (1976) / Olsson et al. (1998) is used. The
// limit level is named Fc (the chapter's Fs, "the highest steady-state friction").
#pragma once

#include <cmath>

#include "frictionctl/core/math.hpp"
#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"

namespace frictionctl {

template <typename Scalar = double>
struct DahlParams {
  Scalar sigma0 = Scalar(1e5);  ///< rest stiffness (slope of F against x after a reversal) [N/m]
  Scalar Fc = Scalar(1.0);      ///< friction level approached in steady sliding [N]
  Scalar delta = Scalar(1.0);   ///< shape exponent of the hysteresis [-]

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::positive("sigma0", "N/m", "rest stiffness after a velocity reversal"), s.sigma0);
    f(field::positive("Fc", "N", "steady sliding friction level"), s.Fc);
    f(field::positive("delta", "-", "shape exponent of the pre-sliding hysteresis"), s.delta);
  }

  ParamError validate() const noexcept { return check_fields(*this); }
};

/// Dahl model: one internal state, the friction force F [N].
template <typename Scalar = double>
class Dahl {
 public:
  using scalar_type = Scalar;
  using Params = DahlParams<Scalar>;
  static constexpr int nz = 1;
  using State = Vec<Scalar, nz>;
  static constexpr const char* name = "dahl";

  struct Partials {
    Mat<Scalar, nz> ddz_dz;
    Vec<Scalar, nz> ddz_dv;
    Eigen::Matrix<Scalar, 1, nz> dF_dz;
    Scalar dF_dv;
  };

  Dahl() = default;
  explicit Dahl(const Params& p) noexcept : p_(p) {}

  const Params& params() const noexcept { return p_; }
  ParamError validate() const noexcept { return p_.validate(); }

  State dz(const State& z, Scalar v) const noexcept {
    State d;
    d(0) = p_.sigma0 * sig(gap(z, v), p_.delta) * v;
    return d;
  }

  /// The state is the force; v, q and the applied force do not enter directly.
  Scalar force(const State& z, Scalar /*v*/, Scalar /*q*/ = Scalar(0), Scalar /*f_applied*/ = Scalar(0)) const noexcept {
    return z(0);
  }

  /// dF/dt vanishes at F = Fc sign(v): Dahl has neither Stribeck nor viscous part.
  Scalar steady_force(Scalar v) const noexcept { return p_.Fc * sign(v); }

  State steady_state(Scalar v) const noexcept {
    State z;
    z(0) = steady_force(v);
    return z;
  }

  /// Exact F after time h with v held constant. With s = sign(v) fixed, u = 1 - F s / Fc obeys
  /// du/dt = -k |u|^delta sign(u), k = sigma0 |v| / Fc, which is separable: exponential decay for
  /// delta = 1, an algebraic law otherwise (reaching u = 0 in finite time when delta < 1).
  /// Stable for any h; with v at the interval midpoint it is second order for time-varying v.
  State advance(const State& z, Scalar v, Scalar h) const noexcept {
    using std::abs;
    using std::exp;
    using std::pow;
    if (v == Scalar(0)) return z;
    const Scalar s = sign(v);
    const Scalar k = p_.sigma0 * abs(v) / p_.Fc;
    const Scalar u0 = gap(z, v);
    Scalar u1 = Scalar(0);
    if (p_.delta == Scalar(1)) {
      u1 = u0 * exp(-k * h);
    } else if (u0 != Scalar(0)) {
      const Scalar e = Scalar(1) - p_.delta;  // |u|^e decreases linearly in time at rate e k
      const Scalar w = pow(abs(u0), e) - e * k * h;
      if (w > Scalar(0)) u1 = sign(u0) * pow(w, Scalar(1) / e);
    }
    State out;
    out(0) = p_.Fc * s * (Scalar(1) - u1);
    return out;
  }

  /// Derivatives away from v = 0 (u depends on v only through sign(v)). For delta < 1 the slope
  /// in F is unbounded at u = 0; it is reported as 0 there, like the sign jumps.
  Partials partials(const State& z, Scalar v) const noexcept {
    using std::abs;
    using std::pow;
    const Scalar u = gap(z, v);
    Partials P;
    Scalar slope = Scalar(0);
    if (u != Scalar(0) || !(p_.delta < Scalar(1))) slope = p_.delta * pow(abs(u), p_.delta - Scalar(1));
    P.ddz_dz(0, 0) = -p_.sigma0 * slope * abs(v) / p_.Fc;
    P.ddz_dv(0) = p_.sigma0 * sig(u, p_.delta);
    P.dF_dz(0, 0) = Scalar(1);
    P.dF_dv = Scalar(0);
    return P;
  }

 private:
  Scalar gap(const State& z, Scalar v) const noexcept { return Scalar(1) - z(0) / p_.Fc * sign(v); }

  Params p_{};
};

}  // namespace frictionctl
