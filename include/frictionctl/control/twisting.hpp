// Twisting controller, the first-generation second-order sliding-mode baseline the chapter runs
// before IHOSMC in its pendulum example (section 4.2):
//   u = -r1 sign(e) - r2 sign(e'),  e = y_0 - r,  e' = y_1 - dr,  r1 > r2 > 0.
// Memoryless (nc = 0); it assumes the input enters y_1' with a positive gain.
//
// Sampled, it can be discretised implicitly (Acary and Brogliato 2010; Huber, Acary, Brogliato and
// Plestan 2016): with the nominal error dynamics e'' = g u over one sample h, u_k is chosen in
//   u_k in -r1 Sgn(e_{k+1}) - r2 Sgn(e'_{k+1}),  e'_{k+1} = e'_k + h g u_k,  e_{k+1} = e_k + h e'_{k+1},
// with the set-valued Sgn(0) = [-1, 1], solved exactly (a finite case analysis). Near rest the
// solution puts e_{k+1} = 0 (or e'_{k+1} = 0) with u inside the gains: u = -(e + h e')/(h^2 g), a
// continuous, linear function of the state instead of a switch between +-(r1 +- r2). That linear
// law keeps the sampled loop stable only while the true gain is below twice the nominal g.
#pragma once

#include <limits>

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
  Scalar u_min = -std::numeric_limits<Scalar>::infinity();  ///< actuator lower limit (-inf: none)
  Scalar u_max = std::numeric_limits<Scalar>::infinity();   ///< actuator upper limit (inf: none)
  Scalar g = Scalar(1.0);       ///< nominal input gain of e'' (the implicit form's model)
  bool implicit = false;        ///< sampled form: implicit discretisation of the sign terms

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::positive("r1", "input unit", "gain on sign(e), > r2"), s.r1);
    f(field::positive("r2", "input unit", "gain on sign(de/dt)"), s.r2);
    f(field::lower_limit("u_min", "input unit", "actuator lower limit; -inf: none"), s.u_min);
    f(field::upper_limit("u_max", "input unit", "actuator upper limit, > u_min; inf: none"), s.u_max);
    f(field::positive("g", "1/input unit", "nominal input gain of the error's second derivative (implicit form)"), s.g);
    f(field::flag("implicit", "sampled form: solve the set-valued sign implicitly each sample (no numerical chattering)"),
      s.implicit);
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
  /// One sample: explicit (the law at the sample) or implicit (see the header comment).
  Output discrete_step(Scalar t, CState& xc, const Measurement& y, Scalar r, Scalar dr, Scalar h) const noexcept {
    if (!p_.implicit) return this->explicit_step(t, xc, y, r, dr, h);
    Output out;
    out.err = y(0) - r;
    out.derr = y(1) - dr;
    out.u_unsat = implicit_input(out.err, out.derr, h);
    out.u = saturate(out.u_unsat, p_.u_min, p_.u_max);
    return out;
  }
  /// The solution u of the implicit twisting inclusion at error e, e' and sample time h.
  Scalar implicit_input(Scalar e, Scalar de, Scalar h) const noexcept {
    using std::abs;
    const Scalar g = p_.g, r1 = p_.r1, r2 = p_.r2;
    const Scalar a = e + h * de;  // e_{k+1} = a + h^2 g u, e'_{k+1} = de + h g u
    auto e1 = [&](Scalar u) { return a + h * h * g * u; };
    auto e2 = [&](Scalar u) { return de + h * g * u; };
    const Scalar s[2] = {Scalar(1), Scalar(-1)};
    for (Scalar s1 : s)  // both signs strict
      for (Scalar s2 : s) {
        const Scalar u = -r1 * s1 - r2 * s2;
        if (s1 * e1(u) > Scalar(0) && s2 * e2(u) > Scalar(0)) return u;
      }
    for (Scalar s2 : s) {  // e_{k+1} = 0 reached, e'_{k+1} strict
      const Scalar u = -a / (h * h * g);
      if (s2 * e2(u) > Scalar(0) && abs(u + r2 * s2) <= r1) return u;
    }
    for (Scalar s1 : s) {  // e'_{k+1} = 0 reached, e_{k+1} strict
      const Scalar u = -de / (h * g);
      if (s1 * e1(u) > Scalar(0) && abs(u + r1 * s1) <= r2) return u;
    }
    // both reached (a = h e'): u = -e'/(h g), within the whole range the inclusion admits
    return clamp(-de / (h * g), -(r1 + r2), r1 + r2);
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
