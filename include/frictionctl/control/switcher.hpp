// Hands control from controller A to controller B at a set time t_switch (the chapter switches its
// controllers on at t = 50, 15 and 100).
//
// The controller state is [A's states, B's states]; only the active controller's states move. The
// simulator stops its integrator at switch_time() and calls on_switch() there, which starts B (a
// cascade's observers have been tracking the plant under A's input all along, so they are warm;
// other controllers start from their initial state) and, when `bumpless` is set, lets B set its integral states so that its output
// equals A's last applied output (possible for Cascade, Pid and SuperTwisting, not for the
// memoryless Twisting or Null). The sampled form does the same at the first sample at or after
// t_switch (to the nearest sample).
#pragma once

#include <type_traits>
#include <utility>

#include "frictionctl/control/sampled.hpp"
#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"

namespace frictionctl {

namespace detail {
template <typename C, typename = void>
struct has_track : std::false_type {};
template <typename C>
struct has_track<C, std::void_t<decltype(std::declval<const C&>().track(
                        std::declval<const typename C::CState&>(), std::declval<const typename C::Measurement&>(),
                        std::declval<typename C::scalar_type>(), std::declval<typename C::CState&>()))>>
    : std::true_type {};
}  // namespace detail

template <typename Scalar>
struct SwitcherParams {
  Scalar t_switch = Scalar(50);  ///< hand-over time [s]
  bool bumpless = true;          ///< B takes over at A's last output where it can

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::nonneg("t_switch", "s", "time at which the second controller takes over"), s.t_switch);
    f(field::flag("bumpless", "initialise the second controller so that u is continuous"), s.bumpless);
  }
  ParamError validate() const noexcept { return check_fields(*this); }
};

template <typename A, typename B>
struct SwitcherOutput {
  using Scalar = typename A::scalar_type;
  Scalar u = Scalar(0);
  Scalar u_unsat = Scalar(0);
  bool second = false;  ///< true once B is in control
  typename A::Output a{};  ///< A's output while it is active
  typename B::Output b{};  ///< B's output once it is active
};

