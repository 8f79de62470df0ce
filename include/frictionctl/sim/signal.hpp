// Reference and disturbance signals of a loop description: a sum of terms, each a reflected
// parameter struct (core/params.hpp), evaluated with its analytic time derivative.
//
//   sines     k(t) env(t) (offset + sum_i a_i sin(w_i t + phi_i))   the chapter's signals; any number of sines,
//             env(t) = sin(w_env t + phi_env) if w_env != 0, k(t) = 1 + step_fraction from t_step on
//   constant  c
//   step      height for t >= t, 0 before
//   ramp      0 before t0, linear to height at t1, height after
//   chirp     a sin(w0 s + (w1 - w0) s^2 / (2 (t1 - t0))), s = t - t0, on [t0, t1]; 0 outside
//   table     samples (t_k, y_k), linear in between, held constant outside
//
// Not embedded (std::vector, std::variant): the embedded loop keeps core/signals.hpp. The times at
// which a term jumps or kinks (steps, ramp and chirp ends, the sines' amplitude step) are returned
// by events(), so the simulator stops there instead of stepping across.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <variant>
#include <vector>

#include "frictionctl/core/params.hpp"

namespace frictionctl {

namespace signal_terms {

struct Sines {
  static constexpr const char* type = "sines";
  static constexpr const char* summary = "k(t) env(t) (offset + sum a_i sin(w_i t + phi_i)): the chapter's signals";
  double offset = 0.0;
  std::vector<double> amplitude, omega, phase;
  double envelope_omega = 0.0;
  double envelope_phase = 0.0;
  double t_step = 0.0;
  double step_fraction = 0.0;

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::real("offset", "", "constant part"), s.offset);
    f(field::real("amplitude", "", "amplitudes a_i of the sine terms"), s.amplitude);
    f(field::real("omega", "rad/s", "angular frequencies w_i of the sine terms"), s.omega);
    f(field::real("phase", "rad", "phases phi_i of the sine terms (pi/2 gives a cosine)"), s.phase);
    f(field::real("envelope_omega", "rad/s", "frequency of a multiplying sine envelope; 0 = none"), s.envelope_omega);
    f(field::real("envelope_phase", "rad", "phase of the envelope"), s.envelope_phase);
    f(field::nonneg("t_step", "s", "time at which the amplitude changes by step_fraction"), s.t_step);
    f(field::above("step_fraction", "", "relative amplitude change at t_step (0.2 = +20 %; 0 = none)", -1.0),
      s.step_fraction);
  }
  ParamError validate() const noexcept {
    ParamError e = check_fields(*this);
    if (!e.ok()) return e;
    if (omega.size() != amplitude.size())
      return {"omega", "must have as many entries as amplitude:", static_cast<double>(omega.size()),
              static_cast<double>(amplitude.size())};
    if (phase.size() != amplitude.size())
      return {"phase", "must have as many entries as amplitude:", static_cast<double>(phase.size()),
              static_cast<double>(amplitude.size())};
    return {};
  }
  // The same operations, in the same order, as core/signals.hpp's Signal::eval.
  [[gnu::always_inline]] inline void eval(double t, double& v, double& dv) const noexcept {
    double base = offset, dbase = 0.0;
    for (std::size_t i = 0; i < amplitude.size(); ++i) {
      const double arg = omega[i] * t + phase[i];
      base += amplitude[i] * std::sin(arg);
      dbase += amplitude[i] * omega[i] * std::cos(arg);
    }
    double env = 1.0, denv = 0.0;
    if (envelope_omega != 0.0) {
      const double arg = envelope_omega * t + envelope_phase;
      env = std::sin(arg);
      denv = envelope_omega * std::cos(arg);
    }
    const double k = (step_fraction != 0.0 && t >= t_step) ? 1.0 + step_fraction : 1.0;
    v = k * env * base;
    dv = k * (denv * base + env * dbase);
  }
  /// eval's v without the derivative (no cosines: the disturbance needs only its value), by the
  /// same operations in the same order, so the two agree bit for bit.
  [[gnu::always_inline]] inline double value(double t) const noexcept {
    double base = offset;
    for (std::size_t i = 0; i < amplitude.size(); ++i) base += amplitude[i] * std::sin(omega[i] * t + phase[i]);
    const double env = envelope_omega != 0.0 ? std::sin(envelope_omega * t + envelope_phase) : 1.0;
    const double k = (step_fraction != 0.0 && t >= t_step) ? 1.0 + step_fraction : 1.0;
    return k * env * base;
  }
  void events(std::vector<double>& out) const {
    if (step_fraction != 0.0) out.push_back(t_step);
  }
};

