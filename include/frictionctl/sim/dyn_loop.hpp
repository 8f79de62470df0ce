// A closed loop composed at run time: a compiled plant (with its friction model) under a schedule of
// controllers picked by name, driven by signal sums. What a loop description (sim/loop.hpp) builds.
//
// The plant stays a concrete type, so its right-hand side and Jacobian are compiled as in the
// embedded ClosedLoop. The controllers sit behind a thin virtual boundary (one call per evaluation:
// AnyController), because a schedule may chain any of them; their states are one runtime-sized
// vector with a fixed capacity (no heap in the right-hand side), laid out stage after stage.
//
// Schedule semantics (the chapter's switch-on at t = 50, 15 and 100, generalised to any number of
// stages): stage k drives the plant from its t_on until the next stage's t_on. While it does, every
// later stage that can (a cascade's observers) tracks the plant under the input actually applied,
// so it is warm when its turn comes; the others hold still. At a hand-over the simulator calls
// on_switch(), which starts the incoming stage and, if its `bumpless` flag is set, lets it match
// the outgoing stage's last output. The active stage is state of the schedule, switched only by
// on_switch(): a solver step that ends at a hand-over is integrated entirely with the law that holds
// before it, whatever times its stages are evaluated at.
//
// Not embedded: virtual calls, shared_ptr, std::vector.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "frictionctl/control/saturation.hpp"
#include "frictionctl/control/sensor.hpp"
#include "frictionctl/control/switcher.hpp"
#include "frictionctl/core/types.hpp"
#include "frictionctl/sim/signal.hpp"

namespace frictionctl {

/// Capacity of a schedule's controller state (all stages together).
inline constexpr int kMaxControllerStates = 24;

/// What any controller reports besides u: for a cascade, its per-loop references and estimates.
template <int N>
struct AnyOutput {
  double u = 0.0;
  double u_unsat = 0.0;
  int stage = 0;  ///< index of the schedule stage in control
  int loops = 0;  ///< number of cascade loops whose ref/eta are set (0: not a cascade)
  Vec<double, N> ref = Vec<double, N>::Zero();
  Vec<double, N> eta = Vec<double, N>::Zero();
};

/// A controller measuring y_1..y_N, behind a virtual boundary. States are passed as raw pointers to
/// nc() doubles. All methods are const: one instance can be shared by copies of a loop and threads.
template <int N>
class AnyController {
 public:
  using Measurement = Vec<double, N>;
  virtual ~AnyController() = default;
  virtual const char* type() const noexcept = 0;
  virtual int nc() const noexcept = 0;
  virtual int loops() const noexcept = 0;
  /// Has observers that can follow the plant while another controller drives it.
  virtual bool can_track() const noexcept = 0;
  /// `known`: the known parts of the loops' drifts (model-based compensation; zeros for none),
  /// used by controllers that can cancel them (the cascade), ignored by the others. `limit`: the
  /// side of the actuator limits a hybrid simulator has fixed (LimitSide::automatic: none).
  virtual void evaluate(double t, const double* xc, const Measurement& y, double r, double dr, double* dxc,
                        AnyOutput<N>& out, const Measurement& known, const LimitMode<double>& limit) const noexcept = 0;
  /// The actuator limits [u_min, u_max] (infinite for a controller without them).
  virtual void limits(double& u_min, double& u_max) const noexcept = 0;
  /// Integrals under conditional integration at the limits (anti_windup on): what makes the limits
  /// switch the vector field, and what saturation = "events" handles. A law without (twisting,
  /// the null controller, anti_windup off) keeps its limits as written.
  virtual bool conditional_integration() const noexcept = 0;
  virtual void track(const double* xc, const Measurement& y, double u_applied, double* dxc,
                     const Measurement& known) const noexcept = 0;
  virtual void initial_state(const Measurement& y0, double r0, double* xc) const noexcept = 0;
  virtual bool match_output(double* xc, const Measurement& y, double r, double dr, double u_target,
                            const Measurement& known) const noexcept = 0;
  /// One sample of the sampled form: the law at the sample and the states advanced in place by
  /// the controller's discretisation (explicit Euler, or its implicit form when configured).
  virtual void discrete_step(double t, double* xc, const Measurement& y, double r, double dr, double h,
                             AnyOutput<N>& out, const Measurement& known) const noexcept = 0;
  /// Whether evaluate() uses `known`.
  virtual bool uses_known() const noexcept = 0;
};

/// A friction curve F(v) behind a virtual boundary: what a model-based feed-forward evaluates.
class FrictionCurve {
 public:
  virtual ~FrictionCurve() = default;
  virtual double steady_force(double v) const noexcept = 0;
};
template <typename M>
class FrictionCurveModel final : public FrictionCurve {
 public:
  explicit FrictionCurveModel(const M& m) : m_(m) {}
  double steady_force(double v) const noexcept override { return m_.steady_force(v); }

