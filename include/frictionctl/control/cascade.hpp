// The recursive IHOSMC cascade of Fig. 1 with one uncertainty observer per loop.
//
// Loop i (0-based here, i = 1..N in the chapter) regulates the chained state y_i of eq. (7) to r_i;
// its output (eq. 17) is the reference r_{i+1} of loop i+1, and the last loop drives the actuator.
// Only the outer loop receives the reference derivative dr. An inner loop's reference derivative is
// not measured; when its feed-forward weight ff_i > 0 it is estimated derivative-free from the
// outer loop's law, with y_i' ~ eta_hat_i + g_i y_{i+1} from the observer's model.
//
// Controller state (nc = 2N): [sigma_0 .. sigma_{N-1}, w_0 .. w_{N-1}], the integrals of eq. (12)
// and the observer states of eq. (16).
//
// Sampled with `implicit` set, each integral takes the implicit Euler step of its Hoelder integrand
// (after Acary and Brogliato 2010): sigma_{k+1} = sigma_k + h sig(e_{k+1})^(1/p), with e_{k+1} the
// error the nominal loop e' = -delta1 e - delta2 sigma reaches after the sample. The law at the
// sample is unchanged; the observers keep their Euler step.
//
// Model-based compensation: a caller that knows part of each loop's drift, f_i = a_i + (the rest)
// (an identified friction model's -F(v)/m in the velocity loop), passes `known` = a. The law then
// cancels a_i through the nominal gain, u_i = -(1/g_i) [a_i + eta_hat_i - ...], and the observer
// estimates only the rest, w_i' = -g_i u_i - a_i - eta_hat_i: the IHOSMC acts on the residual.
#pragma once

#include <limits>

#include "frictionctl/control/ihosmc.hpp"
#include "frictionctl/control/sampled.hpp"
#include "frictionctl/control/saturation.hpp"
#include "frictionctl/control/uncertainty_observer.hpp"
#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"

namespace frictionctl {

namespace detail {
/// A per-loop default: `outer` for loop 0, `inner` for loop 1, and `inner * step^(i-1)` for loop
/// i >= 2 (deeper loops must be faster than the loops they serve; see docs/control.md).
template <typename Scalar, int N>
Vec<Scalar, N> per_loop(double outer, double inner, double step = 1.0) noexcept {
  Vec<Scalar, N> v;
  double x = inner;
  for (int i = 0; i < N; ++i) {
    v(i) = static_cast<Scalar>(i == 0 ? outer : x);
    if (i >= 1) x *= step;
  }
  return v;
}
}  // namespace detail

template <typename Scalar, int N>
struct CascadeParams {
  static_assert(N >= 1, "a cascade has at least one loop");
  /// The chapter's gains for (18): delta1 = [25, 10], delta2 = [2.3, 1]. The chapter gives none for
  /// a third loop; each further loop is 10 times faster ([25, 10, 100]), which keeps the chain
  /// stable (for pure integrators, Routh needs delta1_2 > delta1_0).
  Vec<Scalar, N> delta1 = detail::per_loop<Scalar, N>(25.0, 10.0, 10.0);
  Vec<Scalar, N> delta2 = detail::per_loop<Scalar, N>(2.3, 1.0, 10.0);
  Vec<Scalar, N> lambda = detail::per_loop<Scalar, N>(5.0, 5.0);  ///< observer bandwidths [1/s]
  Vec<Scalar, N> g = Vec<Scalar, N>::Ones();                          ///< nominal input gains
  Vec<Scalar, N> p = Vec<Scalar, N>::Constant(Scalar(2));             ///< integrand exponent 1/p
  Vec<Scalar, N> ff = detail::per_loop<Scalar, N>(1.0, 0.0);       ///< feed-forward weights
  Scalar u_min = -std::numeric_limits<Scalar>::infinity();  ///< actuator lower limit (-inf: none)
  Scalar u_max = std::numeric_limits<Scalar>::infinity();   ///< actuator upper limit (inf: none)
  bool observer = true;         ///< false: eta_hat = 0 (plain IHOSMC, eq. 13 without f)
  bool anti_windup = true;      ///< conditional integration of sigma while saturated
  bool implicit = false;        ///< sampled form: implicit step of the Hoelder integrals

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::positive("delta1", "-", "proportional gain per loop, > delta2"), s.delta1);
    f(field::positive("delta2", "-", "gain on the integral of sig(e, 1/p) per loop"), s.delta2);
    f(field::positive("lambda", "1/s", "observer bandwidth per loop, below the dominant open-loop frequency"),
      s.lambda);
    f(field::real("g", "-", "nominal input gain per loop, nonzero"), s.g);
    f(field::above("p", "-", "integrand exponent is 1/p, per loop", 1.0), s.p);
    f(field::closed("ff", "-", "reference-derivative feed-forward weight per loop", 0.0, 1.0), s.ff);
    f(field::lower_limit("u_min", "input unit", "actuator lower limit; -inf: none"), s.u_min);
    f(field::upper_limit("u_max", "input unit", "actuator upper limit, > u_min; inf: none"), s.u_max);
    f(field::flag("observer", "use the uncertainty observer of eq. (16)"), s.observer);
    f(field::flag("anti_windup", "freeze integrals that would wind up while saturated"), s.anti_windup);
    f(field::flag("implicit", "sampled form: implicit Euler step of the integrals' Hoelder term"), s.implicit);
  }

  ParamError validate() const noexcept {
    ParamError e = check_fields(*this);
    if (!e.ok()) return e;
    for (int i = 0; i < N; ++i) {
      if (!(delta1(i) > delta2(i))) return {"delta1", "must be > delta2", static_cast<double>(delta1(i)),
                                            static_cast<double>(delta2(i)), i};
      if (g(i) == Scalar(0)) return {"g", "must be nonzero", 0.0, std::numeric_limits<double>::quiet_NaN(), i};
    }
    return require(u_max > u_min, "u_max", "must be > u_min", static_cast<double>(u_max));
  }
};

