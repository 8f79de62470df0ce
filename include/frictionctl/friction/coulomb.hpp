// Coulomb friction, eq. (1), with a viscous term, stiction and a Karnopp zero-velocity band.
//
//   sliding (|v| > dv):  F = Fc sign(v) + Fv v
//   at rest (|v| <= dv): F = clamp(f_applied, -Fs, Fs)
//
// Eq. (1) says nothing about v = 0, where Coulomb friction is set-valued. The stiction reading
// (friction balances the applied force up to the breakaway level Fs) is the one the chapter
// describes in words in section 2.1; the band of Karnopp (1985) makes it usable with a fixed step,
// where v is never exactly zero. With dv = 0 only v == 0 counts as rest.
#pragma once

#include <cmath>

#include "frictionctl/core/math.hpp"
#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"

namespace frictionctl {

template <typename Scalar = double>
struct CoulombParams {
  Scalar Fc = Scalar(1.0);  ///< kinetic (Coulomb) level [N]
  Scalar Fs = Scalar(1.5);  ///< breakaway (static) level [N], Fs >= Fc
  Scalar Fv = Scalar(0.0);  ///< viscous coefficient [N s/m]
  Scalar dv = Scalar(0.0);  ///< Karnopp band half-width [m/s]; |v| <= dv counts as rest

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::nonneg("Fc", "N", "kinetic (Coulomb) friction level"), s.Fc);
    f(field::nonneg("Fs", "N", "breakaway (static) friction level, >= Fc"), s.Fs);
    f(field::nonneg("Fv", "N s/m", "viscous friction coefficient"), s.Fv);
    f(field::nonneg("dv", "m/s", "Karnopp zero-velocity band: |v| <= dv counts as rest (0: only v = 0)"), s.dv);
  }

  ParamError validate() const noexcept {
    ParamError e = check_fields(*this);
    if (!e.ok()) return e;
    return require(Fs >= Fc, "Fs", "must be >= Fc", static_cast<double>(Fs));
  }
};

/// How a stiction model decides between sticking and sliding. `band` (the default, fixed-step
/// friendly): from the velocity, with the Karnopp band |v| <= dv as rest. The others are set by a
/// simulator that tracks the phases by events (a continuous CVODE or DOP853 loop with stick_slip =
/// "events" or "band-events"): `stick` holds the body (F cancels the applied force, smoothly, also
/// in a trial step past the breakaway level; the simulator ends the phase where |F_applied| = Fs),
/// `slide_positive` / `slide_negative` slide in that direction (F = +-Fc + Fv v, smooth whatever
/// the sign of v in a trial step), and `band_move` (band-events only) is the Karnopp band's
/// motion inside the band past the breakaway level (F = clamp(F_applied, -Fs, Fs) whatever v).
/// See docs/friction.md.
enum class StictionMode : signed char { band, stick, slide_positive, slide_negative, band_move };

/// Static Coulomb/stiction model (no internal state). Needs the applied force at rest.
template <typename Scalar = double>
class Coulomb {
 public:
  using scalar_type = Scalar;
  using Params = CoulombParams<Scalar>;
  static constexpr int nz = 0;
  using State = Vec<Scalar, nz>;
  static constexpr const char* name = "coulomb";

  struct Partials {
    Mat<Scalar, nz> ddz_dz;
    Vec<Scalar, nz> ddz_dv;
    Eigen::Matrix<Scalar, 1, nz> dF_dz;
    Scalar dF_dv;
  };

  Coulomb() = default;
  explicit Coulomb(const Params& p) noexcept : p_(p) {}

  const Params& params() const noexcept { return p_; }
  ParamError validate() const noexcept { return p_.validate(); }

  StictionMode mode() const noexcept { return mode_; }
  void set_mode(StictionMode m) noexcept { mode_ = m; }

  /// Whether the body counts as at rest: v in the band (v == 0 exactly when dv = 0) in `band`
  /// mode; in the event-tracked modes, whether the mode is `stick`.
  bool at_rest(Scalar v) const noexcept {
    using std::abs;
    if (mode_ != StictionMode::band) return mode_ == StictionMode::stick || mode_ == StictionMode::band_move;
    return abs(v) <= p_.dv;
  }

  /// Whether a body at velocity v under the non-friction force f_applied stays stuck.
  bool sticks(Scalar v, Scalar f_applied) const noexcept {
    using std::abs;
    if (mode_ == StictionMode::stick) return true;
    return at_rest(v) && abs(f_applied) <= p_.Fs;
  }

  /// Friction force opposing motion; at rest it cancels f_applied up to Fs, so a stuck body
  /// feels no net force. q does not enter this model.
  Scalar force(const State& /*z*/, Scalar v, Scalar /*q*/ = Scalar(0), Scalar f_applied = Scalar(0)) const noexcept {
    if (mode_ == StictionMode::stick) return f_applied;
    if (at_rest(v)) return clamp(f_applied, -p_.Fs, p_.Fs);  // band_move too
    if (mode_ == StictionMode::slide_positive) return p_.Fc + p_.Fv * v;
    if (mode_ == StictionMode::slide_negative) return -p_.Fc + p_.Fv * v;
    return sliding_force(v);
  }
  /// Stateless shorthand, same argument order as StickSlip's; no defaults, so that f_applied is
  /// never passed where q is expected.
  Scalar force(Scalar v, Scalar q, Scalar f_applied) const noexcept { return force(State(), v, q, f_applied); }

  /// Friction in steady sliding at constant v, v != 0 (the band is a numerical device and is
  /// ignored here); 0 at v = 0.
  Scalar steady_force(Scalar v) const noexcept { return sliding_force(v); }

  State dz(const State& /*z*/, Scalar /*v*/) const noexcept { return State(); }

  /// dF/dv: Fv while sliding, 0 in the rest band (there F follows f_applied, not v).
  Partials partials(const State& /*z*/, Scalar v) const noexcept {
    Partials P;
    P.dF_dv = at_rest(v) ? Scalar(0) : p_.Fv;
    return P;
  }

 private:
  Scalar sliding_force(Scalar v) const noexcept { return p_.Fc * sign(v) + p_.Fv * v; }

  Params p_{};
  StictionMode mode_ = StictionMode::band;
};

}  // namespace frictionctl