struct Constant {
  static constexpr const char* type = "constant";
  static constexpr const char* summary = "a constant value";
  double value = 0.0;
  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::real("value", "", "the constant"), s.value);
  }
  ParamError validate() const noexcept { return check_fields(*this); }
  void eval(double, double& v, double& dv) const noexcept {
    v = value;
    dv = 0.0;
  }
  void events(std::vector<double>&) const {}
};

struct Step {
  static constexpr const char* type = "step";
  static constexpr const char* summary = "0 before t, height from t on";
  double t = 0.0;
  double height = 1.0;
  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::nonneg("t", "s", "time of the step"), s.t);
    f(field::real("height", "", "value after the step"), s.height);
  }
  ParamError validate() const noexcept { return check_fields(*this); }
  void eval(double tt, double& v, double& dv) const noexcept {
    v = tt >= t ? height : 0.0;
    dv = 0.0;
  }
  void events(std::vector<double>& out) const { out.push_back(t); }
};

struct Ramp {
  static constexpr const char* type = "ramp";
  static constexpr const char* summary = "0 before t0, rising linearly to height at t1, then held";
  double t0 = 0.0;
  double t1 = 1.0;
  double height = 1.0;
  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::nonneg("t0", "s", "start of the ramp"), s.t0);
    f(field::nonneg("t1", "s", "end of the ramp, > t0"), s.t1);
    f(field::real("height", "", "value reached at t1 and held after"), s.height);
  }
  ParamError validate() const noexcept {
    ParamError e = check_fields(*this);
    if (!e.ok()) return e;
    if (!(t1 > t0)) return {"t1", "must be > t0 =", t1, t0};
    return {};
  }
  void eval(double t, double& v, double& dv) const noexcept {
    if (t < t0) {
      v = dv = 0.0;
    } else if (t < t1) {
      dv = height / (t1 - t0);
      v = dv * (t - t0);
    } else {
      v = height;
      dv = 0.0;
    }
  }
  void events(std::vector<double>& out) const {
    out.push_back(t0);
    out.push_back(t1);
  }
};

struct Chirp {
  static constexpr const char* type = "chirp";
  static constexpr const char* summary = "a sine sweeping linearly in frequency from omega0 to omega1 over [t0, t1]";
  double amplitude = 1.0;
  double omega0 = 0.1;
  double omega1 = 10.0;
  double t0 = 0.0;
  double t1 = 10.0;
  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::real("amplitude", "", "amplitude"), s.amplitude);
    f(field::nonneg("omega0", "rad/s", "angular frequency at t0"), s.omega0);
    f(field::nonneg("omega1", "rad/s", "angular frequency at t1"), s.omega1);
    f(field::nonneg("t0", "s", "start of the sweep (0 before)"), s.t0);
    f(field::nonneg("t1", "s", "end of the sweep (0 after), > t0"), s.t1);
  }
  ParamError validate() const noexcept {
    ParamError e = check_fields(*this);
    if (!e.ok()) return e;
    if (!(t1 > t0)) return {"t1", "must be > t0 =", t1, t0};
    return {};
  }
  void eval(double t, double& v, double& dv) const noexcept {
    if (t < t0 || t > t1) {
      v = dv = 0.0;
      return;
    }
    const double s = t - t0, rate = (omega1 - omega0) / (t1 - t0);
    const double phi = omega0 * s + 0.5 * rate * s * s;
    v = amplitude * std::sin(phi);
    dv = amplitude * (omega0 + rate * s) * std::cos(phi);
  }
  void events(std::vector<double>& out) const {
    out.push_back(t0);
    out.push_back(t1);
  }
};

