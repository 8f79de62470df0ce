// Super-twisting algorithm (Levant) on the sliding variable s = e' + c e:
//   u = -k1 |s|^(1/2) sign(s) + v,   v' = -k2 sign(s)
// A continuous second-order sliding-mode baseline; v is its integral state (nc = 1), protected by the
// conditional-integration anti-windup of saturation.hpp. Assumes a positive input gain.
//
// Sampled, it can be discretised implicitly (Brogliato, Polyakov and Efimov 2020): with the
// nominal dynamics s' = c e' + g u over one sample h,
//   s_{k+1} = s_k + h (c e'_k + g u_k),  u_k = -k1 sig(s_{k+1})^(1/2) + v_{k+1},  v_{k+1} in v_k - h k2 Sgn(s_{k+1}),
// solved in closed form: inside |s_k + h c e'_k + h g v_k| <= h^2 g k2 the sample reaches s = 0 and
// u = v_{k+1} settles, instead of switching with sign(s) every sample.
#pragma once

#include <limits>

#include <cmath>

#include "frictionctl/control/sampled.hpp"
#include "frictionctl/control/saturation.hpp"
#include "frictionctl/core/math.hpp"
#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"

namespace frictionctl {

template <typename Scalar>
struct SuperTwistingParams {
  Scalar c = Scalar(1.0);       ///< slope of the sliding variable s = e' + c e [1/s]
  Scalar k1 = Scalar(3.0);      ///< gain on |s|^(1/2) sign(s)
  Scalar k2 = Scalar(2.0);      ///< integral gain on sign(s)
  Scalar u_min = -std::numeric_limits<Scalar>::infinity();  ///< actuator lower limit (-inf: none)
  Scalar u_max = std::numeric_limits<Scalar>::infinity();   ///< actuator upper limit (inf: none)
  bool anti_windup = true;      ///< conditional integration of v while saturated
  Scalar g = Scalar(1.0);       ///< nominal input gain of s' (the implicit form's model)
  bool implicit = false;        ///< sampled form: implicit discretisation of the sign terms

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::positive("c", "1/s", "slope of the sliding variable s = de/dt + c e"), s.c);
    f(field::positive("k1", "-", "gain on |s|^(1/2) sign(s)"), s.k1);
    f(field::positive("k2", "-", "integral gain on sign(s)"), s.k2);
    f(field::lower_limit("u_min", "input unit", "actuator lower limit; -inf: none"), s.u_min);
    f(field::upper_limit("u_max", "input unit", "actuator upper limit, > u_min; inf: none"), s.u_max);
    f(field::flag("anti_windup", "freeze the integral while saturated and winding up"), s.anti_windup);
    f(field::positive("g", "1/input unit", "nominal input gain of the sliding variable's derivative (implicit form)"), s.g);
    f(field::flag("implicit", "sampled form: solve the set-valued sign implicitly each sample (no numerical chattering)"),
      s.implicit);
  }

  ParamError validate() const noexcept {
    ParamError e = check_fields(*this);
    if (!e.ok()) return e;
    return require(u_max > u_min, "u_max", "must be > u_min", static_cast<double>(u_max));
  }
};

template <typename Scalar>
struct SuperTwistingOutput {
  Scalar u = Scalar(0);
  Scalar u_unsat = Scalar(0);
  Scalar s = Scalar(0);  ///< sliding variable
  bool saturated = false;
};

template <typename Scalar, int N = 2>
class SuperTwisting : public SampledForm<SuperTwisting<Scalar, N>, Scalar, N, 1, SuperTwistingOutput<Scalar>> {
  static_assert(N >= 2, "super-twisting on s = e' + c e needs y_0 and y_1");

 public:
  using scalar_type = Scalar;
  using Params = SuperTwistingParams<Scalar>;
  using Output = SuperTwistingOutput<Scalar>;
  static constexpr int ny = N;
  static constexpr int nc = 1;
  using Measurement = Vec<Scalar, ny>;
  using CState = Vec<Scalar, nc>;
  static constexpr const char* name = "super-twisting";
  static constexpr bool can_match_output = true;

