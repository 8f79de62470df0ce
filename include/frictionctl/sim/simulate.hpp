// Drives a ClosedLoop in time and records a decimated trace with metrics.
// Not embedded: allocates the trace, uses CVODE (frictionctl::sim) and throws on failure.
//
// - continuous mode (sample_time = 0): controller states join the plant ODE;
// - sampled-data mode (sample_time = Ts > 0): the controller's sampled form runs every Ts and its
//   output is held (zero-order hold) while the plant alone is integrated to the next sample.
// Known event times (controller hand-over, disturbance amplitude change, samples) stop the
// integrator exactly; CVODE is restarted there, so no discontinuity is smeared. The trace holds
// one row per dt_out, so memory grows with t_end / dt_out, not with the internal steps.
// With stick_slip = "events" (continuous mode, CVODE, a plant with Coulomb stiction) the stick and
// slide phases are tracked exactly: CVODE locates v = 0 and |F_applied| = Fs as roots and restarts
// there with the friction in the new mode (StictionMode), instead of the Karnopp band.
// A friction model with element modes in its state (GMS) has them switched at CVODE roots, or after
// every RK4 step (plants/body_friction.hpp, settle_friction_modes).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "frictionctl/friction/coulomb.hpp"
#include "frictionctl/integrate/cvode.hpp"
#include "frictionctl/integrate/dop853.hpp"
#include "frictionctl/integrate/dop853_failure.hpp"
#include "frictionctl/integrate/dop853_roots.hpp"
#include "frictionctl/integrate/dopri5.hpp"
#include "frictionctl/integrate/rodas4.hpp"
#include "frictionctl/integrate/rk4.hpp"
#include "frictionctl/io/params_io.hpp"
#include "frictionctl/io/trace.hpp"
#include "frictionctl/plants/body_friction.hpp"
#include "frictionctl/sim/metrics.hpp"
#include "frictionctl/sim/scenario.hpp"

namespace frictionctl {

namespace sim_detail {

/// refs[i] = r_{i+2} (inner references), etas[i] = eta_{i+1}, for the active stage's cascade loops;
/// zeros where a loop does not exist (or the stage is not a cascade).
template <typename O>
void loop_columns(const O& out, double* refs, double* etas, int n) {
  const int m = out.loops;
  for (int i = 0; i < n; ++i) {
    refs[i] = i + 1 < m ? out.ref(i + 1) : 0.0;
    etas[i] = i < m ? out.eta(i) : 0.0;
  }
}

/// Jacobian of the continuous closed loop X' = [f(x, u(X), d); fc(X)], X = [x; xc].
///
/// The plant block is the plant's analytic df/dx at the current input. The controller enters
/// through u and xc' only, so it is differentiated numerically on its own: one forward difference
/// per measured state and per controller state (ny + nc controller evaluations, plus one plant
/// evaluation for df/du), instead of CVODE's nx + nc full right-hand sides. The chapter's law is
/// not differentiable everywhere (sig(e, 1/2) has an infinite slope at e = 0, saturation a kink),
/// which is why no closed form is attempted: a difference quotient gives the finite secant slope
/// that Newton's method needs there, like CVODE's own difference quotients.
template <typename Loop>
void closed_loop_jacobian(const Loop& loop, double t, const typename Loop::State& X, typename Loop::Jacobian& J) {
  constexpr int nx = Loop::nx, ny = Loop::ny;
  const int nc = loop.nc();
  using PX = typename Loop::PlantState;
  using CX = typename Loop::CState;
  using Y = typename Loop::Measurement;
  const auto& ctrl = loop.controller();
  double r, dr;
  loop.reference().eval(t, r, dr);
  const double d = loop.disturbance().value(t);
  const PX x = X.template head<nx>();
  const CX xc = X.tail(nc);
  const Y y = Loop::measure(x);
  CX dxc0, dxc1;
  const double u0 = ctrl.evaluate(t, xc, y, r, dr, dxc0).u;

  Eigen::Matrix<double, nx, nx> Jp;
  loop.plant().jacobian(x, u0, d, Jp);
  // The sqrt of the unit roundoff balances truncation and rounding error of a forward difference.
  const double srur = std::sqrt(std::numeric_limits<double>::epsilon());
  auto inc = [srur](double v) { return srur * std::max(std::abs(v), 1.0); };
  PX f0, f1;
  const double hu = inc(u0);
  loop.plant().deriv(x, u0, d, f0);
  loop.plant().deriv(x, u0 + hu, d, f1);
  const PX dfdu = (f1 - f0) / hu;

  J.setZero(nx + nc, nx + nc);
  J.template topLeftCorner<nx, nx>() = Jp;
  for (int j = 0; j < ny; ++j) {
    Y yj = y;
    const double h = inc(y(j));
    yj(j) += h;
    const double du = (ctrl.evaluate(t, xc, yj, r, dr, dxc1).u - u0) / h;
    J.template block<nx, 1>(0, j) += dfdu * du;
    J.block(nx, j, nc, 1) = (dxc1 - dxc0) / h;
  }
  for (int k = 0; k < nc; ++k) {
    CX xk = xc;
    const double h = inc(xc(k));
    xk(k) += h;
    const double du = (ctrl.evaluate(t, xk, y, r, dr, dxc1).u - u0) / h;
    J.template block<nx, 1>(0, nx + k) = dfdu * du;
    J.block(nx, nx + k, nc, 1) = (dxc1 - dxc0) / h;
  }
}

/// The continuous closed loop as CVODE's right-hand side, with its Jacobian, and which sets of
/// root functions (loop_roots) the run locates, in this order.
template <typename Loop>
struct LoopRhs {
  using State = typename Loop::State;
  const Loop* loop;
  bool stick_slip_roots = false;  ///< 2: stick/slip by events (stick_slip = "events" or "band-events")
  bool band_edges = false;        ///< the stick/slip roots are the Karnopp band's (band-events)
  int mode_roots = 0;             ///< the friction model's element modes (GMS)
  bool limit_roots = false;       ///< 2: actuator limits (saturation = "events")
  int count() const noexcept { return (stick_slip_roots ? 2 : 0) + mode_roots + (limit_roots ? 2 : 0); }
  int mode_offset() const noexcept { return stick_slip_roots ? 2 : 0; }
  int limit_offset() const noexcept { return mode_offset() + mode_roots; }
  void operator()(double t, const State& x, State& dx) const { loop->deriv(t, x, dx); }
  void jacobian(double t, const State& x, typename Loop::Jacobian& J) const {
    closed_loop_jacobian(*loop, t, x, J);
  }
};

// ---- exact stick/slip (stick_slip = "events") ----

template <typename Plant, typename = void>
struct has_stiction_modes : std::false_type {};
template <typename Plant>
struct has_stiction_modes<
    Plant, std::void_t<decltype(Plant::velocity_index),
                       decltype(std::declval<Plant&>().friction().set_mode(StictionMode::band)),
                       decltype(std::declval<const Plant&>().friction().params().Fs),
                       decltype(std::declval<const Plant&>().applied_force(
                           std::declval<const typename Plant::State&>(), 0.0, 0.0))>> : std::true_type {};

/// The non-friction force on the body at closed-loop state X (the controller's u included).
template <typename Loop>
double applied_force_at(const Loop& L, double t, const typename Loop::State& X) {
  const auto p = L.probe(t, X);
  return L.plant().applied_force(X.template head<Loop::nx>(), p.out.u, p.d);
}

/// Root functions by mode, each crossing zero downwards at its transition: while stuck, Fs - F_applied
/// and Fs + F_applied (breakaway either way); while sliding in direction s, s v - dv_edge (and a
/// constant, so that there are always two), where dv_edge is 0 for exact stick/slip and the band's
/// dv for band-events; moving inside the band (band-events), dv - |v| (an edge reached) and
/// |F_applied| - Fs (the push falls below the breakaway level). A body that starts to slide has
/// s v - dv_edge rising from 0: no false root.
template <typename Loop>
void stick_slip_roots(const Loop& L, double t, const typename Loop::State& X, double* g, bool band_edges) {
  const auto& fr = L.plant().friction();
  const double v = X(Loop::PlantType::velocity_index);
  if (fr.mode() == StictionMode::stick) {
    const double fa = applied_force_at(L, t, X);
    g[0] = fr.params().Fs - fa;
    g[1] = fr.params().Fs + fa;
  } else if (fr.mode() == StictionMode::band_move) {
    g[0] = fr.params().dv - std::abs(v);
    g[1] = std::abs(applied_force_at(L, t, X)) - fr.params().Fs;
  } else {
    const double sgn = fr.mode() == StictionMode::slide_negative ? -1.0 : 1.0;
    g[0] = sgn * v - (band_edges ? fr.params().dv : 0.0);
    g[1] = 1.0;
  }
}

/// The transitions of a hybrid mode (exact stick/slip, actuator limits): how many, the first
/// 10 000 with their times, and a guard against transitions that pile up at one instant.
class TransitionLog {
 public:
  /// integrator: the solver that locates the transitions, named in the failure message.
  explicit TransitionLog(std::string integrator = "cvode") : integrator_(std::move(integrator)) {}
  /// Records a transition to `mode` at t. False when more than 50 fall on one instant (or more
  /// than 1e6 in all): the caller stops the run, naming what accumulates.
  bool add(double t, const char* mode) {
    ++n_;
    at_same_time_ = (t - t_last_ <= 1e-12 * std::max(1.0, std::abs(t))) ? at_same_time_ + 1 : 0;
    t_last_ = t;
    if (at_same_time_ > 50 || n_ > 1000000) return false;
    if (log_.size() < 10000) log_.push_back({t, mode});
    return true;
  }
  long count() const noexcept { return n_; }
  /// The run's failure after add() returned false: when, how many, and `detail` (what the
  /// transitions were) and `remedy` (what to do).
  std::string accumulation_failure(const std::string& what, double t, const std::string& detail,
                                   const std::string& remedy) const {
    return integrator_ + ": " + what + " events accumulate at t = " + io::format_number(t) + " (" + std::to_string(n_) +
           " transitions" + (at_same_time_ > 50 ? ", " + std::to_string(at_same_time_) + " at this instant" : "") +
           detail + "); " + remedy;
  }
  nlohmann::json summary() const {
    return {{"transitions", n_}, {"log", log_}, {"log_truncated", n_ > static_cast<long>(log_.size())}};
  }