struct Table {
  static constexpr const char* type = "table";
  static constexpr const char* summary = "samples (t_k, y_k), linear in between, held constant outside";
  std::vector<double> t{0.0, 1.0};
  std::vector<double> y{0.0, 0.0};
  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::real("t", "s", "sample times, strictly increasing"), s.t);
    f(field::real("y", "", "sample values, one per time"), s.y);
  }
  ParamError validate() const noexcept {
    ParamError e = check_fields(*this);
    if (!e.ok()) return e;
    // "len(reference.t) = 1: must be >= 2", "len(reference.y) = 3: must equal len(t) = 2"
    if (t.size() < 2) return {"len(t)", "must be >=", static_cast<double>(t.size()), 2.0};
    if (y.size() != t.size())
      return {"len(y)", "must equal len(t) =", static_cast<double>(y.size()), static_cast<double>(t.size())};
    for (std::size_t k = 1; k < t.size(); ++k)
      if (!(t[k] > t[k - 1])) return {"t", "must be > the previous entry", t[k], t[k - 1], static_cast<int>(k)};
    return {};
  }
  void eval(double tt, double& v, double& dv) const noexcept {
    if (tt <= t.front()) {
      v = y.front();
      dv = 0.0;
      return;
    }
    if (tt >= t.back()) {
      v = y.back();
      dv = 0.0;
      return;
    }
    const auto k = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), tt) - t.begin()) - 1;
    dv = (y[k + 1] - y[k]) / (t[k + 1] - t[k]);
    v = y[k] + dv * (tt - t[k]);
  }
  void events(std::vector<double>&) const {}  // kinks only: the error control handles them
};

}  // namespace signal_terms

/// A sum of signal terms: the reference or disturbance of a loop description.
class SignalSum {
 public:
  using Term = std::variant<signal_terms::Sines, signal_terms::Constant, signal_terms::Step, signal_terms::Ramp,
                            signal_terms::Chirp, signal_terms::Table>;
  SignalSum() = default;
  explicit SignalSum(std::vector<Term> terms) : terms_(std::move(terms)) {}
  const std::vector<Term>& terms() const noexcept { return terms_; }

  /// Value and time derivative at t (steps contribute no derivative).
  // Inlined into the right-hand sides: a call per signal and evaluation costs more than a one-sine sum.
  [[gnu::always_inline]] inline void eval(double t, double& v, double& dv) const noexcept {
    const std::size_t n = terms_.size();
    if (n == 0) {
      v = dv = 0.0;
      return;
    }
    eval_term(terms_[0], t, v, dv);
    for (std::size_t i = 1; i < n; ++i) {
      double a, da;
      eval_term(terms_[i], t, a, da);
      v += a;
      dv += da;
    }
  }
  /// The value alone (eval's v, bit for bit).
  [[gnu::always_inline]] inline double value(double t) const noexcept {
    const std::size_t n = terms_.size();
    if (n == 0) return 0.0;
    double v = value_term(terms_[0], t);
    for (std::size_t i = 1; i < n; ++i) v += value_term(terms_[i], t);
    return v;
  }
  /// Times where a term jumps or kinks, unsorted.
  std::vector<double> events() const {
    std::vector<double> out;
    for (const Term& term : terms_) std::visit([&](const auto& x) { x.events(out); }, term);
    return out;
  }

 private:
  // A chain of get_if (an index compare each) instead of std::visit: this runs twice per
  // right-hand side, and visit's dispatch table costs more than the usual one-term sum itself.
  [[gnu::always_inline]] static inline void eval_term(const Term& term, double t, double& v, double& dv) noexcept {
    using namespace signal_terms;
    if (const auto* s = std::get_if<Sines>(&term)) s->eval(t, v, dv);
    else if (const auto* c = std::get_if<Constant>(&term)) c->eval(t, v, dv);
    else if (const auto* st = std::get_if<Step>(&term)) st->eval(t, v, dv);
    else if (const auto* r = std::get_if<Ramp>(&term)) r->eval(t, v, dv);
    else if (const auto* ch = std::get_if<Chirp>(&term)) ch->eval(t, v, dv);
    else if (const auto* tb = std::get_if<Table>(&term)) tb->eval(t, v, dv);
    else v = dv = 0.0;
  }
  [[gnu::always_inline]] static inline double value_term(const Term& term, double t) noexcept {
    if (const auto* s = std::get_if<signal_terms::Sines>(&term)) return s->value(t);
    double v, dv;
    eval_term(term, t, v, dv);
    return v;
  }

  std::vector<Term> terms_;
};

}  // namespace frictionctl