 private:
  M m_;
};

/// Model-based friction feed-forward: a friction model's steady force at the measured velocity
/// y_{channel+1}, as the known drift -F(v)/inertia of that loop. Inside |v| < band the force is
/// taken linear through 0 (band = 0: the model's own jump at v = 0).
struct FrictionFeedforward {
  std::shared_ptr<const FrictionCurve> curve;
  double inertia = 1.0;  ///< nominal mass or inertia the force acts on
  double band = 0.0;     ///< smoothing band around v = 0 [velocity unit]
  int channel = 1;       ///< 0-based index of the velocity in the chain (y2)

  double force(double v) const noexcept {
    if (!curve) return 0.0;
    if (band > 0.0 && std::abs(v) < band) return curve->steady_force(band) * v / band;
    return curve->steady_force(v);
  }
  template <int N>
  Vec<double, N> known(const Vec<double, N>& y) const noexcept {
    Vec<double, N> k = Vec<double, N>::Zero();
    if (curve && channel < N) k(channel) = -force(y(channel)) / inertia;
    return k;
  }
};

namespace dyn_detail {
template <typename O, typename = void>
struct has_loops : std::false_type {};
template <typename O>
struct has_loops<O, std::void_t<decltype(std::declval<const O&>().ref), decltype(std::declval<const O&>().eta)>>
    : std::true_type {};
/// Controllers whose evaluate() takes the known drifts (the cascade).
template <typename C, typename = void>
struct takes_known : std::false_type {};
template <typename C>
struct takes_known<C, std::void_t<decltype(std::declval<const C&>().evaluate(
                          0.0, std::declval<const typename C::CState&>(), std::declval<const typename C::Measurement&>(),
                          0.0, 0.0, std::declval<typename C::CState&>(), std::declval<const typename C::Measurement&>()))>>
    : std::true_type {};
/// Controllers with integrals under conditional integration, whose evaluate() takes a LimitMode
/// (the cascade takes it after `known`).
template <typename C, typename = void>
struct takes_limit_mode : std::false_type {};
template <typename C>
struct takes_limit_mode<C, std::void_t<decltype(std::declval<const C&>().evaluate(
                               0.0, std::declval<const typename C::CState&>(),
                               std::declval<const typename C::Measurement&>(), 0.0, 0.0,
                               std::declval<typename C::CState&>(), std::declval<const LimitMode<double>&>()))>>
    : std::true_type {};
/// Controllers with actuator limits.
template <typename C, typename = void>
struct has_limits : std::false_type {};
template <typename C>
struct has_limits<C, std::void_t<decltype(std::declval<const C&>().params().u_min),
                                 decltype(std::declval<const C&>().params().u_max)>> : std::true_type {};
}  // namespace dyn_detail

/// Any library controller C (Cascade, Twisting, SuperTwisting, Pid, NullController) as an AnyController.
template <typename C>
class ControllerModel final : public AnyController<C::ny> {
 public:
  static constexpr int N = C::ny;
  using Measurement = Vec<double, N>;
  using CS = typename C::CState;
  explicit ControllerModel(const C& c) : c_(c) {}
  const C& controller() const noexcept { return c_; }

