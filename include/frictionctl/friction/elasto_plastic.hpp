// Elasto-plastic friction (Dupont, Hayward, Armstrong-Helouvry, Altpeter 2002): the LuGre bristle
// with a switch alpha(z, v) that keeps the bristle purely elastic below the break-away deflection.
//
//   dz/dt = v - alpha(z, v) |v| z / z_ss(v),   z_ss(v) = g(v) / sigma0
//   g(v)  = Fc + (Fs - Fc) exp(-(v/vs)^2)
//   F     = sigma0 z + sigma1 dz/dt + sigma2 v
//   alpha = 0                                              sign(z) != sign(v) or |z| <= z_ba
//         = (1 + sin(pi (|z| - (z_ss + z_ba)/2) / (z_ss - z_ba))) / 2      z_ba < |z| < z_ss
//         = 1                                              |z| >= z_ss
//
// Below z_ba the state moves with the body (dz/dt = v): a force whose bristle deflection stays
// under z_ba leaves no permanent displacement, which removes LuGre's drift under small
// oscillating forces (Dupont et al. 2002, sec. III). z_ba < Fc / sigma0 keeps z_ba below z_ss(v)
// at every velocity, as the paper requires.
#pragma once

#include <cmath>

#include "frictionctl/core/math.hpp"
#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"

namespace frictionctl {

/// Defaults: LuGre's typical stiff set (Canudas de Wit et al. 1995) and an elastic range of 90 %
/// of the smallest steady deflection Fc / sigma0.
template <typename Scalar = double>
struct ElastoPlasticParams {
  Scalar sigma0 = Scalar(1e5);                 ///< bristle stiffness [N/m]
  Scalar sigma1 = Scalar(316.22776601683796);  ///< bristle damping, sqrt(1e5) [N s/m]
  Scalar sigma2 = Scalar(0.4);                 ///< viscous coefficient [N s/m]
  Scalar Fc = Scalar(1.0);                     ///< Coulomb level [N]
  Scalar Fs = Scalar(1.5);                     ///< stiction level [N], Fs >= Fc
  Scalar vs = Scalar(1e-3);                    ///< Stribeck velocity [m/s]
  Scalar z_ba = Scalar(9e-6);                  ///< break-away deflection [m], < Fc / sigma0

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::positive("sigma0", "N/m", "bristle stiffness"), s.sigma0);
    f(field::nonneg("sigma1", "N s/m", "bristle (micro-)damping"), s.sigma1);
    f(field::nonneg("sigma2", "N s/m", "viscous friction coefficient"), s.sigma2);
    f(field::positive("Fc", "N", "Coulomb (kinetic) friction level"), s.Fc);
    f(field::positive("Fs", "N", "stiction (breakaway) level, >= Fc"), s.Fs);
    f(field::positive("vs", "m/s", "Stribeck velocity"), s.vs);
    f(field::nonneg("z_ba", "m", "break-away deflection: purely elastic below it, < Fc/sigma0"), s.z_ba);
  }

  ParamError validate() const noexcept {
    ParamError e = check_fields(*this);
    if (!e.ok()) return e;
    e = require(Fs >= Fc, "Fs", "must be >= Fc", static_cast<double>(Fs));
    if (!e.ok()) return e;
    if (!(z_ba < Fc / sigma0))
      return {"z_ba", "must be < Fc/sigma0 =", static_cast<double>(z_ba), static_cast<double>(Fc / sigma0)};
    return {};
  }
};

/// Elasto-plastic model: one internal state z, the mean bristle deflection [m].
template <typename Scalar = double>
class ElastoPlastic {
 public:
  using scalar_type = Scalar;
  using Params = ElastoPlasticParams<Scalar>;
  static constexpr int nz = 1;
  using State = Vec<Scalar, nz>;
  static constexpr const char* name = "elasto-plastic";

  struct Partials {
    Mat<Scalar, nz> ddz_dz;
    Vec<Scalar, nz> ddz_dv;
    Eigen::Matrix<Scalar, 1, nz> dF_dz;
    Scalar dF_dv;
  };

  ElastoPlastic() = default;
  explicit ElastoPlastic(const Params& p) noexcept : p_(p) {}

  const Params& params() const noexcept { return p_; }
  ParamError validate() const noexcept { return p_.validate(); }

  /// Stribeck level, as LuGre's g(v).
  Scalar g(Scalar v) const noexcept {
    const Scalar r = v / p_.vs;
    return p_.Fc + (p_.Fs - p_.Fc) * exp_neg(r * r);
  }

  /// Steady deflection magnitude z_ss(v) = g(v) / sigma0, where alpha reaches 1.
  Scalar z_ss(Scalar v) const noexcept { return g(v) / p_.sigma0; }

  /// The switch alpha(z, v) in [0, 1].
  Scalar alpha(Scalar z, Scalar v) const noexcept { return switch_of(z, v).a; }

  State dz(const State& z, Scalar v) const noexcept {
    using std::abs;
    State d;
    d(0) = v - alpha(z(0), v) * abs(v) * z(0) / z_ss(v);
    return d;
  }

  Scalar force(const State& z, Scalar v, Scalar /*q*/ = Scalar(0), Scalar /*f_applied*/ = Scalar(0)) const noexcept {
    return p_.sigma0 * z(0) + p_.sigma1 * dz(z, v)(0) + p_.sigma2 * v;
  }

  /// The force with dz/dt given instead of evaluated from z: what the simulator writes to the
  /// trace, with the integrator's interpolated rate at the output time. Evaluated from z, sigma1
  /// dz/dt would amplify z's relative error by about sigma0 |v| / g(v) (1e8 and more at speed on
  /// the motor's defaults); the interpolated rate carries only the solver's error (docs/friction.md).
  Scalar force_at_rate(const State& z, const State& dz, Scalar v) const noexcept {
    return p_.sigma0 * z(0) + p_.sigma1 * dz(0) + p_.sigma2 * v;
  }