  SuperTwisting() = default;
  explicit SuperTwisting(const Params& p) noexcept : p_(p) {}
  const Params& params() const noexcept { return p_; }
  ParamError validate() const noexcept { return p_.validate(); }

  Output evaluate(Scalar t, const CState& xc, const Measurement& y, Scalar r, Scalar dr, CState& dxc) const noexcept {
    return evaluate(t, xc, y, r, dr, dxc, LimitMode<Scalar>{});
  }
  /// The same under a limit mode fixed by a hybrid simulator (see LimitMode).
  Output evaluate(Scalar, const CState& xc, const Measurement& y, Scalar r, Scalar dr, CState& dxc,
                  const LimitMode<Scalar>& lm) const noexcept {
    Output out;
    out.s = surface(y, r, dr);
    out.u_unsat = proportional(out.s) + xc(0);
    out.u = limited(out.u_unsat, p_.u_min, p_.u_max, lm);
    out.saturated = is_saturated(out.u, out.u_unsat, lm);
    const Scalar rate = -p_.k2 * sign(out.s);
    if (lm.side == LimitSide::automatic)
      dxc(0) = p_.anti_windup && winds_up(out.u_unsat, p_.u_min, p_.u_max, rate) ? Scalar(0) : rate;
    else
      dxc(0) = p_.anti_windup ? rate * integration_factor(out.u_unsat, p_.u_min, p_.u_max, rate, lm) : rate;
    return out;
  }
  /// One sample: explicit (the law at the sample, Euler for v) or implicit (see the header comment).
  Output discrete_step(Scalar t, CState& xc, const Measurement& y, Scalar r, Scalar dr, Scalar h) const noexcept {
    using std::abs;
    using std::sqrt;
    if (!p_.implicit) return this->explicit_step(t, xc, y, r, dr, h);
    Output out;
    out.s = surface(y, r, dr);
    const Scalar gk1 = h * p_.g * p_.k1, gk2 = h * h * p_.g * p_.k2;
    const Scalar b = out.s + h * p_.c * (y(1) - dr) + h * p_.g * xc(0);
    Scalar v_next, u;
    if (abs(b) <= gk2) {  // s_{k+1} = 0 is reached: Sgn(0) takes the value that does it
      v_next = xc(0) - b / (h * p_.g);
      u = v_next;
    } else {
      const Scalar sg = sign(b);
      const Scalar rest = abs(b) - gk2;
      const Scalar q = Scalar(2) * rest / (gk1 + sqrt(gk1 * gk1 + Scalar(4) * rest));  // |s_{k+1}|^(1/2), stable form
      v_next = xc(0) - h * p_.k2 * sg;
      u = -p_.k1 * sg * q + v_next;
    }
    out.u_unsat = u;
    out.u = saturate(u, p_.u_min, p_.u_max);
    out.saturated = out.u != out.u_unsat;
    const Scalar rate = (v_next - xc(0)) / h;
    if (p_.anti_windup && winds_up(out.u_unsat, p_.u_min, p_.u_max, rate)) {
      out.u_unsat += xc(0) - v_next;  // the integral held: the law with the v it keeps
      out.u = saturate(out.u_unsat, p_.u_min, p_.u_max);
      out.saturated = out.u != out.u_unsat;
    } else {
      xc(0) = v_next;
    }
    return out;
  }
  CState initial_state(const Measurement&, Scalar) const noexcept { return CState::Zero(); }
  /// Sets v so that u = u_target; true when u_target is inside the limits.
  bool match_output(CState& xc, const Measurement& y, Scalar r, Scalar dr, Scalar u_target) const noexcept {
    xc(0) = u_target - proportional(surface(y, r, dr));
    return u_target >= p_.u_min && u_target <= p_.u_max;
  }

 private:
  Scalar surface(const Measurement& y, Scalar r, Scalar dr) const noexcept {
    return (y(1) - dr) + p_.c * (y(0) - r);
  }
  Scalar proportional(Scalar s) const noexcept {
    using std::abs;
    using std::sqrt;
    return -p_.k1 * sqrt(abs(s)) * sign(s);
  }

  Params p_{};
};

}  // namespace frictionctl
