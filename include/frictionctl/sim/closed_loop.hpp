// The closed loop of Fig. 1: plant (with its friction states) + controller + reference +
// disturbance, as one ODE for the continuous form, and as a plant under zero-order hold for
// the sampled-data form. Header-only, allocation-free: usable on a target as well.
#pragma once

#include "frictionctl/core/signals.hpp"
#include "frictionctl/core/types.hpp"

namespace frictionctl {

template <typename Plant, typename ControllerT, typename Reference = Signal<typename Plant::scalar_type, 2>,
          typename Disturbance = Signal<typename Plant::scalar_type, 2>>
class ClosedLoop {
 public:
  using Scalar = typename Plant::scalar_type;
  using PlantType = Plant;
  using Controller = ControllerT;
  static constexpr int nx = Plant::nx;       // plant states, friction states last
  static constexpr int nc = ControllerT::nc;  // controller states (integrals, observers)
  static constexpr int ny = Controller::ny;  // measured chained states x_1..x_ny
  static constexpr int n = nx + nc;
  static_assert(ny <= Plant::n_chain, "the controller measures more states than the plant's chain has");
  using State = Vec<Scalar, n>;
  using PlantState = typename Plant::State;
  using CState = typename Controller::CState;
  using Measurement = typename Controller::Measurement;
  using Output = typename Controller::Output;

  /// Everything a trace row needs besides the state.
  struct Probe {
    Scalar r = 0, dr = 0, d = 0, friction = 0;
    Output out{};
  };

  ClosedLoop(const Plant& plant, const Controller& ctrl, const Reference& ref, const Disturbance& dist) noexcept
      : plant_(plant), ctrl_(ctrl), ref_(ref), dist_(dist) {}

  const Plant& plant() const noexcept { return plant_; }
  /// Mutable access for a simulator that switches the plant's friction mode between segments.
  Plant& plant() noexcept { return plant_; }
  const Controller& controller() const noexcept { return ctrl_; }
  const Reference& reference() const noexcept { return ref_; }
  const Disturbance& disturbance() const noexcept { return dist_; }

  static Measurement measure(const PlantState& x) noexcept { return x.template head<ny>(); }

  /// Continuous closed loop: X = [x; xc], X' = [plant(x, u, d); controller(xc, y, r)].
  void deriv(Scalar t, const State& X, State& dX) const noexcept {
    Scalar r, dr;
    ref_.eval(t, r, dr);
    const Scalar d = dist_.value(t);
    const PlantState x = X.template head<nx>();
    CState dxc;
    const Output out = ctrl_.evaluate(t, X.template tail<nc>(), measure(x), r, dr, dxc);
    PlantState dx;
    plant_.deriv(x, out.u, d, dx);
    dX.template head<nx>() = dx;
    dX.template tail<nc>() = dxc;
  }

  Probe probe(Scalar t, const State& X) const noexcept {
    Probe p;
    ref_.eval(t, p.r, p.dr);
    p.d = dist_.value(t);
    const PlantState x = X.template head<nx>();
    CState dxc;
    p.out = ctrl_.evaluate(t, X.template tail<nc>(), measure(x), p.r, p.dr, dxc);
    p.friction = plant_.friction_force(x, p.out.u, p.d);
    return p;
  }

  /// Plant state x0 with the controller's own initial state appended.
  State initial_state(const PlantState& x0) const noexcept {
    Scalar r, dr;
    ref_.eval(Scalar(0), r, dr);
    State X;
    X.template head<nx>() = x0;
    X.template tail<nc>() = ctrl_.initial_state(measure(x0), r);
    return X;
  }

  /// Sampled-data form: the plant alone, its input held at u between samples.
  void held_deriv(Scalar t, const PlantState& x, Scalar u, PlantState& dx) const noexcept {
    plant_.deriv(x, u, dist_.value(t), dx);
  }

 private:
  Plant plant_;
  Controller ctrl_;
  Reference ref_;
  Disturbance dist_;
};

}  // namespace frictionctl
