// Uses the installed headers and the compiled library; exits non-zero if anything is off.
#include <cmath>
#include <cstdio>

#include <frictionctl/frictionctl.hpp>
#include <frictionctl/io/build_info.hpp>

int main() {
  frictionctl::Stribeck<double> model;
  const double f = model.force(0.1);  // well past the Stribeck velocity: Fc + Fv v
  const double expected = model.params().Fc + model.params().Fv * 0.1;
  std::printf("frictionctl %s, SUNDIALS %s, F(0.1) = %.6f\n", frictionctl::version,
              frictionctl::io::sundials_version().c_str(), f);
  return std::abs(f - expected) < 1e-9 && frictionctl::io::version() == frictionctl::version ? 0 : 1;
}
