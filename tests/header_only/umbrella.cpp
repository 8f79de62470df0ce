// The header-only core without CMake: this file must compile with nothing but
// `c++ -std=c++17 -I include -I <eigen>` (no generated headers, no compiled library).
#include <cstdio>

#include "frictionctl/frictionctl.hpp"

int main() {
  frictionctl::Stribeck<float> model;
  std::printf("frictionctl %s: F(0.1) = %g\n", frictionctl::version, static_cast<double>(model.force(0.1f)));
  return 0;
}