template <typename Scalar, int N>
struct CascadeOutput {
  Scalar u = Scalar(0);        ///< saturated input (what the actuator gets)
  Scalar u_unsat = Scalar(0);  ///< the last loop's law before saturation
  Vec<Scalar, N> ref = Vec<Scalar, N>::Zero();  ///< r_i per loop (r_0 is the user's reference)
  Vec<Scalar, N> err = Vec<Scalar, N>::Zero();  ///< e_i = y_i - r_i
  Vec<Scalar, N> eta = Vec<Scalar, N>::Zero();  ///< observer estimates eta_hat_i
  bool saturated = false;
};

template <typename Scalar, int N>
class Cascade : public SampledForm<Cascade<Scalar, N>, Scalar, N, 2 * N, CascadeOutput<Scalar, N>> {
 public:
  using scalar_type = Scalar;
  using Params = CascadeParams<Scalar, N>;
  using Output = CascadeOutput<Scalar, N>;
  static constexpr int loops = N;
  static constexpr int ny = N;
  static constexpr int nc = 2 * N;
  using Measurement = Vec<Scalar, ny>;
  using CState = Vec<Scalar, nc>;
  static constexpr const char* name = "ihosmc-cascade";
  static constexpr bool can_match_output = true;

  Cascade() noexcept { configure(); }
  explicit Cascade(const Params& p) noexcept : p_(p) { configure(); }

  const Params& params() const noexcept { return p_; }
  ParamError validate() const noexcept { return p_.validate(); }

  using Known = Vec<Scalar, N>;

