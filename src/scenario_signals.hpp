// Private to src/: shorthand for the chapter's signals as SignalParams.
#pragma once

#include "frictionctl/core/signals.hpp"

namespace frictionctl::scenarios {

using SignalP = SignalParams<double, 2>;

/// a1 sin(w1 t + p1) + a2 sin(w2 t + p2) + offset
inline SignalP sines(double a1, double w1, double p1 = 0.0, double a2 = 0.0, double w2 = 0.0, double p2 = 0.0,
                     double offset = 0.0) {
  SignalP s;
  s.amplitude << a1, a2;
  s.omega << w1, w2;
  s.phase << p1, p2;
  s.offset = offset;
  return s;
}

inline SignalP constant(double c) { return sines(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, c); }

constexpr double kPi = 3.14159265358979323846;

}  // namespace frictionctl::scenarios
