// Reduced-order uncertainty observer, eq. (14)-(16).
//
// For one loop of the chained form (7), y' = f(x) + g_true u, the lumped uncertainty is
// eta = y' - g u = f + (g_true - g) u with the nominal g. The observer keeps
//   w' = -g u - eta_hat,   eta_hat = lambda (w + y)                                  (16)
// so that eta_hat' = lambda (w' + y') = lambda (-g u - eta_hat + eta + g u) = lambda (eta - eta_hat),
// which is eq. (15): eta_hat follows eta through the first-order lag 1/(1 + s/lambda) and no
// derivative of y is ever formed. u must be the input the loop really received (the measured next
// state for a virtual loop, the saturated actuator input for the last loop), otherwise the
// difference between commanded and applied input is misread as uncertainty.
#pragma once

namespace frictionctl {

template <typename Scalar>
struct UncertaintyObserver {
  Scalar lambda;  ///< observer bandwidth [1/s]; the estimate lags eta by 1/lambda
  Scalar g;       ///< nominal input gain of the loop (assumption A2's rough estimate)

  /// eta_hat from the observer state w and the measured y, eq. (16).
  constexpr Scalar estimate(Scalar w, Scalar y) const noexcept { return lambda * (w + y); }

  /// w' given the applied input u_applied, eq. (16).
  constexpr Scalar dw(Scalar w, Scalar y, Scalar u_applied) const noexcept {
    return -g * u_applied - estimate(w, y);
  }

  /// The state w at which the observer reports eta_hat for measurement y (start-up, switching).
  constexpr Scalar state_for(Scalar eta_hat, Scalar y) const noexcept { return eta_hat / lambda - y; }
};

}  // namespace frictionctl