  const char* type() const noexcept override { return C::name; }
  int nc() const noexcept override { return C::nc; }
  int loops() const noexcept override {
    if constexpr (dyn_detail::has_loops<typename C::Output>::value)
      return static_cast<int>(decltype(C::Output::ref)::RowsAtCompileTime);
    else
      return 0;
  }
  bool can_track() const noexcept override { return detail::has_track<C>::value; }

  bool uses_known() const noexcept override { return dyn_detail::takes_known<C>::value; }
  void evaluate(double t, const double* xc, const Measurement& y, double r, double dr, double* dxc,
                AnyOutput<N>& out, const Measurement& known, const LimitMode<double>& limit) const noexcept override {
    const CS x = state(xc);
    if constexpr (dyn_detail::takes_known<C>::value) {
      // The cascade writes its rates in place: through a local copy, its element-wise stores
      // followed by the copy's wide loads stall store forwarding (measured: 2/3 of track()).
      Eigen::Map<CS> d(dxc);
      copy_output(c_.evaluate(t, x, y, r, dr, d, known, limit), out);
    } else {
      CS d;
      if constexpr (dyn_detail::takes_limit_mode<C>::value) {
        copy_output(c_.evaluate(t, x, y, r, dr, d, limit), out);
      } else {
        copy_output(c_.evaluate(t, x, y, r, dr, d), out);
        // No integrals to freeze (twisting): the limit mode only decides the input.
        if constexpr (dyn_detail::has_limits<C>::value)
          if (limit.side != LimitSide::automatic)
            out.u = limited(out.u_unsat, double(c_.params().u_min), double(c_.params().u_max), limit);
      }
      store(d, dxc);
    }
  }
  bool conditional_integration() const noexcept override {
    if constexpr (dyn_detail::takes_known<C>::value || dyn_detail::takes_limit_mode<C>::value)
      return c_.params().anti_windup;
    else
      return false;
  }
  void limits(double& u_min, double& u_max) const noexcept override {
    if constexpr (dyn_detail::has_limits<C>::value) {
      u_min = c_.params().u_min;
      u_max = c_.params().u_max;
    } else {
      u_min = -std::numeric_limits<double>::infinity();
      u_max = std::numeric_limits<double>::infinity();
    }
  }
  void track(const double* xc, const Measurement& y, double u_applied, double* dxc,
             const Measurement& known) const noexcept override {
    if constexpr (detail::has_track<C>::value) {
      if constexpr (dyn_detail::takes_known<C>::value) {
        Eigen::Map<CS> d(dxc);  // in place, as in evaluate()
        c_.track(state(xc), y, u_applied, d, known);
      } else {
        CS d;
        c_.track(state(xc), y, u_applied, d);
        store(d, dxc);
      }
    } else {
      (void)known;
      for (int i = 0; i < C::nc; ++i) dxc[i] = 0.0;
    }
  }
  void initial_state(const Measurement& y0, double r0, double* xc) const noexcept override {
    store(c_.initial_state(y0, r0), xc);
  }
  bool match_output(double* xc, const Measurement& y, double r, double dr, double u_target,
                    const Measurement& known) const noexcept override {
    CS x = state(xc);
    bool ok;
    if constexpr (dyn_detail::takes_known<C>::value) ok = c_.match_output(x, y, r, dr, u_target, known);
    else ok = ((void)known, c_.match_output(x, y, r, dr, u_target));
    store(x, xc);
    return ok;
  }
  void discrete_step(double t, double* xc, const Measurement& y, double r, double dr, double h,
                     AnyOutput<N>& out, const Measurement& known) const noexcept override {
    CS x = state(xc);
    if constexpr (dyn_detail::takes_known<C>::value) copy_output(c_.discrete_step(t, x, y, r, dr, h, known), out);
    else copy_output(((void)known, c_.discrete_step(t, x, y, r, dr, h)), out);
    store(x, xc);
  }

