// Reference and disturbance signals of the chapter's examples, with analytic time derivatives.
//
//   s(t) = k(t) * envelope(t) * (offset + sum_i a_i sin(w_i t + phi_i))
//   envelope(t) = sin(w_env t + phi_env) when w_env != 0, else 1
//   k(t) = 1 before t_step, 1 + step_fraction from t_step on (the 20 % amplitude change of section 4.1)
//
// This covers 0.3 sin(0.5 t), sin(t), 0.5 sin(2t) + 0.5 cos(5t), the constant 0.8 N m load and
// 5.6 sin(0.4 pi t) sin(0.02 pi t) (eq. 24, an enveloped sine).
#pragma once

#include <cmath>

#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"

namespace frictionctl {

template <typename Scalar = double, int K = 2>
struct SignalParams {
  static constexpr int terms = K;
  Scalar offset = Scalar(0);             ///< constant part
  Vec<Scalar, K> amplitude = Vec<Scalar, K>::Zero();  ///< a_i
  Vec<Scalar, K> omega = Vec<Scalar, K>::Zero();      ///< w_i [rad/s]
  Vec<Scalar, K> phase = Vec<Scalar, K>::Zero();      ///< phi_i [rad] (pi/2 turns a sine into a cosine)
  Scalar envelope_omega = Scalar(0);     ///< w_env [rad/s]; 0 disables the envelope
  Scalar envelope_phase = Scalar(0);     ///< phi_env [rad]
  Scalar t_step = Scalar(0);             ///< time of the amplitude change
  Scalar step_fraction = Scalar(0);      ///< relative amplitude change at t_step (0.2 = +20 %; 0 = none)

  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::real("offset", "", "constant part"), s.offset);
    f(field::real("amplitude", "", "amplitudes a_i of the sine terms"), s.amplitude);
    f(field::real("omega", "rad/s", "angular frequencies w_i of the sine terms"), s.omega);
    f(field::real("phase", "rad", "phases phi_i of the sine terms (pi/2 gives a cosine)"), s.phase);
    f(field::real("envelope_omega", "rad/s", "frequency of a multiplying sine envelope; 0 = none"), s.envelope_omega);
    f(field::real("envelope_phase", "rad", "phase of the envelope"), s.envelope_phase);
    f(field::nonneg("t_step", "s", "time at which the amplitude changes by step_fraction"), s.t_step);
    f(field::above("step_fraction", "", "relative amplitude change at t_step", -1.0), s.step_fraction);
  }
  ParamError validate() const noexcept { return check_fields(*this); }
};

template <typename Scalar = double, int K = 2>
class Signal {
 public:
  using Params = SignalParams<Scalar, K>;
  Signal() = default;
  explicit Signal(const Params& p) noexcept : p_(p) {}
  const Params& params() const noexcept { return p_; }
  ParamError validate() const noexcept { return p_.validate(); }

  Scalar value(Scalar t) const noexcept {
    Scalar v, dv;
    eval(t, v, dv);
    return v;
  }
  /// Value and time derivative at t (the derivative ignores the step in amplitude at t_step).
  void eval(Scalar t, Scalar& v, Scalar& dv) const noexcept {
    using std::cos;
    using std::sin;
    Scalar base = p_.offset, dbase = Scalar(0);
    for (int i = 0; i < K; ++i) {
      const Scalar arg = p_.omega(i) * t + p_.phase(i);
      base += p_.amplitude(i) * sin(arg);
      dbase += p_.amplitude(i) * p_.omega(i) * cos(arg);
    }
    Scalar env = Scalar(1), denv = Scalar(0);
    if (p_.envelope_omega != Scalar(0)) {
      const Scalar arg = p_.envelope_omega * t + p_.envelope_phase;
      env = sin(arg);
      denv = p_.envelope_omega * cos(arg);
    }
    const Scalar k = (p_.step_fraction != Scalar(0) && t >= p_.t_step) ? Scalar(1) + p_.step_fraction : Scalar(1);
    v = k * env * base;
    dv = k * (denv * base + env * dbase);
  }

 private:
  Params p_{};
};

}  // namespace frictionctl
