// One loop of the integral high-order sliding-mode controller, eq. (12)-(13) and (17).
//
//   u = -(1/g) [eta_hat - ff dr + delta1 e + delta2 sigma],   sigma' = sign(e) |e|^(1/p)
//
// The chapter prints (17) with -g(x) in front; dimensionally and by (10) it is the inverse of g.
// eta_hat replaces the unknown f of (13) (the observer of uncertainty_observer.hpp); ff in [0, 1]
// weights the reference-derivative feed-forward, which the chapter drops in the inner loops.
#pragma once

#include <cmath>

#include "frictionctl/core/math.hpp"

namespace frictionctl {

template <typename Scalar>
struct IhosmcLoop {
  Scalar delta1;  ///< proportional gain (stabilising part)
  Scalar delta2;  ///< gain on the integral of sig(e, 1/p) (the high-order sliding part)
  Scalar inv_g;   ///< 1 / nominal input gain
  Scalar inv_p;   ///< 1/p, the exponent of eq. (12)'s integrand
  Scalar ff;      ///< feed-forward weight of the reference derivative

  /// Integrand of eq. (12). sqrt for the common p = 2 keeps a firmware step free of pow().
  Scalar sigma_rate(Scalar e) const noexcept {
    using std::abs;
    using std::copysign;
    using std::sqrt;
    if (inv_p == Scalar(0.5)) return copysign(sqrt(abs(e)), e);
    return sig(e, inv_p);
  }

  /// Eq. (17) with the inverse of g.
  constexpr Scalar control(Scalar eta_hat, Scalar e, Scalar sigma, Scalar dr) const noexcept {
    return -inv_g * (eta_hat - ff * dr + delta1 * e + delta2 * sigma);
  }

  /// The integral state at which control() returns u (for bumpless hand-over).
  constexpr Scalar sigma_for(Scalar u, Scalar eta_hat, Scalar e, Scalar dr) const noexcept {
    return (-u / inv_g - eta_hat + ff * dr - delta1 * e) / delta2;
  }
};

}  // namespace frictionctl