 private:
  static void copy_output(const typename C::Output& o, AnyOutput<N>& out) noexcept {
    out.u = o.u;
    out.u_unsat = o.u_unsat;
    if constexpr (dyn_detail::has_loops<typename C::Output>::value) {
      constexpr int L = static_cast<int>(decltype(o.ref)::RowsAtCompileTime);
      out.loops = L;
      out.ref.template head<L>() = o.ref;
      out.eta.template head<L>() = o.eta;
    } else {
      out.loops = 0;
    }
  }
  static CS state(const double* p) noexcept {
    CS x;
    for (int i = 0; i < C::nc; ++i) x(i) = p[i];
    return x;
  }
  static void store(const CS& x, double* p) noexcept {
    for (int i = 0; i < C::nc; ++i) p[i] = x(i);
  }
  C c_;
};

/// Stages of controllers handed over at given times; continuous and sampled forms.
template <int N>
class Schedule {
 public:
  static constexpr int ny = N;
  static constexpr int max_nc = kMaxControllerStates;
  using scalar_type = double;
  using Measurement = Vec<double, N>;
  using CState = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, max_nc, 1>;
  using Output = AnyOutput<N>;

  struct Stage {
    double t_on = 0.0;      ///< when this stage takes over (0 for the first)
    bool bumpless = false;  ///< match the outgoing stage's last output at the hand-over
    std::shared_ptr<const AnyController<N>> controller;
  };

  Schedule() = default;
  /// Stages in order of t_on, the first at t_on = 0 (checked by the description layer).
  /// Throws std::invalid_argument for no stages, a missing controller, or more states than fit.
  explicit Schedule(std::vector<Stage> stages) : stages_(std::move(stages)) {
    if (stages_.empty()) throw std::invalid_argument("schedule: no stages");
    int off = 0;
    for (const Stage& s : stages_) {
      if (!s.controller) throw std::invalid_argument("schedule: a stage without a controller");
      offset_.push_back(off);
      off += s.controller->nc();
      loops_ = std::max(loops_, s.controller->loops());
    }
    nc_ = off;
    if (nc_ > max_nc)
      throw std::invalid_argument("schedule: its controllers have " + std::to_string(nc_) + " states together; at most " +
                                  std::to_string(max_nc) + " fit");
  }

  int nc() const noexcept { return nc_; }
  int stages() const noexcept { return static_cast<int>(stages_.size()); }
  const Stage& stage(int k) const noexcept { return stages_[static_cast<std::size_t>(k)]; }
  /// Most cascade loops of any stage: the per-loop columns of a trace.
  int loops() const noexcept { return loops_; }
  /// The hand-over times (t_on of every stage but the first).
  std::vector<double> switch_times() const {
    std::vector<double> t;
    for (std::size_t k = 1; k < stages_.size(); ++k) t.push_back(stages_[k].t_on);
    return t;
  }
  int active() const noexcept { return active_; }
  /// Model-based friction feed-forward for the stages that can use it (the cascades).
  void set_feedforward(FrictionFeedforward ff) noexcept { ff_ = std::move(ff); }
  const FrictionFeedforward& feedforward() const noexcept { return ff_; }

  /// The actuator-limit mode of the active stage (LimitSide::automatic unless a hybrid simulator
  /// sets it, options.saturation = "events"); a hand-over resets it to automatic.
  const LimitMode<double>& limit_mode() const noexcept { return limit_; }
  /// While sliding along a limit, the loop computes the Filippov fraction at every evaluation.
  bool sliding() const noexcept { return sliding_; }
  void set_limit_mode(const LimitMode<double>& m, bool sliding) noexcept {
    limit_ = m;
    sliding_ = sliding;
  }
  /// The active stage's actuator limits.
  void limits(double& u_min, double& u_max) const noexcept { stages_[active_].controller->limits(u_min, u_max); }
  bool conditional_integration() const noexcept { return stages_[active_].controller->conditional_integration(); }

