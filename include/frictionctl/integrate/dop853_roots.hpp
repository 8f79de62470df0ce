// Root finding on DOP853's (or DOPRI5's) dense output: the transitions of a hybrid system (a stick phase that
// ends, an actuator limit reached) located inside the step that crosses them.
//
// After every accepted step the caller compares root functions g(t, x) at the step's end with
// their values at its start. Only falling crossings count (from > 0 to <= 0, as CVODE's roots with
// direction -1), and a function that starts a step at exactly 0 is masked until it leaves 0: a
// mode that begins on its own boundary does not end at once. The earliest crossing is bracketed
// with the Illinois variant of regula falsi on the step's interpolant (order 7, DOPRI5's 4), to
// 100 eps (|t| + |h|) as CVODE's root finder does (Hindmarsh et al., cvRootfind). The root
// reported is the upper end of the final bracket, where the crossing function is already <= 0;
// resume() looks for the next crossing in the rest of the same step, for a caller that goes on.
//
// The ends of a step alone miss a function that falls and rises again within it. That happens
// where the state hardly moves and the step grows long while a root function moves with time
// (a stuck body whose applied force follows a reference signal: the state's error estimate is
// 0 and the step reaches seconds). set_max_gap(T) checks the functions at least every T along
// the step's interpolant as well, so that a crossing is found wherever the function stays on
// its other side for longer than T (the loop runner sets T to the output spacing).
//
// Fixed-size buffers (MaxRoots functions): nothing is allocated, nothing is thrown here.
#pragma once

#include <array>
#include <cmath>
#include <limits>

namespace frictionctl {

template <typename State, int MaxRoots>
class Dop853Roots {
 public:
  using Scalar = typename State::Scalar;
  static_assert(MaxRoots > 0, "at least one root function");

  /// n root functions, 0 <= n <= MaxRoots (the caller checks; more are ignored).
  explicit Dop853Roots(int n) noexcept : n_(n < 0 ? 0 : (n > MaxRoots ? MaxRoots : n)) {}

  int size() const noexcept { return n_; }

  /// Check the functions at least every `gap` along a step (> 0; inf, the default: the step's ends only).
  void set_max_gap(Scalar gap) noexcept { max_gap_ = gap > Scalar(0) ? gap : std::numeric_limits<Scalar>::infinity(); }

  /// The functions' values at a (re)start (t, x): the reference of the next step.
  /// g(t, x, Scalar* out) writes size() values.
  template <typename G>
  void start(Scalar t, const State& x, G&& g) {
    x_ = x;  // sized like the state (Dop853::interpolate writes into a state of the right size)
    if (n_ > 0) g(t, x, lo_.data());
  }

  /// After an accepted step of `ode` (a Dop853, a Dopri5 or a Rodas4): whether a function fell to <= 0 within it.
  /// Then t(), state() and found(i) describe the earliest crossing; the caller either restarts
  /// there (and calls start()) or carries on, calling resume() for the crossings later in the same
  /// step. Without a crossing the values at the step's end become the next step's reference.
  template <typename Ode, typename G>
  bool check(Ode& ode, G&& g) {
    if (n_ == 0) return false;
    g(ode.t(), ode.state(), end_.data());
    return search(ode, g, ode.t_old(), lo_);
  }

  /// After a crossing the caller did not restart on: the next crossing in the rest of the same
  /// step, after t() (the functions that crossed at t() are masked there, being <= 0), as check().
  template <typename Ode, typename G>
  bool resume(Ode& ode, G&& g) {
    if (n_ == 0) return false;
    const std::array<Scalar, MaxRoots> ga = at_;
    return search(ode, g, t_, ga);
  }

  Scalar t() const noexcept { return t_; }             ///< where the earliest crossing is
  const State& state() const noexcept { return x_; }   ///< the interpolated state there
  bool found(int i) const noexcept { return i >= 0 && i < n_ && found_[i]; }
  /// Whether any of the functions [offset, offset + count) crossed there.
  bool found_in(int offset, int count) const noexcept {
    for (int i = offset; i < offset + count; ++i)
      if (found(i)) return true;
    return false;
  }

 private:
  static bool falls(Scalar before, Scalar after) noexcept { return before > Scalar(0) && !(after > Scalar(0)); }