 private:
  std::string integrator_;
  nlohmann::json log_ = nlohmann::json::array();
  long n_ = 0, at_same_time_ = 0;
  double t_last_ = -1.0;
};

inline const char* mode_name(StictionMode m) {
  switch (m) {
    case StictionMode::stick: return "stick";
    case StictionMode::slide_positive: return "slide+";
    case StictionMode::slide_negative: return "slide-";
    case StictionMode::band_move: return "band-move";
    default: return "band";
  }
}

/// Exact stick/slip: the friction mode of the loop the solver integrates, switched at restarts,
/// and the log of transitions. The specialisation below does nothing, for loops without stiction.
template <typename Loop, bool = has_stiction_modes<typename Loop::PlantType>::value>
class StickSlipTracker {
 public:
  static constexpr bool available = true;
  using X = typename Loop::State;
  /// band_edges: the Karnopp band by events (stick_slip = "band-events") rather than exact stick/slip.
  StickSlipTracker(Loop& live, const std::string& integrator, bool band_edges = false)
      : live_(live), log_(integrator), band_(band_edges) {}

  /// Sets the mode after a (re)start at (t, Xs); at_root: the solver located a transition of the
  /// current mode there. May set the velocity to exactly 0 (a stick phase begins or ends at rest).
  /// Returns whether the mode changed.
  bool settle(double t, X& Xs, bool at_root) {
    if (band_) return settle_band(t, Xs, at_root);
    constexpr int vi = Loop::PlantType::velocity_index;
    auto& fr = live_.plant().friction();
    const double Fs = fr.params().Fs;
    const StictionMode old = fr.mode();
    StictionMode m = old;
    if (old == StictionMode::band) {  // the start: sliding if moving, else decided below
      m = Xs(vi) > 0.0 ? StictionMode::slide_positive
          : Xs(vi) < 0.0 ? StictionMode::slide_negative
                         : StictionMode::stick;
    } else if (at_root && old != StictionMode::stick) {  // the velocity reached 0
      m = StictionMode::stick;
    }
    if (m == StictionMode::stick) {
      Xs(vi) = 0.0;
      fr.set_mode(StictionMode::stick);
      const double fa = applied_force_at(live_, t, Xs);
      bool breaks = std::abs(fa) > Fs || (at_root && old == StictionMode::stick);
      double dir = fa;
      if (!breaks && std::abs(fa) >= Fs * (1.0 - 1e-12)) {
        // At the breakaway level: CVODE cannot see a root that starts at zero, so look at where
        // the applied force goes (one short step of the stuck dynamics).
        X dX;
        live_.deriv(t, Xs, dX);
        const double h = 1e-7 * std::max(1.0, std::abs(t));
        const double fa2 = applied_force_at(live_, t + h, X(Xs + h * dX));
        breaks = std::abs(fa2) > std::abs(fa);
        dir = fa2;
      }
      if (breaks) m = dir > 0.0 ? StictionMode::slide_positive : StictionMode::slide_negative;
    }
    fr.set_mode(m);
    if (m != old) log(t, m);
    return m != old;
  }

  /// A transition whose root was masked (its function already at 0 at a restart): a stick phase
  /// past the breakaway level; under band-events also a motion in the band below it, or a slide
  /// inside the band.
  bool broke_away(double t, const X& Xs) const {
    const auto& fr = live_.plant().friction();
    const double Fs = fr.params().Fs;
    if (fr.mode() == StictionMode::stick) return std::abs(applied_force_at(live_, t, Xs)) > Fs * (1.0 + 1e-9);
    if (!band_) return false;
    const double v = Xs(Loop::PlantType::velocity_index), dv = fr.params().dv;
    if (fr.mode() == StictionMode::band_move) return std::abs(applied_force_at(live_, t, Xs)) < Fs * (1.0 - 1e-9);
    const double s = fr.mode() == StictionMode::slide_negative ? -1.0 : 1.0;
    return s * v < dv * (1.0 - 1e-9);
  }

  nlohmann::json summary() const { return log_.summary(); }

 private:
  /// The Karnopp band by events: the same law as `band` (rest, F = clamp(F_applied, -Fs, Fs), for
  /// |v| <= dv; sliding outside), integrated phase by phase. Stuck (|F_applied| <= Fs in the band) the
  /// velocity is held where it is; past Fs the body moves inside the band (band_move) until an edge,
  /// where it slides on, or until the push falls below Fs, where it sticks again.
  bool settle_band(double t, X& Xs, bool at_root) {
    constexpr int vi = Loop::PlantType::velocity_index;
    auto& fr = live_.plant().friction();
    const double Fs = fr.params().Fs, dv = fr.params().dv;
    const StictionMode old = fr.mode();
    const double v = Xs(vi);
    const double tol = 1e-9 * std::max(dv, 1e-300);
    const double fa = applied_force_at(live_, t, Xs);
    const bool above = v >= dv - tol, below = v <= -dv + tol;  // on or past an edge
    StictionMode m = old;
    // In the band: stuck up to Fs (past it, or at a breakaway root, the body moves), and at an edge
    // with the push outwards it slides on.
    auto in_band = [&](bool breaking) {
      if (!breaking && std::abs(fa) <= Fs) return StictionMode::stick;
      if (above && fa > 0.0) return StictionMode::slide_positive;
      if (below && fa < 0.0) return StictionMode::slide_negative;
      return StictionMode::band_move;
    };
    if (old == StictionMode::band || old == StictionMode::stick || old == StictionMode::band_move) {
      if (std::abs(v) > dv + tol)
        m = v > 0.0 ? StictionMode::slide_positive : StictionMode::slide_negative;  // outside (a start)
      else
        m = in_band(at_root && old == StictionMode::stick);
    } else if (at_root || broke_away(t, Xs)) {  // sliding, and an edge reached from outside
      m = std::abs(fa) <= Fs ? StictionMode::stick : StictionMode::band_move;
    }
    fr.set_mode(m);
    if (m != old) log(t, m);
    return m != old;
  }

  void log(double t, StictionMode m) {
    if (!log_.add(t, mode_name(m)))
      throw SolverFailure(log_.accumulation_failure("stick/slip", t, "; the applied force stays at the breakaway level Fs?",
                                                    "use stick_slip = band"));
  }