  /// Continuous form on raw state pointers (nc() doubles each): the active stage's law, the later
  /// stages tracking where they can, the others still.
  Output evaluate(double t, const double* xc, const Measurement& y, double r, double dr,
                  double* dxc) const noexcept {
    return evaluate(t, xc, y, r, dr, dxc, limit_);
  }
  /// The same under limit mode `limit` instead of the stored one.
  Output evaluate(double t, const double* xc, const Measurement& y, double r, double dr, double* dxc,
                  const LimitMode<double>& limit) const noexcept {
    Output out;
    const int k = active_;
    for (int i = 0; i < offset_[k]; ++i) dxc[i] = 0.0;
    const Measurement known = ff_.known<N>(y);
    stages_[k].controller->evaluate(t, xc + offset_[k], y, r, dr, dxc + offset_[k], out, known, limit);
    out.stage = k;
    for (std::size_t j = static_cast<std::size_t>(k) + 1; j < stages_.size(); ++j)
      stages_[j].controller->track(xc + offset_[j], y, out.u, dxc + offset_[j], known);  // zeros if it cannot
    return out;
  }
  Output evaluate(double t, const CState& xc, const Measurement& y, double r, double dr,
                  CState& dxc) const noexcept {
    dxc.resize(nc_);
    return evaluate(t, xc.data(), y, r, dr, dxc.data());
  }

  CState initial_state(const Measurement& y0, double r0) const noexcept {
    CState xc = CState::Zero(nc_);
    for (std::size_t k = 0; k < stages_.size(); ++k) stages_[k].controller->initial_state(y0, r0, xc.data() + offset_[k]);
    return xc;
  }

  /// The output of the stage in control at (t, xc): what a hand-over at t matches.
  double output(double t, const CState& xc, const Measurement& y, double r, double dr) const noexcept {
    Output prev;
    CState scratch(nc_);
    const int k = active_;
    stages_[k].controller->evaluate(t, xc.data() + offset_[k], y, r, dr, scratch.data() + offset_[k], prev,
                                    ff_.known<N>(y), limit_);
    return prev.u;
  }

  /// The hand-over to stage active() + 1 at time t: starts it (its tracked observers kept; the
  /// other states from their initial values) and, if bumpless, matches u_applied, the input the
  /// plant had from the outgoing stage (for several hand-overs at one instant, the same u for
  /// each: a stage that never drove is not matched). Returns whether the match succeeded.
  bool on_switch(double t, CState& xc, const Measurement& y, double r, double dr, double u_applied) noexcept {
    (void)t;
    const int k = active_;
    if (k + 1 >= stages()) return false;
    const Stage& in = stages_[k + 1];
    double* xb = xc.data() + offset_[k + 1];
    if (!in.controller->can_track()) in.controller->initial_state(y, r, xb);
    const bool matched = in.bumpless && in.controller->match_output(xb, y, r, dr, u_applied, ff_.known<N>(y));
    active_ = k + 1;
    set_limit_mode({}, false);
    return matched;
  }

  /// A hand-over record of the sampled form.
  struct Switch {
    double t;
    int stage;
    bool bumpless;
  };

  // ---- sampled form: the controller of a firmware loop, run every Ts with its states advanced by
  // one explicit Euler step (as SampledForm); a hand-over happens at the first sample within half a
  // sample time of its t_on.
  void reset(const Measurement& y0, double r0) noexcept {
    active_ = 0;
    xs_ = initial_state(y0, r0);
    ts_ = 0.0;
    last_ = Output{};
    last_bumpless_ = false;
    log_.clear();
  }
  double step(const Measurement& y, double r, double dr, double dt) {
    // Every hand-over due at this sample matches the input the plant was held at (last_.u).
    while (active_ + 1 < stages() && ts_ + dt / 2.0 >= stages_[active_ + 1].t_on) {
      last_bumpless_ = on_switch(ts_, xs_, y, r, dr, last_.u);
      log_.push_back({ts_, active_, last_bumpless_});  // at a hand-over only: not a per-sample allocation
    }
    // The active stage takes its own discrete step (explicit or implicit); the later stages track
    // the plant under the input it applies (Euler), the earlier ones hold still.
    const int k = active_;
    Output out;
    const Measurement known = ff_.known<N>(y);
    stages_[k].controller->discrete_step(ts_, xs_.data() + offset_[k], y, r, dr, dt, out, known);
    out.stage = k;
    double dxc[max_nc];
    for (std::size_t j = static_cast<std::size_t>(k) + 1; j < stages_.size(); ++j) {
      const int nj = stages_[j].controller->nc(), oj = offset_[j];
      stages_[j].controller->track(xs_.data() + oj, y, out.u, dxc, known);
      for (int i = 0; i < nj; ++i) xs_(oj + i) += dt * dxc[i];
    }
    last_ = out;
    ts_ += dt;
    return last_.u;
  }
  const Output& last_output() const noexcept { return last_; }
  bool last_switch_bumpless() const noexcept { return last_bumpless_; }
  const std::vector<Switch>& switch_log() const noexcept { return log_; }

