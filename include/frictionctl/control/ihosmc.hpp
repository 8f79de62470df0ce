// One loop of the integral high-order sliding-mode controller, eq. (12)-(13) and (17).
//
//   u = -(1/g) [eta_hat - ff dr + delta1 e + delta2 sigma],   sigma' = sign(e) |e|^(1/p)
//
// The chapter prints (17) with -g(x) in front; dimensionally and by (10) it is the inverse of g.
// eta_hat replaces the unknown f of (13) (the observer of uncertainty_observer.hpp); ff in [0, 1]
// weights the reference-derivative feed-forward, which the chapter drops in the inner loops.
#pragma once

#include <cmath>
#include <limits>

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

  /// The implicit Euler step of the nominal closed loop e' = -delta1 e - delta2 sigma,
  /// sigma' = sig(e)^(1/p) over h: e_{k+1}, the root of
  /// (1 + h delta1) x + h^2 delta2 sig(x)^(1/p) = e - h delta2 sigma (one root: the left side
  /// increases strictly). Solved for q = |x|^(1/p): A q^p + B q = |rhs| is convex and increasing in
  /// q, so Newton from an upper bound falls monotonically to the root (closed form for p = 2).
  Scalar implicit_error(Scalar e, Scalar sigma, Scalar h) const noexcept {
    using std::abs;
    using std::copysign;
    using std::pow;
    using std::sqrt;
    const Scalar A = Scalar(1) + h * delta1, B = h * h * delta2, c = e - h * delta2 * sigma;
    const Scalar m = abs(c);
    if (m == Scalar(0)) return Scalar(0);
    Scalar q;
    if (inv_p == Scalar(0.5)) {
      q = Scalar(2) * m / (B + sqrt(B * B + Scalar(4) * A * m));  // the stable form of the root
      return copysign(q * q, c);
    }
    const Scalar p = Scalar(1) / inv_p;
    q = B > Scalar(0) ? m / B : pow(m / A, inv_p);
    const Scalar q2 = pow(m / A, inv_p);
    if (q2 < q) q = q2;
    for (int it = 0; it < 100; ++it) {
      const Scalar qp1 = pow(q, p - Scalar(1));
      const Scalar f = A * qp1 * q + B * q - m;
      const Scalar df = p * A * qp1 + B;
      const Scalar qn = q - f / df;
      if (!(qn < q) || !(qn > Scalar(0))) break;  // monotone descent ends at the root (to rounding)
      q = qn;
    }
    return copysign(pow(q, p), c);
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