  Loop& live_;
  TransitionLog log_;
  bool band_ = false;
};

template <typename Loop>
class StickSlipTracker<Loop, false> {
 public:
  static constexpr bool available = false;
  StickSlipTracker(Loop&, const std::string&, bool = false) {}
  bool settle(double, typename Loop::State&, bool) { return false; }
  bool broke_away(double, const typename Loop::State&) const { return false; }
  nlohmann::json summary() const { return nullptr; }
};

// ---- actuator limits as events (saturation = "events") ----

/// The hybrid modes of the active stage's actuator limits.
enum class LimitPhase { as_written, free, sat_min, sat_max, slide_min, slide_max };

inline const char* limit_phase_name(LimitPhase m) {
  switch (m) {
    case LimitPhase::as_written: return "law as written";
    case LimitPhase::free: return "free";
    case LimitPhase::sat_min: return "at u_min";
    case LimitPhase::sat_max: return "at u_max";
    case LimitPhase::slide_min: return "sliding on u_min";
    default: return "sliding on u_max";
  }
}

/// A limit that can be reached: finite (the controllers' "no limit" defaults are -inf and inf).
inline bool has_limit(double u) { return std::isfinite(u) && std::abs(u) < 1e300; }

/// Root functions of the limit mode the loop's schedule is in, each crossing zero downwards at its
/// transition. Free: u_unsat - u_min and u_max - u_unsat. Saturated: the distance back inside
/// (and a constant). Sliding: ds/dt along the saturated field, and minus ds/dt along the free one
/// (LimitRates), positive while both fields push onto the limit.
template <typename Loop>
void limit_roots(const Loop& L, double t, const typename Loop::State& X, double* g) {
  const auto& ctrl = L.controller();
  double lo, hi;
  ctrl.limits(lo, hi);
  if (ctrl.sliding()) {
    const auto rates = L.limit_rates(t, X);
    g[0] = rates.sat;
    g[1] = -rates.free;
    return;
  }
  const double u = L.u_unsat_at(t, X);
  g[1] = 1.0;
  switch (ctrl.limit_mode().side) {
    case LimitSide::automatic: g[0] = 1.0; break;  // a stage without conditional integration
    case LimitSide::at_min: g[0] = lo - u; break;
    case LimitSide::at_max: g[0] = u - hi; break;
    default:
      g[0] = has_limit(lo) ? u - lo : 1.0;
      g[1] = has_limit(hi) ? hi - u : 1.0;
  }
}

/// The actuator-limit mode of the loop the solver integrates (saturation = "events"): decided at
/// the start, at every hand-over and where CVODE locates a limit root, and the log of transitions.
///
/// A crossing into saturation that both sides' fields push back onto the limit (conditional
/// integration running on the free side, frozen on the saturated one) becomes a sliding motion
/// along the limit: the Filippov solution, whose winding integrals run at the fraction of their
/// rate that keeps u_unsat on the limit. It ends where that fraction reaches 0 (the saturated
/// field holds the state in saturation) or 1 (the free field takes it back inside).
template <typename Loop>
class LimitTracker {
 public:
  using X = typename Loop::State;
  /// rtol: the run's relative tolerance; a state this close to a limit (relative to the limit)
  /// at a restart counts as on it, since a sliding motion stays on the limit only to the tolerance.
  LimitTracker(Loop& live, double rtol, const std::string& integrator)
      : live_(live), rtol_(rtol), log_(integrator) {}

  /// Sets the mode at (t, Xs); at_root: the solver located a limit root of the current mode there
  /// (else: the start, a hand-over or another restart). Returns whether the mode changed.
  bool settle(double t, const X& Xs, bool at_root) {
    auto& ctrl = live_.controller();
    const LimitPhase old = phase_;
    LimitPhase m;
    if (!ctrl.conditional_integration()) {
      m = LimitPhase::as_written;  // no integrals switched at the limits: nothing to locate
    } else if (at_root && (old == LimitPhase::slide_min || old == LimitPhase::slide_max)) {
      // a sliding motion ends: the free field leaves inwards, or the saturated one outwards
      const LimitSide side = old == LimitPhase::slide_min ? LimitSide::at_min : LimitSide::at_max;
      const auto rates = live_.limit_rates(t, Xs);
      m = rates.free >= 0.0 ? LimitPhase::free
          : rates.sat <= 0.0 ? (side == LimitSide::at_min ? LimitPhase::sat_min : LimitPhase::sat_max)
                             : old;
    } else {  // by the side of u; on a limit (a root, or within the tolerance) by the fields there
      double lo, hi;
      ctrl.limits(lo, hi);
      const double u = live_.u_unsat_at(t, Xs);
      auto near = [&](double lim) {
        return has_limit(lim) && std::abs(u - lim) <= 10.0 * rtol_ * std::max(1.0, std::abs(lim));
      };
      if (near(lo))
        m = on_limit(t, Xs, LimitSide::at_min, old == LimitPhase::sat_min ? old : LimitPhase::free);
      else if (near(hi))
        m = on_limit(t, Xs, LimitSide::at_max, old == LimitPhase::sat_max ? old : LimitPhase::free);
      else
        m = has_limit(lo) && u < lo   ? LimitPhase::sat_min
            : has_limit(hi) && u > hi ? LimitPhase::sat_max
                                      : LimitPhase::free;
    }
    apply(t, Xs, m);
    if (m == old && at_root) return false;
    // The log keeps the limits' news: not a stage without conditional integration taking over,
    // nor one with it starting inside its limits (both are in solver.switches).
    if (m != old && m != LimitPhase::as_written && !(old == LimitPhase::as_written && m == LimitPhase::free)) log(t, m);
    return true;
  }

  nlohmann::json summary() const { return log_.summary(); }

 private:
  /// The mode at a point on the limit `side`, coming from `from` (free or saturated).
  LimitPhase on_limit(double t, const X& Xs, LimitSide side, LimitPhase from) {
    const LimitPhase sat = side == LimitSide::at_min ? LimitPhase::sat_min : LimitPhase::sat_max;
    const LimitPhase slide = side == LimitSide::at_min ? LimitPhase::slide_min : LimitPhase::slide_max;
    live_.controller().set_limit_mode({side, 0.0}, false);
    const auto rates = live_.limit_rates(t, Xs);
    if (rates.sat > 0.0 && rates.free < 0.0) return slide;
    if (from == LimitPhase::free) return rates.free < 0.0 ? sat : LimitPhase::free;
    return rates.sat > 0.0 ? LimitPhase::free : sat;
  }

  void apply(double t, const X& Xs, LimitPhase m) {
    auto& ctrl = live_.controller();
    phase_ = m;
    switch (m) {
      case LimitPhase::as_written: ctrl.set_limit_mode({}, false); break;
      case LimitPhase::free: ctrl.set_limit_mode({LimitSide::free, 1.0}, false); break;
      case LimitPhase::sat_min: ctrl.set_limit_mode({LimitSide::at_min, 0.0}, false); break;
      case LimitPhase::sat_max: ctrl.set_limit_mode({LimitSide::at_max, 0.0}, false); break;
      default: {
        const LimitSide side = m == LimitPhase::slide_min ? LimitSide::at_min : LimitSide::at_max;
        ctrl.set_limit_mode({side, 0.0}, false);
        // The fraction at the start, for the Jacobian and the trace; the right-hand side
        // recomputes it at every evaluation.
        const double a = live_.limit_rates(t, Xs).fraction();
        ctrl.set_limit_mode({side, a}, true);
      }
    }
  }

  void log(double t, LimitPhase m) {
    if (!log_.add(t, limit_phase_name(m)))
      throw SolverFailure(log_.accumulation_failure("actuator-limit", t,
                                                    std::string(", the last to ") + limit_phase_name(m),
                                                    "use saturation = switch"));
  }