 private:
  std::vector<Stage> stages_;
  std::vector<int> offset_;
  int nc_ = 0;
  int loops_ = 0;
  int active_ = 0;
  LimitMode<double> limit_{};
  bool sliding_ = false;
  FrictionFeedforward ff_{};
  // sampled form
  CState xs_;
  double ts_ = 0.0;
  Output last_{};
  bool last_bumpless_ = false;
  std::vector<Switch> log_;
};

/// Plant + schedule + reference + disturbance as one ODE (continuous form) or as the plant under
/// zero-order hold (sampled form). The interface simulate() drives.
template <typename Plant>
class DynLoop {
 public:
  using Scalar = double;
  using PlantType = Plant;
  static constexpr int nx = Plant::nx;
  static constexpr int ny = Plant::n_chain;
  using Controller = Schedule<ny>;
  static constexpr int max_n = nx + Controller::max_nc;
  using State = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, max_n, 1>;
  using Jacobian = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, max_n, max_n>;
  using PlantState = typename Plant::State;
  using CState = typename Controller::CState;
  using Measurement = Vec<double, ny>;
  using Output = typename Controller::Output;

  struct Probe {
    double r = 0, dr = 0, d = 0, friction = 0;
    Output out{};
    Measurement measured = Measurement::Zero();  ///< what the controller saw (sampled form)
  };
  /// Sensors and differentiator between the plant and the controller (sampled form only).
  using Sensing = frictionctl::MeasurementChain<double, ny>;

  DynLoop(const Plant& plant, Controller ctrl, SignalSum ref, SignalSum dist)
      : plant_(plant), ctrl_(std::move(ctrl)), ref_(std::move(ref)), dist_(std::move(dist)) {}

  const Plant& plant() const noexcept { return plant_; }
  Plant& plant() noexcept { return plant_; }
  const Controller& controller() const noexcept { return ctrl_; }
  Controller& controller() noexcept { return ctrl_; }
  const SignalSum& reference() const noexcept { return ref_; }
  const SignalSum& disturbance() const noexcept { return dist_; }
  int nc() const noexcept { return ctrl_.nc(); }
  int n() const noexcept { return nx + ctrl_.nc(); }
  const Sensing& measurement() const noexcept { return meas_; }
  void set_measurement(const Sensing& m) noexcept { meas_ = m; }

  /// Every known discontinuity: hand-overs and the signals' jumps and kinks (unsorted).
  std::vector<double> event_times() const {
    std::vector<double> ev = ctrl_.switch_times();
    for (double t : ref_.events()) ev.push_back(t);
    for (double t : dist_.events()) ev.push_back(t);
    return ev;
  }

  static Measurement measure(const PlantState& x) noexcept { return x.template head<ny>(); }

  /// noexcept exactly when the plant's right-hand side is (a plant calling user code may throw).
  void deriv(double t, const State& X, State& dX) const
      noexcept(noexcept(std::declval<const Plant&>().deriv(std::declval<const PlantState&>(), 0.0, 0.0,
                                                             std::declval<PlantState&>()))) {
    if (ctrl_.sliding()) {
      sliding_deriv(t, X, dX);
      return;
    }
    field(t, X, ctrl_.limit_mode(), dX);
  }

