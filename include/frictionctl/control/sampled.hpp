// The sampled (zero-order-hold) form shared by all controllers, derived from their continuous form.
//
// At each sample the controller evaluates its continuous law on the current measurement, holds the
// returned u for dt, and advances its own states by one explicit Euler step: the discrete-time
// integrator a firmware loop would run. As dt -> 0 this converges to the continuous form.
// A controller with an implicit discretisation (twisting, super-twisting, the IHOSMC cascade with
// `implicit` set) provides its own discrete_step(); explicit_step() is the Euler step above.
#pragma once

#include "frictionctl/core/types.hpp"

namespace frictionctl {

/// CRTP base: Derived provides evaluate() and initial_state(); this adds reset/step and the state.
template <typename Derived, typename Scalar, int NY, int NC, typename OutputT>
class SampledForm {
 public:
  using Measurement = Vec<Scalar, NY>;
  using CState = Vec<Scalar, NC>;

  /// Starts the sampled controller at time 0 from the first measurement and reference.
  void reset(const Measurement& y0, Scalar r0) noexcept {
    xc_ = self().initial_state(y0, r0);
    t_ = Scalar(0);
    last_ = OutputT{};
  }

  /// One sample: returns the (saturated) u to hold for the next dt.
  Scalar step(const Measurement& y, Scalar r, Scalar dr, Scalar dt) noexcept {
    last_ = self().discrete_step(t_, xc_, y, r, dr, dt);
    t_ += dt;
    return last_.u;
  }

  /// The law at the sample and the explicit Euler step of the controller states xc.
  OutputT explicit_step(Scalar t, CState& xc, const Measurement& y, Scalar r, Scalar dr, Scalar dt) const noexcept {
    CState dxc;
    const OutputT out = self().evaluate(t, xc, y, r, dr, dxc);
    xc += dt * dxc;
    return out;
  }
  /// One sample on explicit state xc (the discretisation a controller chooses; Euler by default).
  OutputT discrete_step(Scalar t, CState& xc, const Measurement& y, Scalar r, Scalar dr, Scalar dt) const noexcept {
    return explicit_step(t, xc, y, r, dr, dt);
  }

  const CState& state() const noexcept { return xc_; }
  void set_state(const CState& xc) noexcept { xc_ = xc; }
  /// Time counted by the sampled form since reset().
  Scalar time() const noexcept { return t_; }
  void set_time(Scalar t) noexcept { t_ = t; }
  /// Everything the last step() computed (per-loop references, errors, estimates...).
  const OutputT& last_output() const noexcept { return last_; }

 private:
  const Derived& self() const noexcept { return static_cast<const Derived&>(*this); }

  CState xc_ = CState::Zero();
  Scalar t_ = Scalar(0);
  OutputT last_{};
};

}  // namespace frictionctl
