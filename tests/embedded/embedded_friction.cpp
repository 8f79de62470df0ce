// Compiled with -fno-exceptions -fno-rtti: every header of the embedded core must build here,
// instantiated for float. Returns non-zero if a float evaluation disagrees with double.
#include <cmath>

#include "frictionctl/frictionctl.hpp"

int main() {
  frictionctl::Stribeck<float> sf;
  frictionctl::Stribeck<double> sd;
  if (!sf.validate().ok()) return 1;
  for (int i = -100; i <= 100; ++i) {
    const double v = 1e-4 * i;
    const float ff = sf.force(static_cast<float>(v));
    const double fd = sd.force(v);
    if (std::abs(static_cast<double>(ff) - fd) > 1e-5 * (1.0 + std::abs(fd))) return 2;
  }
  return 0;
}