  /// deriv(), remembering the reference and the disturbance at the last t it was asked for. RK4
  /// evaluates its two midpoint stages at the same t, and the signals' trigonometric functions
  /// are a large part of a right-hand side; the values are those computed at that t, so the run
  /// is the same to the bit. For one thread's own copy of the loop (simulate's `live` in an RK4
  /// run): the memo is written from a const method. (DOP853 and CVODE repeat a t too rarely for
  /// it to pay; measured in docs/benchmarks.md.)
  void deriv_remembering(double t, const State& X, State& dX) const
      noexcept(noexcept(std::declval<const Plant&>().deriv(std::declval<const PlantState&>(), 0.0, 0.0,
                                                             std::declval<PlantState&>()))) {
    if (ctrl_.sliding()) {
      sliding_deriv(t, X, dX);
      return;
    }
    if (!(t == memo_.t)) {
      ref_.eval(t, memo_.r, memo_.dr);
      memo_.d = dist_.value(t);
      memo_.t = t;
    }
    field_given(t, memo_.r, memo_.dr, memo_.d, X, ctrl_.limit_mode(), dX);
  }

  /// The closed loop's vector field under limit mode `limit` (what deriv() uses off a sliding motion).
  void field(double t, const State& X, const LimitMode<double>& limit, State& dX) const
      noexcept(noexcept(std::declval<const Plant&>().deriv(std::declval<const PlantState&>(), 0.0, 0.0,
                                                             std::declval<PlantState&>()))) {
    double r, dr;
    ref_.eval(t, r, dr);
    const double d = dist_.value(t);
    field_given(t, r, dr, d, X, limit, dX);
  }

  // ---- actuator limits as events (options.saturation = "events", sim/simulate.hpp) ----

  /// The active stage's law before its limits, at (t, X).
  double u_unsat_at(double t, const State& X) const noexcept {
    double r, dr;
    ref_.eval(t, r, dr);
    double dxc[Controller::max_nc];
    return ctrl_.evaluate(t, X.data() + nx, measure(X.template head<nx>()), r, dr, dxc).u_unsat;
  }

  /// How fast the state moves away from the limit of the stored limit mode (at_min or at_max),
  /// measured as s = u_unsat - u_min (or u_max - u_unsat), positive on the unsaturated side:
  /// ds/dt along the saturated field (the winding integrals frozen) and along the free one (all
  /// integrals running). A sliding motion along the limit needs sat > 0 > free (each field pushes
  /// the state onto the limit from its side); its Filippov field is the blend with ds/dt = 0.
  struct LimitRates {
    double sat = 0.0, free = 0.0;
    /// The fraction of the winding integrals' rate that keeps s' = 0, within [0, 1].
    double fraction() const noexcept {
      const double den = sat - free;
      if (!(den > 0.0)) return sat > 0.0 ? 1.0 : 0.0;
      return std::min(1.0, std::max(0.0, sat / den));
    }
  };
  LimitRates limit_rates(double t, const State& X) const {
    State F0, F1;
    limit_fields(t, X, F0, F1);
    return {limit_rate(t, X, F0), limit_rate(t, X, F1)};
  }

