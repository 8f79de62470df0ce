// PID baseline on e = y_0 - r with the derivative taken from the measured y_1 - dr (no numerical
// differentiation):  u = -(kp e + ki z + kd e'),  z' = e.
// The integral z is protected by the conditional-integration anti-windup of saturation.hpp.
// Assumes a positive input gain.
#pragma once

#include <limits>

#include "frictionctl/control/sampled.hpp"
#include "frictionctl/control/saturation.hpp"
#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"

namespace frictionctl {

template <typename Scalar>
struct PidParams {
  Scalar kp = Scalar(25.0);     ///< proportional gain
  Scalar ki = Scalar(10.0);     ///< integral gain
  Scalar kd = Scalar(10.0);     ///< derivative gain
  Scalar u_min = -std::numeric_limits<Scalar>::infinity();  ///< actuator lower limit (-inf: none)
  Scalar u_max = std::numeric_limits<Scalar>::infinity();   ///< actuator upper limit (inf: none)
  bool anti_windup = true;      ///< conditional integration while saturated

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::nonneg("kp", "-", "proportional gain"), s.kp);
    f(field::nonneg("ki", "1/s", "integral gain"), s.ki);
    f(field::nonneg("kd", "s", "derivative gain (on the measured y_1 - dr)"), s.kd);
    f(field::lower_limit("u_min", "input unit", "actuator lower limit; -inf: none"), s.u_min);
    f(field::upper_limit("u_max", "input unit", "actuator upper limit, > u_min; inf: none"), s.u_max);
    f(field::flag("anti_windup", "freeze the integral while saturated and winding up"), s.anti_windup);
  }

  ParamError validate() const noexcept {
    ParamError e = check_fields(*this);
    if (!e.ok()) return e;
    return require(u_max > u_min, "u_max", "must be > u_min", static_cast<double>(u_max));
  }
};

template <typename Scalar>
struct PidOutput {
  Scalar u = Scalar(0);
  Scalar u_unsat = Scalar(0);
  Scalar err = Scalar(0);
  Scalar derr = Scalar(0);
  bool saturated = false;
};

template <typename Scalar, int N = 2>
class Pid : public SampledForm<Pid<Scalar, N>, Scalar, N, 1, PidOutput<Scalar>> {
  static_assert(N >= 2, "PID takes its derivative from the measured y_1");

 public:
  using scalar_type = Scalar;
  using Params = PidParams<Scalar>;
  using Output = PidOutput<Scalar>;
  static constexpr int ny = N;
  static constexpr int nc = 1;
  using Measurement = Vec<Scalar, ny>;
  using CState = Vec<Scalar, nc>;
  static constexpr const char* name = "pid";
  static constexpr bool can_match_output = true;

  Pid() = default;
  explicit Pid(const Params& p) noexcept : p_(p) {}
  const Params& params() const noexcept { return p_; }
  ParamError validate() const noexcept { return p_.validate(); }

  Output evaluate(Scalar t, const CState& xc, const Measurement& y, Scalar r, Scalar dr, CState& dxc) const noexcept {
    return evaluate(t, xc, y, r, dr, dxc, LimitMode<Scalar>{});
  }
  /// The same under a limit mode fixed by a hybrid simulator (see LimitMode).
  Output evaluate(Scalar, const CState& xc, const Measurement& y, Scalar r, Scalar dr, CState& dxc,
                  const LimitMode<Scalar>& lm) const noexcept {
    Output out;
    out.err = y(0) - r;
    out.derr = y(1) - dr;
    out.u_unsat = -(p_.kp * out.err + p_.ki * xc(0) + p_.kd * out.derr);
    out.u = limited(out.u_unsat, p_.u_min, p_.u_max, lm);
    out.saturated = is_saturated(out.u, out.u_unsat, lm);
    if (lm.side == LimitSide::automatic) {
      const bool freeze = p_.anti_windup && winds_up(out.u_unsat, p_.u_min, p_.u_max, -p_.ki * out.err);
      dxc(0) = freeze ? Scalar(0) : out.err;
    } else {
      dxc(0) = p_.anti_windup ? out.err * integration_factor(out.u_unsat, p_.u_min, p_.u_max, -p_.ki * out.err, lm)
                              : out.err;
    }
    return out;
  }
  CState initial_state(const Measurement&, Scalar) const noexcept { return CState::Zero(); }
  /// Sets the integral so that u = u_target; impossible without integral action (ki = 0).
  bool match_output(CState& xc, const Measurement& y, Scalar r, Scalar dr, Scalar u_target) const noexcept {
    if (p_.ki == Scalar(0)) return false;
    xc(0) = -(u_target + p_.kp * (y(0) - r) + p_.kd * (y(1) - dr)) / p_.ki;
    return u_target >= p_.u_min && u_target <= p_.u_max;
  }

 private:
  Params p_{};
};

}  // namespace frictionctl