  /// At constant v the state settles at z_ss(v) sign(v) (alpha = 1 there): LuGre's steady curve.
  Scalar steady_force(Scalar v) const noexcept { return g(v) * sign(v) + p_.sigma2 * v; }

  State steady_state(Scalar v) const noexcept {
    State z;
    z(0) = z_ss(v) * sign(v);
    return z;
  }

  /// z's range, Fs / sigma0 (see LuGre::state_scale).
  State state_scale() const noexcept {
    State s;
    s(0) = p_.Fs / p_.sigma0;
    return s;
  }

  /// z after time h with v held constant. With w = z sign(v) the state equation is autonomous,
  /// dw/dt = |v| phi(w), phi = 1 - alpha w / z_ss: solved exactly below z_ba (w grows linearly)
  /// and above z_ss (exponential approach, alpha = 1); across the transition band by
  /// exponential Rosenbrock-Euler sub-steps (second order, stable for any step since phi
  /// decreases), each moving w by at most 1/256 of the band and spanning at most four local
  /// relaxation times. Stable for any h.
  State advance(const State& z, Scalar v, Scalar h) const noexcept {
    using std::abs;
    using std::exp;
    State out = z;
    if (v == Scalar(0) || !(h > Scalar(0))) return out;
    const Scalar s = sign(v), av = abs(v), zs = z_ss(v), zb = p_.z_ba, band = zs - zb;
    Scalar w = z(0) * s, rem = h;
    if (w < zb) {  // elastic: alpha = 0 while w <= z_ba (also while z points against v)
      const Scalar tau = (zb - w) / av;
      if (tau >= rem) {
        out(0) = (w + av * rem) * s;
        return out;
      }
      w = zb;
      rem -= tau;
    }
    for (int it = 0; it < 4096 && w < zs && rem > Scalar(0); ++it) {
      if (zs - w <= Scalar(1e-6) * band) break;  // 1 - alpha = O(((zs - w)/band)^2): as alpha = 1
      const Sw a = switch_of(w, Scalar(1), zs);
      const Scalar phi = Scalar(1) - a.a * w / zs;
      const Scalar dphi = -(a.da_dz * w + a.a) / zs;  // < 0 in the band
      // A sub-step moves w by at most band/256 and spans at most four local relaxation times.
      Scalar hs = rem;
      if (phi > Scalar(0) && band / (Scalar(256) * av * phi) < hs) hs = band / (Scalar(256) * av * phi);
      if (Scalar(4) < -av * dphi * hs) hs = Scalar(4) / (-av * dphi);
      const Scalar x = av * dphi * hs;
      const Scalar e1 = abs(x) < Scalar(1e-8) ? Scalar(1) + x / Scalar(2) : (exp(x) - Scalar(1)) / x;  // (e^x - 1)/x
      w += av * phi * e1 * hs;
      if (w > zs) w = zs;
      rem -= hs;
    }
    if (rem > Scalar(0)) w = zs + (w - zs) * exp(-av * rem / zs);  // alpha = 1: linear in w
    out(0) = w * s;
    return out;
  }

  /// Exact derivatives of the piecewise law (alpha is C1 across z_ba and z_ss); d|v|/dv and the
  /// jump of alpha when sign(v) flips are taken as 0 at v = 0.
  Partials partials(const State& z, Scalar v) const noexcept {
    using std::abs;
    const Scalar zz = z(0), av = abs(v), sv = sign(v);
    const Scalar zs = z_ss(v);
    const Scalar rg = v / p_.vs;
    const Scalar dzs = -(p_.Fs - p_.Fc) * exp_neg(rg * rg) * Scalar(2) * v / (p_.vs * p_.vs) / p_.sigma0;
    const Sw a = switch_of(zz, v, zs);
    Partials P;
    P.ddz_dz(0, 0) = -av * (a.a + zz * a.da_dz) / zs;
    P.ddz_dv(0) = Scalar(1) - sv * a.a * zz / zs - av * zz * (a.da_dzs * dzs / zs - a.a * dzs / (zs * zs));
    P.dF_dz(0, 0) = p_.sigma0 + p_.sigma1 * P.ddz_dz(0, 0);
    P.dF_dv = p_.sigma1 * P.ddz_dv(0) + p_.sigma2;
    return P;
  }

 private:
  struct Sw {
    Scalar a = Scalar(0);       // alpha
    Scalar da_dz = Scalar(0);   // d alpha / dz
    Scalar da_dzs = Scalar(0);  // d alpha / d z_ss
  };

  Sw switch_of(Scalar z, Scalar v) const noexcept { return switch_of(z, v, z_ss(v)); }

  Sw switch_of(Scalar z, Scalar v, Scalar zs) const noexcept {
    using std::abs;
    using std::cos;
    using std::sin;
    constexpr Scalar pi = Scalar(3.14159265358979323846);
    Sw r;
    if (sign(z) != sign(v) || sign(v) == Scalar(0)) return r;
    const Scalar w = abs(z), zb = p_.z_ba;
    if (w <= zb) return r;
    if (w >= zs) {
      r.a = Scalar(1);
      return r;
    }
    const Scalar band = zs - zb;
    const Scalar u = (w - (zs + zb) / Scalar(2)) / band;
    r.a = (Scalar(1) + sin(pi * u)) / Scalar(2);
    const Scalar c = pi * cos(pi * u) / Scalar(2);
    r.da_dz = c / band * sign(z);
    r.da_dzs = c * (zb - w) / (band * band);
    return r;
  }

  Params p_{};
};

}  // namespace frictionctl
