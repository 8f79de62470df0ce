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
  /// increases strictly). Closed form for p = 2, safeguarded Newton otherwise.
  Scalar implicit_error(Scalar e, Scalar sigma, Scalar h) const noexcept {
    using std::abs;
    using std::copysign;
    using std::pow;
    using std::sqrt;
    const Scalar a = Scalar(1) + h * delta1, b = h * h * delta2, c = e - h * delta2 * sigma;
    const Scalar m = abs(c);
    if (m == Scalar(0)) return Scalar(0);
    Scalar y;
    if (inv_p == Scalar(0.5)) {
      const Scalar q = (-b + sqrt(b * b + Scalar(4) * a * m)) / (Scalar(2) * a);  // sqrt(|x|)
      y = q * q;
    } else {
      y = m / a;  // right of the root; the left side is concave in |x|, so Newton then rises to it
      for (int it = 0; it < 60; ++it) {
        const Scalar gy = a * y + b * pow(y, inv_p) - m;
        const Scalar dg = a + b * inv_p * pow(y, inv_p - Scalar(1));
        Scalar yn = y - gy / dg;
        if (!(yn > Scalar(0))) yn = y / Scalar(2);
        const bool done = abs(yn - y) <= Scalar(8) * std::numeric_limits<Scalar>::epsilon() * y;
        y = yn;
        if (done) break;
      }
    }
    return copysign(y, c);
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