  bool any_falls(const std::array<Scalar, MaxRoots>& a, const std::array<Scalar, MaxRoots>& b) const noexcept {
    for (int i = 0; i < n_; ++i)
      if (falls(a[i], b[i])) return true;
    return false;
  }

  // The earliest crossing in [ta, ode.t()], the functions being ga0 at ta and end_ at the step's end.
  template <typename Ode, typename G>
  bool search(Ode& ode, G& g, Scalar ta, const std::array<Scalar, MaxRoots>& ga0) {
    using std::ceil;
    const Scalar tb0 = ode.t();
    Scalar tb = tb0;
    std::array<Scalar, MaxRoots> ga = ga0, gb = end_, gm{};
    // The first piece of [ta, tb0], at most max_gap_ long, whose ends show a crossing (x_, which
    // reports a crossing's state, is the scratch state meanwhile).
    const Scalar pieces = (tb0 - ta) / max_gap_;
    bool crossing = false;
    if (pieces > Scalar(1)) {
      // (at most 2^62 pieces: a count a long long holds, for float too)
      const long long n = pieces < Scalar(4.6e18) ? static_cast<long long>(ceil(pieces)) : (1LL << 62);
      const Scalar t_from = ta;
      for (long long k = 1; k <= n && !crossing; ++k) {
        const Scalar tk = k == n ? tb0 : t_from + (tb0 - t_from) * (static_cast<Scalar>(k) / static_cast<Scalar>(n));
        if (k == n) {
          gm = end_;
        } else {
          ode.interpolate(tk, x_);
          g(tk, x_, gm.data());
        }
        if (any_falls(ga, gm)) {
          crossing = true;
          tb = tk;
          gb = gm;
        } else {
          ta = tk;
          ga = gm;
        }
      }
    } else {
      crossing = any_falls(ga0, end_);
    }
    if (!crossing) {
      lo_ = end_;
      return false;
    }
    const Scalar ttol = Scalar(100) * std::numeric_limits<Scalar>::epsilon() * (std::abs(tb0) + std::abs(tb0 - ode.t_old()));
    Scalar wa = Scalar(1), wb = Scalar(1);  // Illinois weights of the two ends' values
    int last_side = 0;                      // which end moved last: -1 the lower, +1 the upper
    State xm = ode.state();
    for (int it = 0; it < 200 && tb - ta > ttol; ++it) {
      // the earliest secant estimate among the functions that cross in [ta, tb]
      Scalar tm = tb;
      for (int i = 0; i < n_; ++i) {
        if (!falls(ga[i], gb[i])) continue;
        const Scalar den = wb * gb[i] - wa * ga[i];  // < 0
        const Scalar frac = den < Scalar(0) ? (wb * gb[i]) / den : Scalar(0.5);
        const Scalar ti = tb - (tb - ta) * frac;
        if (ti < tm) tm = ti;
      }
      if (it % 4 == 3) tm = Scalar(0.5) * (ta + tb);  // a bisection now and then: no stagnation
      const Scalar lo = ta + Scalar(0.5) * ttol, hi = tb - Scalar(0.5) * ttol;
      tm = tm < lo ? lo : (tm > hi ? hi : tm);
      ode.interpolate(tm, xm);
      g(tm, xm, gm.data());
      bool left = false;
      for (int i = 0; i < n_; ++i) left = left || falls(ga[i], gm[i]);
      if (left) {
        tb = tm;
        gb = gm;
        if (last_side == 1) wa *= Scalar(0.5); else wa = Scalar(1);
        wb = Scalar(1);
        last_side = 1;
      } else {
        ta = tm;
        ga = gm;
        if (last_side == -1) wb *= Scalar(0.5); else wb = Scalar(1);
        wa = Scalar(1);
        last_side = -1;
      }
    }
    t_ = tb;
    at_ = gb;
    for (int i = 0; i < n_; ++i) found_[i] = falls(ga[i], gb[i]);
    x_ = ode.state();
    if (tb != tb0) ode.interpolate(tb, x_);
    lo_ = end_;  // the reference of the next step, unless the caller restarts (start())
    return true;
  }

  int n_;
  Scalar max_gap_ = std::numeric_limits<Scalar>::infinity();
  std::array<Scalar, MaxRoots> lo_{}, end_{}, at_{};
  std::array<bool, MaxRoots> found_{};
  Scalar t_ = 0;
  State x_;
};

}  // namespace frictionctl
