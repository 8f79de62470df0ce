// Twisting controller, the first-generation second-order sliding-mode baseline the chapter runs
// before IHOSMC in its pendulum example (section 4.2):
//   u = -r1 sign(e) - r2 sign(e'),  e = y_0 - r,  e' = y_1 - dr,  r1 > r2 > 0.
// Memoryless (nc = 0); it assumes the input enters y_1' with a positive gain.
#pragma once

#include "frictionctl/control/sampled.hpp"
#include "frictionctl/control/saturation.hpp"
#include "frictionctl/core/math.hpp"
#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"

namespace frictionctl {

template <typename Scalar>
struct TwistingParams {
  Scalar r1 = Scalar(2.0);      ///< gain on sign(e), > r2
  Scalar r2 = Scalar(1.0);      ///< gain on sign(e')
  Scalar u_min = Scalar(-1e9);  ///< actuator lower limit
  Scalar u_max = Scalar(1e9);   ///< actuator upper limit

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::positive("r1", "input unit", "gain on sign(e), > r2"), s.r1);
    f(field::positive("r2", "input unit", "gain on sign(de/dt)"), s.r2);
    f(field::real("u_min", "input unit", "actuator lower limit"), s.u_min);
    f(field::real("u_max", "input unit", "actuator upper limit, > u_min"), s.u_max);
  }

  ParamError validate() const noexcept {
    ParamError e = check_fields(*this);
    if (!e.ok()) return e;
    if (!(r1 > r2)) return {"r1", "must be > r2", static_cast<double>(r1), static_cast<double>(r2)};
    return require(u_max > u_min, "u_max", "must be > u_min", static_cast<double>(u_max));
  }
};

template <typename Scalar>
struct TwistingOutput {
  Scalar u = Scalar(0);
  Scalar u_unsat = Scalar(0);
  Scalar err = Scalar(0);   ///< e
  Scalar derr = Scalar(0);  ///< e'
};

template <typename Scalar, int N = 2>
class Twisting : public SampledForm<Twisting<Scalar, N>, Scalar, N, 0, TwistingOutput<Scalar>> {
  static_assert(N >= 2, "twisting needs y_0 and its derivative y_1");

 public:
  using scalar_type = Scalar;
  using Params = TwistingParams<Scalar>;
  using Output = TwistingOutput<Scalar>;
  static constexpr int ny = N;
  static constexpr int nc = 0;
  using Measurement = Vec<Scalar, ny>;
  using CState = Vec<Scalar, nc>;
  static constexpr const char* name = "twisting";
  static constexpr bool can_match_output = false;

  Twisting() = default;
  explicit Twisting(const Params& p) noexcept : p_(p) {}
  const Params& params() const noexcept { return p_; }
  ParamError validate() const noexcept { return p_.validate(); }

  Output evaluate(Scalar, const CState&, const Measurement& y, Scalar r, Scalar dr, CState&) const noexcept {
    Output out;
    out.err = y(0) - r;
    out.derr = y(1) - dr;
    out.u_unsat = -p_.r1 * sign(out.err) - p_.r2 * sign(out.derr);
    out.u = saturate(out.u_unsat, p_.u_min, p_.u_max);
    return out;
  }
  CState initial_state(const Measurement&, Scalar) const noexcept { return CState(); }
  /// Memoryless and discontinuous: nothing to set; true only if the law already gives u_target.
  bool match_output(CState& xc, const Measurement& y, Scalar r, Scalar dr, Scalar u_target) const noexcept {
    CState d;
    return evaluate(Scalar(0), xc, y, r, dr, d).u == u_target;
  }

 private:
  Params p_{};
};

}  // namespace frictionctl