template <typename A, typename B>
class Switcher : public SampledForm<Switcher<A, B>, typename A::scalar_type, A::ny, A::nc + B::nc,
                                    SwitcherOutput<A, B>> {
  static_assert(A::ny == B::ny, "both controllers must take the same measurement");
  static_assert(std::is_same_v<typename A::scalar_type, typename B::scalar_type>, "same scalar type");
  using Base = SampledForm<Switcher<A, B>, typename A::scalar_type, A::ny, A::nc + B::nc, SwitcherOutput<A, B>>;

 public:
  using Scalar = typename A::scalar_type;
  using scalar_type = Scalar;
  using Params = SwitcherParams<Scalar>;
  using Output = SwitcherOutput<A, B>;
  using First = A;
  using Second = B;
  static constexpr int ny = A::ny;
  static constexpr int nc = A::nc + B::nc;
  static constexpr int n_switch_times = 1;
  using Measurement = Vec<Scalar, ny>;
  using CState = Vec<Scalar, nc>;
  static constexpr const char* name = "switcher";
  static constexpr bool can_match_output = A::can_match_output;

  Switcher() = default;
  Switcher(const A& a, const B& b, const Params& p = Params{}) noexcept : a_(a), b_(b), p_(p) {}

  const Params& params() const noexcept { return p_; }
  const A& first() const noexcept { return a_; }
  const B& second() const noexcept { return b_; }
  ParamError validate() const noexcept {
    ParamError e = p_.validate();
    if (!e.ok()) return e;
    e = a_.validate();
    return e.ok() ? b_.validate() : e;
  }

  /// The instant the simulator must stop at and call on_switch().
  Scalar switch_time() const noexcept { return p_.t_switch; }
  /// Whether the hand-over can keep u continuous (B has an integral state to absorb the step).
  static constexpr bool bumpless_capable() noexcept { return B::can_match_output; }

  Output evaluate(Scalar t, const CState& xc, const Measurement& y, Scalar r, Scalar dr, CState& dxc) const noexcept {
    Output out;
    typename A::CState xa = xc.template head<A::nc>(), da;
    typename B::CState xb = xc.template tail<B::nc>(), db;
    if (t < p_.t_switch) {
      out.a = a_.evaluate(t, xa, y, r, dr, da);
      out.u = out.a.u;
      out.u_unsat = out.a.u_unsat;
      dxc.template head<A::nc>() = da;
      if constexpr (detail::has_track<B>::value) {
        b_.track(xb, y, out.u, db);  // warm up B's observers on the input A applies
        dxc.template tail<B::nc>() = db;
      } else {
        dxc.template tail<B::nc>().setZero();
      }
    } else {
      out.second = true;
      out.b = b_.evaluate(t, xb, y, r, dr, db);
      out.u = out.b.u;
      out.u_unsat = out.b.u_unsat;
      dxc.template head<A::nc>().setZero();
      dxc.template tail<B::nc>() = db;
    }
    return out;
  }

  /// Sampled form of one sample: the controller in charge takes its own discrete step (explicit,
  /// or implicit where it is configured so); while A drives, B tracks with an Euler step.
  Output discrete_step(Scalar t, CState& xc, const Measurement& y, Scalar r, Scalar dr, Scalar h) const noexcept {
    Output out;
    typename A::CState xa = xc.template head<A::nc>();
    typename B::CState xb = xc.template tail<B::nc>(), db;
    if (t < p_.t_switch) {
      out.a = a_.discrete_step(t, xa, y, r, dr, h);
      out.u = out.a.u;
      out.u_unsat = out.a.u_unsat;
      xc.template head<A::nc>() = xa;
      if constexpr (detail::has_track<B>::value) {
        b_.track(xb, y, out.u, db);
        xc.template tail<B::nc>() = xb + h * db;
      }
    } else {
      out.second = true;
      out.b = b_.discrete_step(t, xb, y, r, dr, h);
      out.u = out.b.u;
      out.u_unsat = out.b.u_unsat;
      xc.template tail<B::nc>() = xb;
    }
    return out;
  }

  CState initial_state(const Measurement& y0, Scalar r0) const noexcept {
    CState xc;
    xc.template head<A::nc>() = a_.initial_state(y0, r0);
    xc.template tail<B::nc>() = b_.initial_state(y0, r0);
    return xc;
  }

  /// Called by the simulator at t = switch_time(): starts B, bumplessly if asked. Returns true when
  /// B's first output equals A's last one.
  bool on_switch(Scalar t, CState& xc, const Measurement& y, Scalar r, Scalar dr) const noexcept {
    typename A::CState xa = xc.template head<A::nc>(), da;
    const Scalar u_prev = a_.evaluate(t, xa, y, r, dr, da).u;
    // Keep B's tracked observer states (see track()); restart from scratch only what cannot track.
    typename B::CState xb = xc.template tail<B::nc>();
    if constexpr (!detail::has_track<B>::value) xb = b_.initial_state(y, r);
    const bool matched = p_.bumpless && b_.match_output(xb, y, r, dr, u_prev);
    xc.template tail<B::nc>() = xb;
    return matched;
  }

  /// Lets a Switcher be the incoming controller of another one: matching goes through A.
  bool match_output(CState& xc, const Measurement& y, Scalar r, Scalar dr, Scalar u_target) const noexcept {
    typename A::CState xa = xc.template head<A::nc>();
    const bool ok = a_.match_output(xa, y, r, dr, u_target);
    xc.template head<A::nc>() = xa;
    return ok;
  }

  /// Sampled form: switches at the first sample within half a step of t_switch.
  Scalar step(const Measurement& y, Scalar r, Scalar dr, Scalar dt) noexcept {
    if (!switched_ && this->time() + dt / Scalar(2) >= p_.t_switch) {
      CState xc = this->state();
      const Scalar t_old = this->time();
      last_bumpless_ = on_switch(t_old, xc, y, r, dr);
      this->set_state(xc);
      this->set_time(p_.t_switch > t_old ? p_.t_switch : t_old);  // evaluate() must now pick B
      switched_ = true;
      const Scalar u = Base::step(y, r, dr, dt);
      this->set_time(t_old + dt);
      return u;
    }
    return Base::step(y, r, dr, dt);
  }

  void reset(const Measurement& y0, Scalar r0) noexcept {
    Base::reset(y0, r0);
    switched_ = false;
    last_bumpless_ = false;
  }

  /// Sampled form: whether the hand-over has happened, and whether it was bumpless.
  bool switched() const noexcept { return switched_; }
  bool last_switch_bumpless() const noexcept { return last_bumpless_; }

 private:
  A a_{};
  B b_{};
  Params p_{};
  bool switched_ = false;
  bool last_bumpless_ = false;
};

}  // namespace frictionctl