  /// Continuous form: the applied input and the controller-state derivative dxc.
  Output evaluate(Scalar t, const CState& xc, const Measurement& y, Scalar r, Scalar dr, CState& dxc) const noexcept {
    return evaluate(t, xc, y, r, dr, dxc, Known::Zero());
  }
  /// The same with known parts `known` of the loops' drifts (model-based compensation).
  Output evaluate(Scalar t, const CState& xc, const Measurement& y, Scalar r, Scalar dr, CState& dxc,
                  const Known& known) const noexcept {
    return evaluate(t, xc, y, r, dr, dxc, known, LimitMode<Scalar>{});
  }
  /// The same under a limit mode fixed by a hybrid simulator (see LimitMode). DX: CState, or a
  /// map of nc scalars (a runtime-composed loop writes the rates in place).
  template <typename DX>
  Output evaluate(Scalar /*t*/, const CState& xc, const Measurement& y, Scalar r, Scalar dr, DX& dxc,
                  const Known& known, const LimitMode<Scalar>& lm) const noexcept {
    Output out;
    Scalar ri = r, dri = dr;
    for (int i = 0; i < N; ++i) {
      const IhosmcLoop<Scalar>& L = loop_[i];
      const Scalar e = y(i) - ri;
      const Scalar eta = p_.observer ? obs_[i].estimate(xc(N + i), y(i)) : Scalar(0);
      const Scalar drift = eta + known(i);
      dxc(i) = L.sigma_rate(e);
      const Scalar v = L.control(drift, e, xc(i), dri);
      out.ref(i) = ri;
      out.err(i) = e;
      out.eta(i) = eta;
      if (i + 1 < N) {
        // Only formed when used: it would chain each loop's sqrt/pow onto the next one's.
        if (loop_[i + 1].ff != Scalar(0)) {
          const Scalar ydot_hat = drift + p_.g(i) * y(i + 1);
          dri = -L.inv_g * (L.delta1 * (ydot_hat - dri) + L.delta2 * dxc(i));
        }
        // a virtual loop's applied input is the measured next state
        dxc(N + i) = p_.observer ? obs_[i].dw(xc(N + i), y(i), y(i + 1)) - known(i) : Scalar(0);
        ri = v;
      } else {
        out.u_unsat = v;
      }
    }
    out.u = limited(out.u_unsat, p_.u_min, p_.u_max, lm);
    out.saturated = is_saturated(out.u, out.u_unsat, lm);
    dxc(2 * N - 1) = p_.observer ? obs_[N - 1].dw(xc(2 * N - 1), y(N - 1), out.u) - known(N - 1) : Scalar(0);
    if (p_.anti_windup && lm.side == LimitSide::automatic && out.saturated) {
      for (int i = 0; i < N; ++i)
        if (winds_up(out.u_unsat, p_.u_min, p_.u_max, du_dsigma_(i) * dxc(i))) dxc(i) = Scalar(0);
    } else if (p_.anti_windup && out.saturated) {
      for (int i = 0; i < N; ++i)
        dxc(i) *= integration_factor(out.u_unsat, p_.u_min, p_.u_max, du_dsigma_(i) * dxc(i), lm);
    }
    return out;
  }

  /// One sample: explicit Euler for every state, or (implicit) the integrals' implicit step.
  Output discrete_step(Scalar t, CState& xc, const Measurement& y, Scalar r, Scalar dr, Scalar h) const noexcept {
    return discrete_step(t, xc, y, r, dr, h, Known::Zero());
  }
  Output discrete_step(Scalar t, CState& xc, const Measurement& y, Scalar r, Scalar dr, Scalar h,
                       const Known& known) const noexcept {
    CState dxc;
    const Output out = evaluate(t, xc, y, r, dr, dxc, known);
    if (!p_.implicit) {
      xc += h * dxc;
      return out;
    }
    for (int i = 0; i < N; ++i) {
      const Scalar rate = loop_[i].sigma_rate(loop_[i].implicit_error(out.err(i), xc(i), h));
      const bool hold = p_.anti_windup && out.saturated && winds_up(out.u_unsat, p_.u_min, p_.u_max, du_dsigma_(i) * rate);
      dxc(i) = hold ? Scalar(0) : rate;
    }
    xc += h * dxc;
    return out;
  }