 private:
  /// The fields at the stored limit side with the winding integrals frozen (F0) and running (F1).
  /// u is the limit in both, so the plant's rates are computed once and only the controller's
  /// differ.
  void limit_fields(double t, const State& X, State& F0, State& F1) const
      noexcept(noexcept(std::declval<const Plant&>().deriv(std::declval<const PlantState&>(), 0.0, 0.0,
                                                             std::declval<PlantState&>()))) {
    LimitMode<double> m = ctrl_.limit_mode();
    m.windup_scale = 0.0;
    field(t, X, m, F0);
    F1 = F0;
    m.windup_scale = 1.0;
    double r, dr;
    ref_.eval(t, r, dr);
    ctrl_.evaluate(t, X.data() + nx, measure(X.template head<nx>()), r, dr, F1.data() + nx, m);
  }
  /// ds/dt along the field F at (t, X), by a second-order forward difference of the law along
  /// the field (forward: at a restart the time before it may lie across a signal's event).
  double limit_rate(double t, const State& X, const State& F) const noexcept {
    const double sgn = ctrl_.limit_mode().side == LimitSide::at_max ? -1.0 : 1.0;
    const double h = 1e-7 * std::max(1.0, std::abs(t));
    const State X1 = X + h * F, X2 = X + (2.0 * h) * F;
    return sgn * (-3.0 * u_unsat_at(t, X) + 4.0 * u_unsat_at(t + h, X1) - u_unsat_at(t + 2.0 * h, X2)) / (2.0 * h);
  }
  /// The Filippov field while sliding along a limit: the saturated field with the winding
  /// integrals at the fraction of their rate that keeps u_unsat on the limit.
  void sliding_deriv(double t, const State& X, State& dX) const
      noexcept(noexcept(std::declval<const Plant&>().deriv(std::declval<const PlantState&>(), 0.0, 0.0,
                                                             std::declval<PlantState&>()))) {
    State F1;
    limit_fields(t, X, dX, F1);
    const double a = LimitRates{limit_rate(t, X, dX), limit_rate(t, X, F1)}.fraction();
    dX += a * (F1 - dX);
  }

 public:

  /// The signals and the controller's output at (t, X): an output row. `full` = false computes
  /// only what the metrics read (r, r' and the output), for a run that keeps no trace; d and the
  /// friction force are then NaN.
  Probe probe(double t, const State& X, bool full = true) const
      noexcept(noexcept(std::declval<const Plant&>().friction_force(std::declval<const PlantState&>(), 0.0, 0.0))) {
    Probe p;
    ref_.eval(t, p.r, p.dr);
    const PlantState x = X.template head<nx>();
    const CState xc = X.tail(nc());
    CState dxc;
    p.out = ctrl_.evaluate(t, xc, measure(x), p.r, p.dr, dxc);
    if (full) {
      p.d = dist_.value(t);
      p.friction = plant_.friction_force(x, p.out.u, p.d);
    } else {
      p.d = p.friction = std::numeric_limits<double>::quiet_NaN();
    }
    return p;
  }

  State initial_state(const PlantState& x0) const noexcept {
    double r, dr;
    ref_.eval(0.0, r, dr);
    State X(n());
    X.template head<nx>() = x0;
    X.tail(nc()) = ctrl_.initial_state(measure(x0), r);
    return X;
  }

  void held_deriv(double t, const PlantState& x, double u, PlantState& dx) const
      noexcept(noexcept(std::declval<const Plant&>().deriv(x, u, 0.0, dx))) {
    plant_.deriv(x, u, dist_.value(t), dx);
  }

 private:
  // field() with the signals at t given (r, r' of the reference, d of the disturbance).
  [[gnu::always_inline]] inline void field_given(double t, double r, double dr, double d, const State& X,
                                                 const LimitMode<double>& limit, State& dX) const
      noexcept(noexcept(std::declval<const Plant&>().deriv(std::declval<const PlantState&>(), 0.0, 0.0,
                                                             std::declval<PlantState&>()))) {
    const PlantState x = X.template head<nx>();
    dX.resize(n());  // X and dX are distinct vectors (the integrators' stage buffers)
    const Output out = ctrl_.evaluate(t, X.data() + nx, measure(x), r, dr, dX.data() + nx, limit);
    PlantState dx;
    plant_.deriv(x, out.u, d, dx);
    dX.template head<nx>() = dx;
  }

  Plant plant_;
  Controller ctrl_;
  SignalSum ref_;
  SignalSum dist_;
  Sensing meas_{};
  // deriv_remembering's signals at memo_.t (NaN: none yet)
  mutable struct {
    double t = std::numeric_limits<double>::quiet_NaN(), r = 0.0, dr = 0.0, d = 0.0;
  } memo_;
};

}  // namespace frictionctl
