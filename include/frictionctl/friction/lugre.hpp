// LuGre dynamic friction, eq. (4) and (22)-(23), in the form of Canudas de Wit et al. (1995).
//
//   dz/dt = v - sigma0 |v| z / g(v)
//   g(v)  = Fc + (Fs - Fc) exp(-(v/vs)^2)
//   F     = sigma0 z + sigma1(v) dz/dt + sigma2 v,   sigma1(v) = sigma1 exp(-(v/vd)^2) (vd = inf: constant)
//
// The chapter prints the z equation without sigma0 in (4) and (22); without it z/g is not
// dimensionless and the steady deflection would not be g/sigma0 (see docs/friction.md).
#pragma once

#include <cmath>
#include <limits>

#include "frictionctl/core/math.hpp"
#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"

namespace frictionctl {

/// Defaults are the typical stiff set of Canudas de Wit et al. (1995).
template <typename Scalar = double>
struct LuGreParams {
  Scalar sigma0 = Scalar(1e5);                  ///< bristle stiffness [N/m]
  Scalar sigma1 = Scalar(316.22776601683796);   ///< bristle damping, sqrt(1e5) [N s/m]
  Scalar sigma2 = Scalar(0.4);                  ///< viscous coefficient [N s/m]
  Scalar Fc = Scalar(1.0);                      ///< Coulomb level [N]
  Scalar Fs = Scalar(1.5);                      ///< stiction level [N], Fs >= Fc
  Scalar vs = Scalar(1e-3);                     ///< Stribeck velocity [m/s]
  Scalar vd = std::numeric_limits<Scalar>::infinity();  ///< damping cut-off velocity [m/s]; inf keeps sigma1 constant

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::positive("sigma0", "N/m", "bristle stiffness"), s.sigma0);
    f(field::nonneg("sigma1", "N s/m", "bristle (micro-)damping"), s.sigma1);
    f(field::nonneg("sigma2", "N s/m", "viscous friction coefficient"), s.sigma2);
    f(field::positive("Fc", "N", "Coulomb (kinetic) friction level"), s.Fc);
    f(field::positive("Fs", "N", "stiction (breakaway) level, >= Fc"), s.Fs);
    f(field::positive("vs", "m/s", "Stribeck velocity"), s.vs);
    f(field::positive_or_inf("vd", "m/s", "velocity scale of the passive damping sigma1 exp(-(v/vd)^2); inf: constant sigma1"),
      s.vd);
  }

  ParamError validate() const noexcept {
    ParamError e = check_fields(*this);
    if (!e.ok()) return e;
    return require(Fs >= Fc, "Fs", "must be >= Fc", static_cast<double>(Fs));
  }
};

/// LuGre bristle model with one internal state z, the mean bristle deflection [m].
template <typename Scalar = double>
class LuGre {
 public:
  using scalar_type = Scalar;
  using Params = LuGreParams<Scalar>;
  static constexpr int nz = 1;
  using State = Vec<Scalar, nz>;
  static constexpr const char* name = "lugre";

  struct Partials {
    Mat<Scalar, nz> ddz_dz;
    Vec<Scalar, nz> ddz_dv;
    Eigen::Matrix<Scalar, 1, nz> dF_dz;
    Scalar dF_dv;
  };

  LuGre() = default;
  explicit LuGre(const Params& p) noexcept : p_(p) {}

  const Params& params() const noexcept { return p_; }
  ParamError validate() const noexcept { return p_.validate(); }

  /// Stribeck level of eq. (23): the steady friction magnitude without the viscous part.
  Scalar g(Scalar v) const noexcept {
    const Scalar r = v / p_.vs;
    return p_.Fc + (p_.Fs - p_.Fc) * exp_neg(r * r);
  }

  /// Damping coefficient of dz/dt; the exp(-(v/vd)^2) roll-off keeps the model passive
  /// (Canudas de Wit et al. 1995, sec. 3) when sigma1 is large.
  Scalar sigma1(Scalar v) const noexcept {
    if (!std::isfinite(p_.vd)) return p_.sigma1;  // vd = inf: exp(0)
    const Scalar r = v / p_.vd;
    return p_.sigma1 * exp_neg(r * r);
  }