  /// While another controller drives the plant (before a hand-over): the observers keep estimating
  /// eta_i from the input the plant really gets (u_applied for the last loop, the measured next state
  /// for the others), so they are warm when this controller takes over; the integrals stay put.
  void track(const CState& xc, const Measurement& y, Scalar u_applied, CState& dxc) const noexcept {
    track(xc, y, u_applied, dxc, Known::Zero());
  }
  template <typename DX>
  void track(const CState& xc, const Measurement& y, Scalar u_applied, DX& dxc, const Known& known) const noexcept {
    for (int i = 0; i < N; ++i) {
      dxc(i) = Scalar(0);
      const Scalar ui = i + 1 < N ? y(i + 1) : u_applied;
      dxc(N + i) = p_.observer ? obs_[i].dw(xc(N + i), y(i), ui) - known(i) : Scalar(0);
    }
  }

  /// Integrals at zero, observers started at eta_hat = 0.
  CState initial_state(const Measurement& y0, Scalar /*r0*/) const noexcept {
    CState xc = CState::Zero();
    if (p_.observer)
      for (int i = 0; i < N; ++i) xc(N + i) = obs_[i].state_for(Scalar(0), y0(i));
    return xc;
  }

  /// Bumpless hand-over: keeps the observers, sets each virtual reference to the measured next state
  /// (inner errors zero) and the last integral so the output equals u_target. Returns true when the
  /// applied output then equals u_target (false if u_target lies outside the limits).
  bool match_output(CState& xc, const Measurement& y, Scalar r, Scalar dr, Scalar u_target) const noexcept {
    return match_output(xc, y, r, dr, u_target, Known::Zero());
  }
  bool match_output(CState& xc, const Measurement& y, Scalar r, Scalar dr, Scalar u_target,
                    const Known& known) const noexcept {
    Scalar ri = r, dri = dr;
    for (int i = 0; i < N; ++i) {
      const IhosmcLoop<Scalar>& L = loop_[i];
      const Scalar e = y(i) - ri;
      const Scalar eta = (p_.observer ? obs_[i].estimate(xc(N + i), y(i)) : Scalar(0)) + known(i);
      const Scalar target = i + 1 < N ? y(i + 1) : u_target;
      xc(i) = L.sigma_for(target, eta, e, dri);
      if (i + 1 < N) {
        if (loop_[i + 1].ff != Scalar(0)) {
          const Scalar ydot_hat = eta + p_.g(i) * y(i + 1);
          dri = -L.inv_g * (L.delta1 * (ydot_hat - dri) + L.delta2 * L.sigma_rate(e));
        }
        ri = target;
      }
    }
    return u_target >= p_.u_min && u_target <= p_.u_max;
  }

 private:
  void configure() noexcept {
    for (int i = 0; i < N; ++i) {
      loop_[i] = {p_.delta1(i), p_.delta2(i), Scalar(1) / p_.g(i), Scalar(1) / p_.p(i), p_.ff(i)};
      obs_[i] = {p_.lambda(i), p_.g(i)};
    }
    // d u / d sigma_i through the proportional terms of the loops below i: its sign tells which way
    // integrating sigma_i moves the actuator command (used by the anti-windup rule).
    Scalar k = Scalar(1);
    for (int i = N - 1; i >= 0; --i) {
      du_dsigma_(i) = -loop_[i].delta2 * loop_[i].inv_g * k;
      k *= loop_[i].delta1 * loop_[i].inv_g;
    }
  }

  Params p_{};
  IhosmcLoop<Scalar> loop_[N]{};
  UncertaintyObserver<Scalar> obs_[N]{};
  Vec<Scalar, N> du_dsigma_ = Vec<Scalar, N>::Zero();
};

/// A single IHOSMC loop with its observer (y' = f + g u).
template <typename Scalar = double>
using Ihosmc = Cascade<Scalar, 1>;
template <typename Scalar = double>
using Cascade2 = Cascade<Scalar, 2>;
template <typename Scalar = double>
using Cascade3 = Cascade<Scalar, 3>;

}  // namespace frictionctl
