// Super-twisting algorithm (Levant) on the sliding variable s = e' + c e:
//   u = -k1 |s|^(1/2) sign(s) + v,   v' = -k2 sign(s)
// A continuous second-order sliding-mode baseline; v is its integral state (nc = 1), protected by the
// conditional-integration anti-windup of saturation.hpp. Assumes a positive input gain.
#pragma once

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
  Scalar u_min = Scalar(-1e9);  ///< actuator lower limit
  Scalar u_max = Scalar(1e9);   ///< actuator upper limit
  bool anti_windup = true;      ///< conditional integration of v while saturated

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::positive("c", "1/s", "slope of the sliding variable s = de/dt + c e"), s.c);
    f(field::positive("k1", "-", "gain on |s|^(1/2) sign(s)"), s.k1);
    f(field::positive("k2", "-", "integral gain on sign(s)"), s.k2);
    f(field::real("u_min", "input unit", "actuator lower limit"), s.u_min);
    f(field::real("u_max", "input unit", "actuator upper limit, > u_min"), s.u_max);
    f(field::flag("anti_windup", "freeze the integral while saturated and winding up"), s.anti_windup);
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

  Output evaluate(Scalar, const CState& xc, const Measurement& y, Scalar r, Scalar dr, CState& dxc) const noexcept {
    Output out;
    out.s = surface(y, r, dr);
    out.u_unsat = proportional(out.s) + xc(0);
    out.u = saturate(out.u_unsat, p_.u_min, p_.u_max);
    out.saturated = out.u != out.u_unsat;
    const Scalar rate = -p_.k2 * sign(out.s);
    dxc(0) = p_.anti_windup && winds_up(out.u_unsat, p_.u_min, p_.u_max, rate) ? Scalar(0) : rate;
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