  State dz(const State& z, Scalar v) const noexcept {
    using std::abs;
    State d;
    d(0) = v - p_.sigma0 * abs(v) * z(0) / g(v);
    return d;
  }

  /// Friction force (q and the applied force do not enter this model).
  Scalar force(const State& z, Scalar v, Scalar /*q*/ = Scalar(0), Scalar /*f_applied*/ = Scalar(0)) const noexcept {
    return p_.sigma0 * z(0) + sigma1(v) * dz(z, v)(0) + p_.sigma2 * v;
  }

  /// The force with dz/dt given instead of evaluated from z: what the simulator writes to the
  /// trace, with the integrator's interpolated rate at the output time. Evaluated from z, sigma1
  /// dz/dt would amplify z's relative error by about sigma0 |v| / g(v) (1e8 and more at speed on
  /// the motor's defaults); the interpolated rate carries only the solver's error (docs/friction.md).
  Scalar force_at_rate(const State& z, const State& dz, Scalar v) const noexcept {
    return p_.sigma0 * z(0) + sigma1(v) * dz(0) + p_.sigma2 * v;
  }

  /// At constant v, z settles at g(v) sign(v) / sigma0, so F = g(v) sign(v) + sigma2 v.
  Scalar steady_force(Scalar v) const noexcept { return g(v) * sign(v) + p_.sigma2 * v; }

  /// The size of z's range, Fs / sigma0 (the largest steady deflection): the simulator scales
  /// z's absolute tolerance by it, so that sigma0 z and sigma1 dz/dt, hence F, are as accurate as
  /// the mechanical states (a z error of atol would be a force error of sigma0 atol and more).
  State state_scale() const noexcept {
    State s;
    s(0) = p_.Fs / p_.sigma0;
    return s;
  }

  /// Steady bristle deflection at constant v.
  State steady_state(Scalar v) const noexcept {
    State z;
    z(0) = g(v) * sign(v) / p_.sigma0;
    return z;
  }

  /// Exact z after time h with v held constant: dz/dt is linear in z, z relaxes exponentially
  /// towards steady_state(v) at rate sigma0 |v| / g(v). Stable for any h, however stiff sigma0.
  /// Called with v at the midpoint of an interval, it is second order for time-varying v.
  State advance(const State& z, Scalar v, Scalar h) const noexcept {
    using std::abs;
    using std::exp;
    if (v == Scalar(0)) return z;
    const Scalar rate = p_.sigma0 * abs(v) / g(v);
    const State zs = steady_state(v);
    State out;
    out(0) = zs(0) + (z(0) - zs(0)) * exp(-rate * h);
    return out;
  }

  /// d|v|/dv is taken as 0 at v = 0, as everywhere in frictionctl for sign jumps.
  Partials partials(const State& z, Scalar v) const noexcept {
    using std::abs;
    const Scalar gv = g(v);
    const Scalar rg = v / p_.vs;
    const Scalar dg = -(p_.Fs - p_.Fc) * exp_neg(rg * rg) * Scalar(2) * v / (p_.vs * p_.vs);
    const Scalar s1 = sigma1(v);
    Scalar ds1 = Scalar(0);
    if (std::isfinite(p_.vd)) ds1 = -s1 * Scalar(2) * v / (p_.vd * p_.vd);
    const Scalar zdot = dz(z, v)(0);

    Partials P;
    P.ddz_dz(0, 0) = -p_.sigma0 * abs(v) / gv;
    P.ddz_dv(0) = Scalar(1) - p_.sigma0 * z(0) * (sign(v) / gv - abs(v) * dg / (gv * gv));
    P.dF_dz(0, 0) = p_.sigma0 + s1 * P.ddz_dz(0, 0);
    P.dF_dv = s1 * P.ddz_dv(0) + ds1 * zdot + p_.sigma2;
    return P;
  }

 private:
  Params p_{};
};

}  // namespace frictionctl
