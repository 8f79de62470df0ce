// What the three adaptive one-step integrators (DOP853, DOPRI5, RODAS: dop853.hpp, dopri5.hpp,
// rodas4.hpp) share: their statuses and statistics, the options every one of them takes, Hairer's
// first-step guess, advance(), and the state of a one-step method between steps (the last
// accepted step's two ends, the proposed step, the work budget) with the accessors and the end
// points of the dense output. Each integrator adds its step() and its dense formula.
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "frictionctl/integrate/rk4.hpp"  // detail::rhs_nothrow_v

namespace frictionctl {

/// What step() / advance() of a one-step integrator ended with.
enum class Dop853Status {
  ok,              ///< the step (or the advance) was taken
  too_much_work,   ///< max_steps attempted steps since reset_work() without getting there
  step_too_small,  ///< the step size fell below the resolution of t (a singularity, a discontinuity)
  non_finite,      ///< the right-hand side kept giving non-finite values while the step shrank
  stiff,           ///< the stiffness test fired (stop_when_stiff): an implicit method is needed
};

inline const char* to_string(Dop853Status s) noexcept {
  switch (s) {
    case Dop853Status::ok: return "ok";
    case Dop853Status::too_much_work: return "too much work";
    case Dop853Status::step_too_small: return "step size too small";
    case Dop853Status::non_finite: return "non-finite right-hand side";
    case Dop853Status::stiff: return "the problem became stiff";
  }
  return "?";
}

/// The options every adaptive one-step integrator takes; each adds its own (Dop853Options,
/// Dopri5Options, Rodas4Options).
template <typename Scalar>
struct OneStepOptions {
  Scalar rtol = Scalar(1e-6);                                 ///< relative tolerance, > 0
  Scalar max_step = std::numeric_limits<Scalar>::infinity();  ///< largest step, > 0
  long max_steps = 100000;  ///< attempted steps allowed between reset_work() calls, >= 1
  /// The first step after a start (and after every restart, except for RODAS with
  /// keep_step_on_reinit): guessed by Hairer's HINIT unless one is given.
  bool guess_first_step = true;
  Scalar first_step = Scalar(0);  ///< used when guess_first_step is false; > 0
};

struct Dop853Stats {
  long steps = 0;       ///< attempted steps (accepted + rejected)
  long accepted = 0;    ///< accepted steps
  long rejected = 0;    ///< rejected steps (error test or non-finite stage)
  long rhs_evals = 0;   ///< right-hand-side calls, dense output and first-step guesses included
  long dense_steps = 0; ///< steps whose dense output was built (3 extra right-hand sides each)
  long restarts = 0;    ///< reinit() calls
};

namespace one_step_detail {
/// Hairer's HINIT for a method of order `order`: a first step whose explicit Euler error estimate
/// meets the tolerance. One right-hand side (into f1, at t + h0 from tmp = x + h0 fx).
template <typename F, typename State, typename Scalar = typename State::Scalar>
Scalar initial_step(F& f, Scalar t, const State& x, const State& fx, const State& atol, Scalar rtol, Scalar max_step,
                    Scalar order, State& tmp, State& f1) noexcept(detail::rhs_nothrow_v<F, Scalar, State>) {
  using std::abs;
  using std::max;
  using std::min;
  using std::pow;
  using std::sqrt;
  const Eigen::Index n = x.size();
  Scalar dnf = 0, dny = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Scalar sk = atol(i) + rtol * abs(x(i));
    dnf += (fx(i) / sk) * (fx(i) / sk);
    dny += (x(i) / sk) * (x(i) / sk);
  }
  Scalar h = (dnf <= Scalar(1e-10) || dny <= Scalar(1e-10)) ? Scalar(1e-6) : sqrt(dny / dnf) * Scalar(0.01);
  h = min(h, max_step);
  tmp = x + h * fx;
  f(t + h, tmp, f1);
  Scalar der2 = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Scalar sk = atol(i) + rtol * abs(x(i));
    const Scalar q = (f1(i) - fx(i)) / sk;
    der2 += q * q;
  }
  der2 = sqrt(der2) / h;
  const Scalar der12 = max(abs(der2), sqrt(dnf));
  const Scalar h1 = der12 <= Scalar(1e-15) ? max(Scalar(1e-6), abs(h) * Scalar(1e-3))
                                           : pow(Scalar(0.01) / der12, Scalar(1) / order);
  h = min(min(Scalar(100) * abs(h), h1), max_step);
  if (!(h > Scalar(0)) || !(h == h)) h = Scalar(1e-6);
  return h;
}

/// The advance() of the one-step integrators (DOP853, DOPRI5, RODAS): a new work budget, steps
/// until s.t() >= tout (never beyond t_stop), then x(tout) from the dense output of the last step.
template <typename Solver, typename Scalar, typename State>
Dop853Status advance(Solver& s, Scalar tout, Scalar t_stop, State& xout) noexcept(noexcept(s.step(t_stop))) {
  s.reset_work();
  while (s.t() < tout) {
    const Dop853Status st = s.step(t_stop);
    if (st != Dop853Status::ok) return st;
  }
  s.interpolate(tout, xout);
  return Dop853Status::ok;
}

/// The state a one-step integrator carries between steps, and what reads it. The integrator sets
/// h_ (the step its control proposes next), calls start() on a (re)start and commit_step() when a step
/// is taken; its interpolate() asks end_point() first and evaluates its own dense formula at the
/// fraction of the step returned otherwise.
template <typename State>
class Core {
 public:
  using Scalar = typename State::Scalar;

  /// Starts a new work budget of max_steps attempted steps.
  void reset_work() noexcept { work_ = 0; }
  Scalar t() const noexcept { return t_; }
  Scalar t_old() const noexcept { return t_old_; }  ///< start of the last accepted step
  const State& state() const noexcept { return x_; }
  Scalar next_step() const noexcept { return h_; }  ///< the step the controller proposes next

 protected:
  Core(const State& x0, const State& atol) : atol_(atol), x_(x0), x_old_(x0) {}

  /// A (re)start at (t0, x0): no step to interpolate in.
  void start(Scalar t0, const State& x0) noexcept {
    t_ = t_old_ = t0;
    x_ = x_old_ = x0;
    have_step_ = false;
  }
  /// The step to (t_new, x_new) is taken.
  void commit_step(Scalar t_new, const State& x_new) noexcept {
    x_old_ = x_;
    t_old_ = t_;
    x_ = x_new;
    t_ = t_new;
    h_last_ = t_ - t_old_;
    have_step_ = true;
  }
  /// x(t) at the last step's ends (x itself before any step) into out, and true; otherwise false
  /// and theta = (t - t_old) / h, the point of the step where the dense formula is evaluated.
  bool end_point(Scalar t, State& out, Scalar& theta) const noexcept {
    if (!have_step_ || t == t_) {
      out = x_;
      return true;
    }
    if (t == t_old_) {
      out = x_old_;
      return true;
    }
    theta = (t - t_old_) / h_last_;
    return false;
  }

  State atol_;
  Scalar t_ = 0, t_old_ = 0, h_ = 0, h_last_ = 0;
  State x_, x_old_;
  bool have_step_ = false;
  long work_ = 0;
};
}  // namespace one_step_detail

}  // namespace frictionctl