  Loop& live_;
  double rtol_;
  LimitPhase phase_ = LimitPhase::as_written;
  TransitionLog log_;
};

// ---- friction element modes (GMS): switched at CVODE roots, or after every fixed step ----

/// CVODE root function of the friction model's element modes, for an Ode whose system has a
/// `loop` (LoopRhs, HeldRhs) and whose state starts with the plant state.
template <typename Ode>
int friction_mode_roots_fn(double /*t*/, const double* x, double* g, void* user) {
  const auto& loop = *static_cast<Ode*>(user)->system().loop;
  using Loop = std::decay_t<decltype(loop)>;
  const Eigen::Map<const typename Loop::PlantState> xs(x);
  friction_mode_roots(loop.plant(), xs, g);
  return 0;
}

/// Installs the element-mode roots on a CVODE integrator (all falling: see Gms::mode_roots).
template <typename Ode, typename Plant>
void set_friction_mode_roots(Ode& ode) {
  constexpr int n = friction_mode_root_count<Plant>();
  if constexpr (n > 0) {
    static const std::vector<int> falling(static_cast<std::size_t>(n), -1);
    ode.solver().set_roots(n, &friction_mode_roots_fn<Ode>, falling.data());
  } else {
    (void)ode;
  }
}

/// The plant alone with its input held at *u (sampled-data mode).
template <typename Loop>
struct HeldRhs {
  using State = typename Loop::PlantState;
  const Loop* loop;
  const double* u;
  void operator()(double t, const State& x, State& dx) const { loop->held_deriv(t, x, *u, dx); }
  /// The plant's analytic Jacobian at the held input (the input does not depend on x between samples).
  void jacobian(double t, const State& x, Eigen::Matrix<double, Loop::nx, Loop::nx>& J) const {
    loop->plant().jacobian(x, *u, loop->disturbance().value(t), J);
  }
};

/// The root functions of a continuous run: the sets `sys` names, one after the other.
template <typename Loop>
void loop_root_values(const LoopRhs<Loop>& sys, double t, const typename Loop::State& X, double* g) {
  const Loop& L = *sys.loop;
  if constexpr (StickSlipTracker<Loop>::available)
    if (sys.stick_slip_roots) stick_slip_roots(L, t, X, g, sys.band_edges);
  if (sys.mode_roots > 0) friction_mode_roots(L.plant(), X.template head<Loop::nx>(), g + sys.mode_offset());
  if (sys.limit_roots) limit_roots(L, t, X, g + sys.limit_offset());
}

/// CVODE's root function of a continuous run (loop_root_values).
template <typename Loop>
int loop_roots(double t, const double* x, double* g, void* user) {
  const LoopRhs<Loop>& sys = static_cast<CvodeOde<LoopRhs<Loop>>*>(user)->system();
  const typename Loop::State X = Eigen::Map<const typename Loop::State>(x, sys.loop->n());
  loop_root_values(sys, t, X, g);
  return 0;
}

/// For a CVODE failure of a continuous run under saturation = switch: if the input sits at a limit
/// there, the likely cause (a sliding motion along it) and the remedy, else nothing.
template <typename Loop>
std::string limit_hint(const Loop& live, double t, const typename Loop::State& X, const RunSettings& opt) {
  if (opt.saturation != "switch" || !live.controller().conditional_integration()) return {};
  const auto p = live.probe(t, X);
  if (p.out.u == p.out.u_unsat || !std::isfinite(p.out.u_unsat)) return {};
  return "; the input is at its limit there (u = " + io::format_number(p.out.u) +
         ", u_unsat = " + io::format_number(p.out.u_unsat) +
         "): if the anti-windup holds the state on the limit, saturation = events integrates that sliding motion";
}

/// Whether CVODE's last root return found a root among roots [offset, offset + n).
inline bool root_in(const Cvode& cv, CvodeStatus status, int offset, int n) {
  if (status != CvodeStatus::root) return false;
  const std::vector<int>& found = cv.roots_found();
  for (int i = offset; i < offset + n; ++i)
    if (found[static_cast<std::size_t>(i)] != 0) return true;
  return false;
}

template <typename Plant, typename = void>
struct has_rate_force : std::false_type {};
template <typename Plant>
struct has_rate_force<Plant, std::void_t<decltype(std::declval<const Plant&>().friction_force_at_rate(
                                 std::declval<const typename Plant::State&>(),
                                 std::declval<const typename Plant::State&>(), 0.0, 0.0))>> : std::true_type {};

/// What every adaptive one-step integrator takes from the run options: the relative tolerance, the
/// step bound and the budget (the atol vector is built as CVODE's: friction states scaled).
template <typename Options>
Options one_step_options(const RunSettings& opt) {
  Options o;
  o.rtol = opt.rtol;
  o.max_step = opt.max_step;  // inf: no limit
  o.max_steps = opt.max_steps;
  return o;
}
inline Dop853Options<double> dop853_options(const RunSettings& opt) { return one_step_options<Dop853Options<double>>(opt); }
/// DOPRI5's and RODAS's: the same; the rest (DOPRI5's beta, RODAS's keep_step_on_reinit) their defaults.
inline Dopri5Options<double> dopri5_options(const RunSettings& opt) { return one_step_options<Dopri5Options<double>>(opt); }
inline Rodas4Options<double> rodas4_options(const RunSettings& opt) { return one_step_options<Rodas4Options<double>>(opt); }

/// What a one-step method's failure advises: another integrator, or nothing where integrator = auto
/// is taking that way itself.
inline const char* way_out(bool auto_attempt) { return auto_attempt ? "" : "integrator = cvode or auto"; }

/// A one-step method's failure as a SolverFailure, or as StiffnessDetected where its stiffness test
/// fired (which integrator = auto answers with CVODE). `advice`: way_out's.
template <typename Solver>
[[noreturn]] void throw_one_step_failure(Dop853Status st, const Solver& ode, double t_next, long max_steps,
                                         const char* advice) {
  const std::string what = dop853_failure(st, ode, t_next, max_steps, advice);
  const auto& done = ode.stats();
  if (st == Dop853Status::stiff)
    throw StiffnessDetected(what, done.steps, done.rhs_evals, ode.stiff_time(), ode.stiffness_estimate());
  throw OneStepFailure(what, done.steps, done.rhs_evals);
}

template <typename State>
State dop853_atol(const std::vector<double>& a) {
  State v(static_cast<Eigen::Index>(a.size()));
  for (std::size_t i = 0; i < a.size(); ++i) v(static_cast<Eigen::Index>(i)) = a[i];
  return v;
}

inline nlohmann::json dop853_stats_json(const Dop853Stats& st) {
  return {{"steps", st.steps},         {"accepted", st.accepted},       {"rejected", st.rejected},
          {"rhs_evals", st.rhs_evals}, {"dense_steps", st.dense_steps}, {"restarts", st.restarts}};
}

inline nlohmann::json rodas4_stats_json(const Rodas4Stats& st) {
  nlohmann::json j = dop853_stats_json(st);
  j["jac_evals"] = st.jac_evals;
  j["decompositions"] = st.decompositions;
  return j;
}

inline nlohmann::json stats_json(const CvodeStats& s) {
  return {{"steps", s.steps},
          {"rhs_evals", s.rhs_evals},
          {"lin_rhs_evals", s.lin_rhs_evals},
          {"jac_evals", s.jac_evals},
          {"lin_setups", s.lin_setups},
          {"err_test_fails", s.err_test_fails},
          {"nonlin_iters", s.nonlin_iters},
          {"nonlin_conv_fails", s.nonlin_conv_fails},
          {"reinits", s.reinits},
          {"last_step", s.last_step},
          {"last_order", s.last_order}};
}

template <typename Fr, typename = void>
struct has_state_scale : std::false_type {};
template <typename Fr>
struct has_state_scale<Fr, std::void_t<decltype(std::declval<const Fr&>().state_scale())>> : std::true_type {};
template <typename P, typename = void>
struct has_friction_states : std::false_type {};
template <typename P>
struct has_friction_states<P, std::void_t<decltype(std::declval<const P&>().friction()), decltype(P::nz)>>
    : std::true_type {};

/// CVODE's absolute tolerance per state: atol for every state, times the friction model's
/// state_scale() (at most 1) for its internal states, which sit last in the plant state.
template <typename Plant>
std::vector<double> atol_vector(const Plant& plant, double atol, int n) {
  std::vector<double> a(static_cast<std::size_t>(n), atol);
  if constexpr (has_friction_states<Plant>::value) {
    using Fr = std::decay_t<decltype(plant.friction())>;
    if constexpr (has_state_scale<Fr>::value && Fr::nz > 0) {
      const auto scale = plant.friction().state_scale();
      for (int k = 0; k < Fr::nz; ++k)
        a[static_cast<std::size_t>(Plant::nx - Fr::nz + k)] = atol * std::min(1.0, static_cast<double>(scale(k)));
    }
  }
  return a;
}

inline CvodeOptions cvode_options(const RunSettings& opt) {
  CvodeOptions co;
  co.rtol = opt.rtol;
  co.atol = opt.atol;
  co.max_step = opt.max_step;
  co.max_steps = opt.max_steps;
  if (opt.kernels == "sundials")
    co.kernels = CvodeKernels::sundials;
  else if (opt.kernels == "eigen")
    co.kernels = CvodeKernels::eigen;
  else
    throw std::invalid_argument("kernels = '" + opt.kernels + "': must be one of eigen, sundials");
  return co;
}
}  // namespace sim_detail

/// What to call the trace's state columns, and further known discontinuity times.
struct SimSpec {
  std::vector<std::string> state_names;  ///< one per plant state (friction states included); "" for no column
  std::vector<double> events;            ///< further known discontinuity times
  RunControl* control = nullptr;         ///< progress and stop requests (optional)
};

namespace sim_detail {
/// One run under the integrator opt names (not auto); `auto_attempt`: integrator = auto's DOPRI5 run,
/// whose failure messages do not advise another integrator (auto takes one).
template <typename Loop>
RunResult simulate_with(const Loop& loop, const typename Loop::PlantState& x0, const RunSettings& opt,
                        const SimSpec& spec, bool auto_attempt) {
  using S = typename Loop::Scalar;
  static_assert(std::is_same_v<S, double>, "the simulator runs in double");
  using X = typename Loop::State;
  constexpr int nx = Loop::nx;
  const int nc = loop.nc();
  const int nl = loop.controller().loops();
  constexpr int max_loops = Loop::ny;
  const auto wall0 = std::chrono::steady_clock::now();

  // ---- columns ----
  std::vector<std::string> names{"t"};
  // A state named "" has no column: the unused element states of a multi-element friction model.
  bool column[nx];
  std::vector<std::string> state_name(static_cast<std::size_t>(nx));
  for (int i = 0; i < nx; ++i) {
    const std::string n = i < static_cast<int>(spec.state_names.size()) ? spec.state_names[i] : "x" + std::to_string(i + 1);
    column[i] = !n.empty();
    if (column[i]) names.push_back(n);
    state_name[static_cast<std::size_t>(i)] = n;
  }
  // Named plant states' absolute tolerances (options.atol_states): checked before anything runs.
  const auto atol_set = atol_state_indices(opt.atol_states, state_name);
  // CVODE's and DOP853's absolute tolerance per state, for a state vector of n (the plant's first).
  auto atol_for = [&](int n) {
    std::vector<double> a = sim_detail::atol_vector(loop.plant(), opt.atol, n);
    for (const auto& [k, value] : atol_set) a[k] = value;
    return a;
  };
  for (const char* c : {"r", "e", "u", "u_unsat", "F", "d", "active"}) names.emplace_back(c);
  for (int i = 1; i < nl; ++i) names.push_back("r" + std::to_string(i + 1));
  for (int i = 0; i < nl; ++i) names.push_back("eta" + std::to_string(i + 1));
  const bool firmware = loop.measurement().active();
  if (firmware && !(opt.sample_time > 0.0))
    throw std::invalid_argument("sample_time = " + io::format_number(opt.sample_time) +
                                ": sensors and a differentiator need a sampled controller (sample_time > 0); they "
                                "stand between the plant and a firmware loop");
  if (firmware)
    for (int i = 0; i < Loop::ny; ++i) names.push_back("y" + std::to_string(i + 1) + "_meas");
  RunResult res;
  res.trace = io::Trace(names);
  // Rows at every multiple of dt_out before t_end, and the last at t_end: where dt_out does not
  // divide t_end the last interval is the shorter one, and no row is dropped.
  const double intervals = opt.t_end / opt.dt_out;
  const auto n_out = static_cast<std::size_t>(std::ceil(intervals - 1e-9 * intervals));
  // The trace is held in memory (and reserved up front): refuse one that would not fit, by name,
  // before computing, instead of failing on an allocation later.
  constexpr double kMaxTraceBytes = 4.0 * 1024 * 1024 * 1024;
  const double bytes = (static_cast<double>(n_out) + 2.0) * static_cast<double>(names.size()) * sizeof(double);
  if (bytes > kMaxTraceBytes)
    throw std::invalid_argument("dt_out = " + io::format_number(opt.dt_out) + ": the trace would hold " +
                                std::to_string(n_out + 1) + " rows of " + std::to_string(names.size()) +
                                " columns (" + io::format_number(bytes / 1073741824.0) +
                                " GiB), more than the 4 GiB limit; raise dt_out or shorten t_end");
  // A run without a trace (RunControl::keep_trace = false: a sweep's) computes only the output rows
  // its metrics need, those inside the window, as a run with a trace computes them (the same
  // metrics, bit for bit); the others it passes: progress, a stop request, a finite state.
  const bool keep_trace = !spec.control || spec.control->keep_trace;
  if (keep_trace) res.trace.reserve(n_out + 2);
  std::vector<double> row(names.size());
  MetricsAccumulator<double> acc(opt.window_t0, opt.window_t1);
  auto wanted = [&](double t) { return keep_trace || acc.covers(t); };
  auto progress = [&](double t) {
    if (spec.control) {
      spec.control->t.store(t, std::memory_order_relaxed);
      if (spec.control->cancel.load(std::memory_order_relaxed))
        throw RunInterrupted("interrupted at t = " + io::format_number(t));
    }
  };
  auto pass = [&](double t, const typename Loop::PlantState& x) {
    progress(t);
    if (!x.allFinite()) throw SolverFailure("state became non-finite at t = " + io::format_number(t));
  };

  auto record = [&](double t, const typename Loop::PlantState& x, const typename Loop::Probe& p) {
    const double e = x(0) - p.r;
    if (keep_trace) {
      std::size_t j = 0;
      row[j++] = t;
      for (int i = 0; i < nx; ++i)
        if (column[i]) row[j++] = x(i);
      row[j++] = p.r;
      row[j++] = e;
      row[j++] = p.out.u;
      row[j++] = p.out.u_unsat;
      row[j++] = p.friction;
      row[j++] = p.d;
      row[j++] = static_cast<double>(p.out.stage);
      if (nl > 0) {
        double refs[max_loops], etas[max_loops];
        sim_detail::loop_columns(p.out, refs, etas, nl);
        for (int i = 0; i + 1 < nl; ++i) row[j++] = refs[i];
        for (int i = 0; i < nl; ++i) row[j++] = etas[i];
      }
      if (firmware)
        for (int i = 0; i < Loop::ny; ++i) row[j++] = p.measured(i);
      res.trace.add_row(row.data());
    }
    progress(t);
    if (!std::isfinite(e) || !std::isfinite(p.out.u))
      throw SolverFailure("state became non-finite at t = " + io::format_number(t));
    acc.add(t, e, p.out.u, p.out.u != p.out.u_unsat);
  };
  // The output row at t: recorded from probe() where it is wanted, passed elsewhere.
  auto output = [&](double t, const typename Loop::PlantState& x, auto&& probe) {
    if (wanted(t))
      record(t, x, probe());
    else
      pass(t, x);
  };

  // ---- breakpoints: output grid, events, samples ----
  std::vector<double> events = spec.events;
  for (double te : loop.event_times()) events.push_back(te);
  std::sort(events.begin(), events.end());
  events.erase(std::unique(events.begin(), events.end()), events.end());
  const std::vector<double> switch_times = loop.controller().switch_times();
  events.erase(std::remove_if(events.begin(), events.end(), [&](double te) { return !(te > 0.0 && te < opt.t_end); }),
               events.end());
  const double Ts = opt.sample_time;
  auto out_time = [&](std::size_t k) { return k >= n_out ? opt.t_end : static_cast<double>(k) * opt.dt_out; };
  // Output, sample and event grids are computed separately and may differ by rounding: times this
  // close are one instant (never ask the solver for a step of 1e-17).
  auto before = [](double a, double b) { return b - a > 1e-10 * std::max(1.0, std::abs(b)); };

  nlohmann::json solver = {{"integrator", opt.integrator}, {"mode", Ts > 0.0 ? "sampled" : "continuous"}};

  if (Ts <= 0.0) {
    // ================= continuous closed loop =================
    X X0 = loop.initial_state(x0);
    // A copy whose friction mode the stick/slip events may switch and whose schedule the
    // hand-overs advance; both branches integrate it.
    Loop live = loop;
    std::size_t next_switch = 0;
    nlohmann::json switches = nlohmann::json::array();
    auto handle_event = [&](double te, X& Xs) {
      // Hand-overs due at te (several stages may share an instant: each starts in turn, and every
      // bumpless one matches the input the plant had before te).
      bool first = true;
      double u_applied = 0.0;
      while (next_switch < switch_times.size() && !before(te, switch_times[next_switch])) {
        typename Loop::CState xc = Xs.tail(nc);
        double r, dr;
        live.reference().eval(te, r, dr);
        const auto y = Loop::measure(Xs.template head<nx>());
        if (first) u_applied = live.controller().output(te, xc, y, r, dr);
        first = false;
        const bool bumpless = live.controller().on_switch(te, xc, y, r, dr, u_applied);
        Xs.tail(nc) = xc;
        switches.push_back({{"t", te}, {"stage", live.controller().active()}, {"bumpless", bumpless}});
        solver["switch_time"] = te;  // the last hand-over (what a figure marks)
        solver["switch_bumpless"] = bumpless;
        ++next_switch;
      }
    };
    // Stick/slip by events: exact ("events"), or the Karnopp band's phases ("band-events").
    const bool exact = opt.stick_slip == "events" || opt.stick_slip == "band-events";
    const bool band_edges = opt.stick_slip == "band-events";
    const bool limit_events = opt.saturation == "events";
    sim_detail::LimitTracker<Loop> limits(live, opt.rtol, opt.integrator);
    // Element modes of the friction model (GMS): settled at the start, after every RK4 step and at
    // the CVODE roots where one changes.
    constexpr bool modes = has_friction_modes<typename Loop::PlantType>::value;
    long mode_switches = 0;
    if (settle_friction_modes(live.plant(), X0)) ++mode_switches;
    sim_detail::StickSlipTracker<Loop> stick_slip(live, opt.integrator, band_edges);
    if (exact) {
      if (!stick_slip.available)
        throw std::invalid_argument("stick_slip = '" + opt.stick_slip +
                                    "': this scenario's friction has no stiction to track (only 'band' applies)");
      if (opt.integrator == "rk4")
        throw std::invalid_argument("stick_slip = '" + opt.stick_slip +
                                    "': needs integrator = cvode, dop853, dopri5 or rodas4");
      stick_slip.settle(0.0, X0, false);
    }
    if (limit_events) {
      if (opt.integrator == "rk4")
        throw std::invalid_argument("saturation = 'events': needs integrator = cvode, dop853, dopri5 or rodas4");
      limits.settle(0.0, X0, false);
    }
    output(0.0, X0.template head<nx>(), [&] { return live.probe(0.0, X0, keep_trace); });
    std::size_t ev = 0;
    // Where an adaptive solver stops inside the run, at (t_at, Xs): a known event due there, a
    // located stick/slip transition, an actuator-limit root, or a root that changes nothing.
    // Settles every hybrid mode there and says whether the integrator restarts.
    auto settle_stop = [&](double t_at, X& Xs, bool event_due, bool transition, bool limit_root) {
      if (event_due) handle_event(events[ev++], Xs);
      bool restart = event_due || transition;
      // The limits first (a new stage has its own; the stick/slip decision looks at the applied
      // force), and again after a friction mode change, which changes the fields they rest on.
      if (limit_events && (event_due || limit_root) && limits.settle(t_at, Xs, limit_root && !event_due))
        restart = true;
      const bool stuck_or_freed = exact && stick_slip.settle(t_at, Xs, transition);
      const bool modes_switched = settle_friction_modes(live.plant(), Xs);
      if (modes_switched) {  // a root where no mode changes needs no restart
        ++mode_switches;
        restart = true;
      }
      if (limit_events && (stuck_or_freed || modes_switched) && limits.settle(t_at, Xs, false)) restart = true;
      return restart;
    };
    if (opt.integrator == "rk4") {
      X Xs = X0;
      long steps = 0;
      double h_max = 0.0;  // the longest step taken: dt, or less where an output or event time ends a step
      auto f = [&live](double t, const X& x, X& dx) { live.deriv_remembering(t, x, dx); };
      double t = 0.0;
      for (std::size_t k = 1; k <= n_out; ++k) {
        const double tk = out_time(k);
        while (before(t, tk)) {
          const bool at_event = ev < events.size() && !before(tk, events[ev]);
          const double tb = at_event ? events[ev] : tk;
          if (before(t, tb)) {
            const auto n = static_cast<int>(std::max(1.0, std::ceil((tb - t) / opt.dt - 1e-9)));
            if constexpr (modes) {
              const double h = (tb - t) / n;
              for (int i = 0; i < n; ++i) {
                rk4_integrate(f, t + i * h, i + 1 == n ? tb : t + (i + 1) * h, Xs, 1);
                if (settle_friction_modes(live.plant(), Xs)) ++mode_switches;
              }
            } else {
              rk4_integrate(f, t, tb, Xs, n);
            }
            steps += n;
            h_max = std::max(h_max, (tb - t) / n);
          }
          t = tb;
          if (at_event) handle_event(events[ev++], Xs);
        }
        if (!Xs.allFinite())
          throw SolverFailure("rk4: state became non-finite before t = " + io::format_number(tk) +
                              " (step dt = " + io::format_number(opt.dt) + " too large for this stiffness?)");
        output(tk, Xs.template head<nx>(), [&] { return live.probe(tk, Xs, keep_trace); });
      }
      solver["steps"] = steps;
      solver["rhs_evals"] = 4 * steps;
      solver["dt"] = opt.dt;
      solver["dt_max_used"] = h_max;
    } else if (opt.integrator == "dop853" || opt.integrator == "dopri5" || opt.integrator == "rodas4") {
      // Adaptive one-step methods (DOP853, DOPRI5 or RODAS: one driver, `ode` any); outputs from the
      // dense output of the step that covers them. An event time ends a step exactly: the outputs
      // before it come from the step's dense output, the event is handled, and the integrator
      // restarts there. The transitions of the hybrid modes (exact stick/slip, actuator limits)
      // are located on the dense output, with the root functions CVODE gets, and cut the step
      // there; the element modes (GMS) are settled after every accepted step.
      auto f = [&live](double t, const X& x, X& dx) { live.deriv(t, x, dx); };
      const auto atol = sim_detail::dop853_atol<X>(atol_for(static_cast<int>(X0.size())));
      auto run_explicit = [&](auto& ode) {
        sim_detail::LoopRhs<Loop> hybrid{&live};
        hybrid.stick_slip_roots = exact;
        hybrid.band_edges = band_edges;
        hybrid.limit_roots = limit_events;
        Dop853Roots<X, 4> roots(hybrid.count());
        // a mode that lasts longer than an output interval (or max_step, if shorter) is found,
        // however long the step that spans it (a stuck body's steps grow to seconds while its
        // applied force follows r(t))
        roots.set_max_gap(std::min(opt.dt_out, opt.max_step));
        auto g = [&hybrid](double t, const X& x, double* out) { sim_detail::loop_root_values(hybrid, t, x, out); };
        roots.start(0.0, X0, g);
        auto next_stop = [&] { return ev < events.size() ? events[ev] : opt.t_end; };
        std::size_t k = 1;
        X xo = X0;
        // Records the outputs before tb (inclusive: up to tb) from the last step, or from the
        // state a restart at tb set.
        auto flush = [&](double tb, bool inclusive) {
          while (k <= n_out) {
            const double tk = out_time(k);
            if (inclusive ? before(tb, tk) : !before(tk, tb)) break;
            if (wanted(tk)) {  // the dense output only where a row is wanted
              ode.interpolate(std::min(tk, ode.t()), xo);
              record(tk, xo.template head<nx>(), live.probe(tk, xo, keep_trace));
            } else {
              pass(tk, ode.state().template head<nx>());
            }
            ode.reset_work();
            ++k;
          }
        };
        while (k <= n_out) {
          const double stop = next_stop();
          const Dop853Status st = ode.step(stop);
          if (st != Dop853Status::ok)
            sim_detail::throw_one_step_failure(st, ode, out_time(k), opt.max_steps, sim_detail::way_out(auto_attempt));
          // Every crossing in the step, earliest first, until one restarts the integrator.
          for (bool crossed = roots.check(ode, g);;) {
            const bool reached = ev < events.size() && !before(ode.t(), stop);
            // A crossing at a known event is the event's business (as under CVODE); one before it
            // cuts the step there.
            const bool cut = crossed && (!reached || before(roots.t(), stop));
            const double t_at = cut ? roots.t() : ode.t();
            X Xs = cut ? roots.state() : ode.state();
            const bool event_due = reached && !cut;
            const bool transition =
                exact && !event_due && ((cut && roots.found_in(0, 2)) || stick_slip.broke_away(t_at, Xs));
            const bool limit_root = limit_events && cut && roots.found_in(hybrid.limit_offset(), 2);
            flush(t_at, false);
            bool restart = false;
            if (event_due || transition || limit_root) {
              restart = settle_stop(t_at, Xs, event_due, transition, limit_root);
            } else if (!cut && settle_friction_modes(live.plant(), Xs)) {
              ++mode_switches;
              restart = true;
              if (limit_events) limits.settle(t_at, Xs, false);
            }
            if (restart) {
              ode.reinit(t_at, Xs);
              roots.start(t_at, Xs, g);
              break;
            }
            if (!cut) break;
            crossed = roots.resume(ode, g);  // nothing changed there: the rest of the step
          }
          flush(ode.t(), true);
        }
        const auto& st = ode.stats();
        solver["steps"] = st.steps;
        solver["rhs_evals"] = st.rhs_evals;
        if constexpr (std::is_same_v<std::decay_t<decltype(st)>, Rodas4Stats>)
          solver["stats"] = sim_detail::rodas4_stats_json(st);
        else
          solver["stats"] = sim_detail::dop853_stats_json(st);
        solver["rtol"] = opt.rtol;
        solver["atol"] = opt.atol;
      };
      if (opt.integrator == "dop853") {
        Dop853<decltype(f), X> ode(f, 0.0, X0, atol, sim_detail::dop853_options(opt));
        run_explicit(ode);
      } else if (opt.integrator == "rodas4") {
        // the closed loop's Jacobian as CVODE gets it (the plant's, the controller's by differences)
        Rodas4<sim_detail::LoopRhs<Loop>, X> ode(sim_detail::LoopRhs<Loop>{&live}, 0.0, X0, atol,
                                                 sim_detail::rodas4_options(opt));
        run_explicit(ode);
      } else {
        Dopri5<decltype(f), X> ode(f, 0.0, X0, atol, sim_detail::dopri5_options(opt));
        run_explicit(ode);
      }
      solver["atol_per_state"] = atol_for(static_cast<int>(X0.size()));
    } else {
      CvodeOptions co = sim_detail::cvode_options(opt);
      co.atol_vec = atol_for(static_cast<int>(X0.size()));
      sim_detail::LoopRhs<Loop> rhs{&live};
      rhs.stick_slip_roots = exact;
      rhs.band_edges = band_edges;
      rhs.mode_roots = friction_mode_root_count<typename Loop::PlantType>();
      rhs.limit_roots = limit_events;
      CvodeOde<sim_detail::LoopRhs<Loop>> ode(rhs, 0.0, X0, co);
      auto& cv = ode.solver();
      // Output times are interpolated (CV_NORMAL); only discontinuities stop the solver: the stop
      // time is always the next event (or t_end), so no step ever straddles a switch.
      auto next_stop = [&] { return ev < events.size() ? events[ev] : opt.t_end; };
      cv.set_stop_time(next_stop());
      if (rhs.count() > 0) {  // every root set crosses zero downwards at its transition
        const std::vector<int> falling(static_cast<std::size_t>(rhs.count()), -1);
        cv.set_roots(rhs.count(), &sim_detail::loop_roots<Loop>, falling.data());
      }
      bool stepped = false;  // a step since the last (re)start: the interpolant exists
      for (std::size_t k = 1; k <= n_out; ++k) {
        const double tk = out_time(k);
        long roots_here = 0;
        while (before(cv.t(), tk)) {
          const bool at_event = ev < events.size() && !before(tk, events[ev]);
          const double tb = at_event ? events[ev] : tk;
          CvodeStatus status = CvodeStatus::reached;
          try {
            if (before(cv.t(), tb)) {
              status = ode.advance(tb);
              stepped = true;
            }
          } catch (const CvodeError& e) {
            throw SolverFailure(std::string("cvode: ") + e.what() + sim_detail::limit_hint(live, cv.t(), ode.state(), opt));
          }
          const bool event_due = at_event && !before(cv.t(), tb);
          // A root at a known event is the event's business: the root functions there already
          // see the next controller, whose state handle_event has not set yet.
          const bool transition =
              exact && !event_due &&
              (sim_detail::root_in(cv, status, 0, 2) || stick_slip.broke_away(cv.t(), ode.state()));
          const bool mode_root = modes && sim_detail::root_in(cv, status, rhs.mode_offset(), rhs.mode_roots);
          const bool limit_root = limit_events && !event_due && sim_detail::root_in(cv, status, rhs.limit_offset(), 2);
          if (!event_due && !transition && !mode_root && !limit_root) continue;
          // Root returns that change nothing still end CVODE's call, and with it its step budget:
          // count them, so that root functions crossing zero again and again cannot run forever.
          if (status == CvodeStatus::root && ++roots_here > opt.max_steps)
            throw SolverFailure("cvode: " + std::to_string(roots_here) + " root returns at t = " +
                                io::format_number(cv.t()) + " before the output at t = " + io::format_number(tk) +
                                " (max_steps); root functions cross zero again and again there");
          X Xs = ode.state();
          const double t_restart = event_due ? tb : cv.t();
          if (!settle_stop(t_restart, Xs, event_due, transition, limit_root)) continue;
          ode.reinit(t_restart, Xs);
          stepped = false;
          cv.set_stop_time(next_stop());
        }
        const X Xs = ode.state();
        output(tk, Xs.template head<nx>(), [&] {
          auto p = live.probe(tk, Xs, keep_trace);
          // The F column from the interpolated rates of the friction states (not from z: see
          // LuGre::force_at_rate); right after a restart there is no interpolant yet.
          if constexpr (sim_detail::has_rate_force<typename Loop::PlantType>::value)
            if (stepped && keep_trace) {
              const X dX = ode.dky(tk, 1);
              p.friction = live.plant().friction_force_at_rate(Xs.template head<nx>(), dX.template head<nx>(),
                                                               p.out.u, p.d);
            }
          return p;
        });
      }
      const CvodeStats st = ode.stats();
      solver["stats"] = sim_detail::stats_json(st);
      solver["steps"] = st.steps;
      solver["rhs_evals"] = st.total_rhs_evals();
      solver["rtol"] = opt.rtol;
      solver["atol"] = opt.atol;
      solver["atol_per_state"] = co.atol_vec;  // friction states scaled to their range
    }
    if (exact) solver["stick_slip"] = stick_slip.summary();
    if (limit_events) solver["saturation"] = limits.summary();
    if (!switches.empty()) solver["switches"] = switches;
    if (modes) solver["friction_mode_switches"] = mode_switches;
  } else {
    // ================= sampled-data loop =================
    using PX = typename Loop::PlantState;
    typename Loop::Controller ctrl = loop.controller();
    PX x = x0;
    double r0, dr0;
    loop.reference().eval(0.0, r0, dr0);
    // What the controller sees: the plant's outputs, or (firmware) their sensors and differentiator.
    typename Loop::Sensing meas = loop.measurement();
    auto measured = [&](bool first) {
      const typename Loop::Measurement yt = Loop::measure(x);
      if (!firmware) return yt;
      return first ? meas.reset(yt) : meas.sample(yt, Ts);
    };
    const typename Loop::Measurement y_first = measured(true);
    ctrl.reset(y_first, r0);
    double u = 0.0;
    typename Loop::Probe probe;
    bool first_sample = true;
    auto sample = [&](double t) {
      double r, dr;
      loop.reference().eval(t, r, dr);
      const typename Loop::Measurement ym = first_sample ? y_first : measured(false);
      first_sample = false;
      u = ctrl.step(ym, r, dr, Ts);
      probe.out = ctrl.last_output();
      probe.measured = ym;
    };
    // The friction states' rates where CVODE last stopped (before any restart there), for the F
    // column (see LuGre::force_at_rate).
    bool have_rate = false, cv_stepped = false;
    double rate_t = 0.0;
    PX rate = x;
    auto make_probe = [&](double t) {
      typename Loop::Probe p = probe;
      loop.reference().eval(t, p.r, p.dr);
      if (!keep_trace) {  // the metrics read r and the held output only (as DynLoop::probe)
        p.d = p.friction = std::numeric_limits<double>::quiet_NaN();
        return p;
      }
      p.d = loop.disturbance().value(t);
      if constexpr (sim_detail::has_rate_force<typename Loop::PlantType>::value) {
        if (have_rate && rate_t == t) {
          p.friction = loop.plant().friction_force_at_rate(x, rate, u, p.d);
          return p;
        }
      }
      p.friction = loop.plant().friction_force(x, u, p.d);
      return p;
    };
    // Breakpoints: samples j*Ts, events; outputs are read between them.
    std::size_t ev = 0, j = 1;
    auto next_sample = [&]() { return static_cast<double>(j) * Ts; };
    sample(0.0);
    output(0.0, x, [&] { return make_probe(0.0); });
    std::optional<CvodeOde<sim_detail::HeldRhs<Loop>>> ode;
    std::optional<Dop853<sim_detail::HeldRhs<Loop>, PX>> dop;
    std::optional<Dopri5<sim_detail::HeldRhs<Loop>, PX>> dp5;
    std::optional<Rodas4<sim_detail::HeldRhs<Loop>, PX>> ros;  // one of the four, or none (rk4)
    long rk_steps = 0;
    constexpr bool modes = has_friction_modes<typename Loop::PlantType>::value;
    long mode_switches = 0;
    if (settle_friction_modes(loop.plant(), x)) ++mode_switches;
    if (opt.integrator == "cvode") {
      CvodeOptions co = sim_detail::cvode_options(opt);
      co.atol_vec = atol_for(static_cast<int>(x.size()));
      ode.emplace(sim_detail::HeldRhs<Loop>{&loop, &u}, 0.0, x, co);
      sim_detail::set_friction_mode_roots<CvodeOde<sim_detail::HeldRhs<Loop>>, typename Loop::PlantType>(*ode);
    } else if (opt.integrator == "dop853") {
      const auto atol = sim_detail::dop853_atol<PX>(atol_for(static_cast<int>(x.size())));
      dop.emplace(sim_detail::HeldRhs<Loop>{&loop, &u}, 0.0, x, atol, sim_detail::dop853_options(opt));
    } else if (opt.integrator == "dopri5") {
      const auto atol = sim_detail::dop853_atol<PX>(atol_for(static_cast<int>(x.size())));
      dp5.emplace(sim_detail::HeldRhs<Loop>{&loop, &u}, 0.0, x, atol, sim_detail::dopri5_options(opt));
    } else if (opt.integrator == "rodas4") {
      // A one-step method goes on with its step across a sample (no restart at order 1)
      const auto atol = sim_detail::dop853_atol<PX>(atol_for(static_cast<int>(x.size())));
      ros.emplace(sim_detail::HeldRhs<Loop>{&loop, &u}, 0.0, x, atol, sim_detail::rodas4_options(opt));
    }
    // Steps DOP853, DOPRI5 or RODAS up to tb, never past t_break (the next sample or event); an output
    // before it comes from the dense output. Element modes (GMS) are settled after every step,
    // once its outputs are read.
    auto advance_explicit = [&](auto& d, double tb, double t_break) {
      auto settle = [&] {
        if constexpr (modes) {
          PX xr = d.state();
          if (!settle_friction_modes(loop.plant(), xr)) return;
          ++mode_switches;
          d.reinit(d.t(), xr);
        }
      };
      d.reset_work();
      while (before(d.t(), tb)) {
        const Dop853Status st = d.step(t_break);
        if (st != Dop853Status::ok) sim_detail::throw_one_step_failure(st, d, tb, opt.max_steps, sim_detail::way_out(auto_attempt));
        if (before(d.t(), tb)) settle();
      }
      d.interpolate(std::min(tb, d.t()), x);
      settle();
      if (!before(tb, d.t())) x = d.state();
    };
    double t = 0.0;
    // tb: where to go now (an output, sample or event time); t_break: the next sample or event,
    // which the solver must not step past (the held input or the plant changes there).
    auto advance_to = [&](double tb, double t_break) {
      if (ode) {
        ode->solver().set_stop_time(t_break);
        try {
          while (before(ode->t(), tb)) {
            const CvodeStatus st = ode->advance(tb);
            cv_stepped = true;
            if (!modes || st != CvodeStatus::root) continue;
            PX xr = ode->state();
            if (!settle_friction_modes(loop.plant(), xr)) continue;
            ++mode_switches;
            ode->reinit(ode->t(), xr);
            cv_stepped = false;
            ode->solver().set_stop_time(t_break);
          }
        } catch (const CvodeError& e) {
          throw SolverFailure(std::string("cvode: ") + e.what());
        }
        x = ode->state();
        if constexpr (sim_detail::has_rate_force<typename Loop::PlantType>::value) {
          have_rate = cv_stepped;
          if (have_rate) {
            rate = ode->dky(tb, 1);
            rate_t = tb;
          }
        }
      } else if (dop) {
        advance_explicit(*dop, tb, t_break);
      } else if (dp5) {
        advance_explicit(*dp5, tb, t_break);
      } else if (ros) {
        advance_explicit(*ros, tb, t_break);
      } else {
        auto f = [&](double tt, const PX& xs, PX& dx) { loop.held_deriv(tt, xs, u, dx); };
        const auto n = static_cast<int>(std::max(1.0, std::ceil((tb - t) / opt.dt - 1e-9)));
        if constexpr (modes) {
          const double h = (tb - t) / n;
          for (int i = 0; i < n; ++i) {
            rk4_integrate(f, t + i * h, i + 1 == n ? tb : t + (i + 1) * h, x, 1);
            if (settle_friction_modes(loop.plant(), x)) ++mode_switches;
          }
        } else {
          rk4_integrate(f, t, tb, x, n);
        }
        rk_steps += n;
      }
      t = tb;
    };
    for (std::size_t k = 1; k <= n_out; ++k) {
      const double tk = out_time(k);
      while (before(t, tk)) {
        double t_break = std::min(next_sample(), opt.t_end);
        if (ev < events.size() && events[ev] < t_break) t_break = events[ev];
        const double tb = before(tk, t_break) ? tk : t_break;  // an output this close to a sample is the sample
        if (before(t, tb)) advance_to(tb, t_break);
        t = tb;
        bool restart = false;
        if (ev < events.size() && !before(t, events[ev])) {
          ++ev;
          restart = true;
        }
        if (!before(t, next_sample())) {
          sample(t);
          ++j;
          restart = true;
        }
        if (restart && ode) {
          ode->reinit(t, x);
          cv_stepped = false;
        }
        if (restart && dop) dop->reinit(t, x);
        if (restart && dp5) dp5->reinit(t, x);
        if (restart && ros) ros->reinit(t, x);
      }
      if (!x.allFinite())
        throw SolverFailure(opt.integrator + ": the plant's state became non-finite before t = " +
                            io::format_number(tk) +
                            (opt.integrator == "rk4" ? " (step dt = " + io::format_number(opt.dt) +
                                                           " too large for this stiffness?)"
                                                     : std::string()));
      output(tk, x, [&] { return make_probe(tk); });
    }
    if (ode || dop || dp5 || ros) {  // the plant's tolerances between samples (the controller's states are held)
      solver["rtol"] = opt.rtol;
      solver["atol"] = opt.atol;
      solver["atol_per_state"] = atol_for(static_cast<int>(x.size()));
    }
    if (ode) {
      const CvodeStats st = ode->stats();
      solver["stats"] = sim_detail::stats_json(st);
      solver["steps"] = st.steps;
      solver["rhs_evals"] = st.total_rhs_evals();
    } else if (dop || dp5) {
      const Dop853Stats& st = dop ? dop->stats() : dp5->stats();
      solver["stats"] = sim_detail::dop853_stats_json(st);
      solver["steps"] = st.steps;
      solver["rhs_evals"] = st.rhs_evals;
    } else if (ros) {
      const Rodas4Stats& st = ros->stats();
      solver["stats"] = sim_detail::rodas4_stats_json(st);
      solver["steps"] = st.steps;
      solver["rhs_evals"] = st.rhs_evals;
    } else {
      solver["steps"] = rk_steps;
      solver["rhs_evals"] = 4 * rk_steps;
    }
    solver["sample_time"] = Ts;
    if (modes) solver["friction_mode_switches"] = mode_switches;
    nlohmann::json switches = nlohmann::json::array();
    for (const auto& sw : ctrl.switch_log()) {
      switches.push_back({{"t", sw.t}, {"stage", sw.stage}, {"bumpless", sw.bumpless}});
      solver["switch_time"] = sw.t;
      solver["switch_bumpless"] = sw.bumpless;
    }
    if (!switches.empty()) solver["switches"] = switches;
  }

  const Metrics<double> m = acc.result();
  res.metrics = {{"window", {m.t_begin, m.t_end}},
                 {"iae", m.iae},
                 {"ise", m.ise},
                 {"itae", m.itae},
                 {"rms_error", m.rms},
                 {"max_abs_error", m.max_abs_error},
                 {"chattering", m.chattering},
                 {"control_energy", m.control_energy},
                 {"saturated_fraction", m.saturated_fraction}};
  res.solver = solver;
  res.options = options_to_json(opt);
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}
}  // namespace sim_detail

/// Runs the loop from plant state x0 with settings opt (from resolve_options) and returns its trace,
/// metrics and solver record.
///
/// integrator = auto runs DOPRI5 with its stiffness test. Where the test fires, or DOPRI5 fails
/// otherwise (its step budget, a state that is not finite), the whole run starts again from t = 0
/// under a stiff method: CVODE for a continuous loop, RODAS for a sampled one (between samples the
/// plant alone runs with its input held, and a one-step method carries its step across the samples
/// where BDF restarts at order 1). A loop DOPRI5 finishes gets DOPRI5's trace, any other the stiff
/// method's, each to the bit. The solver record says which ran and why (solver.integrator,
/// solver.auto, with the attempt's work); the options record is the one asked for, "auto"
/// included, so a rerun from it decides the same way.
template <typename Loop>
RunResult simulate(const Loop& loop, const typename Loop::PlantState& x0, const RunSettings& opt, const SimSpec& spec) {
  if (opt.integrator != "auto") return sim_detail::simulate_with(loop, x0, opt, spec, false);
  const auto wall0 = std::chrono::steady_clock::now();
  RunSettings o = opt;
  o.integrator = "dopri5";
  RunResult res;
  nlohmann::json record;
  std::string why;  // why DOPRI5's run was not the result
  auto failed = [&](const std::string& what) {
    why = "dopri5 failed (" + what + ")";
    record = {{"dopri5_failure", what}};
  };
  auto work = [&record](const OneStepFailure& e) {
    record["dopri5_steps"] = e.steps;
    record["dopri5_rhs_evals"] = e.rhs_evals;
  };
  try {
    res = sim_detail::simulate_with(loop, x0, o, spec, true);
    record = {{"ran", "dopri5"}, {"note", "integrator = auto: dopri5 ran to the end"}};
  } catch (const StiffnessDetected& s) {
    why = "dopri5 found the loop stiff at t = " + io::format_number(s.t) + " (|h lambda| = " +
          io::format_number(s.hlamb) + ")";
    record = {{"stiff_at", s.t}, {"h_lambda", s.hlamb}};
    work(s);
  } catch (const OneStepFailure& e) {  // its step budget, a step that shrank to nothing, a non-finite state
    failed(e.what());
    work(e);
  } catch (const SolverFailure& e) {  // the loop runner's own checks (a non-finite state at a sample)
    failed(e.what());
  }
  if (!why.empty()) {
    record["dopri5_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    o.integrator = opt.sample_time > 0.0 ? "rodas4" : "cvode";
    try {
      res = sim_detail::simulate_with(loop, x0, o, spec, false);
    } catch (const SolverFailure& e) {
      throw SolverFailure("integrator = auto (" + o.integrator + ", after " + why + "): " + e.what());
    }
    record["ran"] = o.integrator;
    record["note"] = "integrator = auto: " + why + ", ran " + o.integrator + " from t = 0";
  }
  res.solver["auto"] = record;
  res.options = options_to_json(opt);  // as asked: auto, and kernels on a continuous loop (DOPRI5 does not use them)
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace frictionctl
