#include <cmath>

#include <doctest/doctest.h>

#include "frictionctl/friction/stribeck.hpp"
#include "frictionctl/io/params_io.hpp"

using frictionctl::Stribeck;
using frictionctl::StribeckParams;

TEST_CASE("stribeck: matches eq. (3) in standard form at hand-computed points") {
  StribeckParams<double> p;
  p.Fc = 2.0;
  p.Fs = 3.0;
  p.vs = 0.5;
  p.ds = 2.0;
  p.Fv = 0.1;
  const Stribeck<double> s(p);
  // v = vs: level = Fc + (Fs - Fc) / e
  CHECK(s.force(0.5) == doctest::Approx(2.0 + 1.0 / std::exp(1.0) + 0.05).epsilon(1e-14));
  // v = -2 vs: exp(-4)
  CHECK(s.force(-1.0) == doctest::Approx(-(2.0 + std::exp(-4.0)) - 0.1).epsilon(1e-14));
  // far from zero: Coulomb plus viscous
  CHECK(s.force(100.0) == doctest::Approx(2.0 + 10.0).epsilon(1e-14));
  // limit at 0+: breakaway level
  CHECK(s.force(1e-12) == doctest::Approx(3.0).epsilon(1e-9));
  CHECK(s.force(0.0) == 0.0);
}

TEST_CASE("stribeck: odd in v and opposes motion") {
  const Stribeck<double> s;
  for (double v = 1e-6; v < 10.0; v *= 1.7) {
    CHECK(s.force(-v) == -s.force(v));
    CHECK(s.force(v) > 0.0);
  }
}

TEST_CASE("stribeck: the exponent ds changes the shape, not the limits") {
  StribeckParams<double> p;
  p.ds = 1.0;
  const Stribeck<double> s1(p);
  p.ds = 2.0;
  const Stribeck<double> s2(p);
  const double v = 0.5 * p.vs;  // below vs, (v/vs)^1 > (v/vs)^2: ds = 1 decays faster
  CHECK(s1.stribeck_level(v) < s2.stribeck_level(v));
  CHECK(s1.stribeck_level(0.0) == doctest::Approx(p.Fs));
  CHECK(s2.stribeck_level(1.0) == doctest::Approx(p.Fc));
}

TEST_CASE("stribeck: float and double agree to float precision") {
  const Stribeck<float> sf;
  const Stribeck<double> sd;
  for (int i = -50; i <= 50; ++i) {
    const double v = 1e-4 * i;
    CHECK(static_cast<double>(sf.force(static_cast<float>(v))) == doctest::Approx(sd.force(v)).epsilon(1e-5));
  }
}

TEST_CASE("stribeck: validate names the bad field") {
  StribeckParams<double> p;
  CHECK(p.validate().ok());
  p.vs = 0.0;
  CHECK(std::string(p.validate().field) == "vs");
  CHECK(frictionctl::io::format_error(p.validate()) == "vs = 0: must be > 0");
  p = {};
  p.Fs = 0.5;  // below Fc
  CHECK(std::string(p.validate().field) == "Fs");
  CHECK(frictionctl::io::format_error(p.validate()) == "Fs = 0.5: must be >= Fc");
  p = {};
  p.Fc = std::nan("");
  CHECK(frictionctl::io::format_error(p.validate()) == "Fc = nan: must be finite");
}
