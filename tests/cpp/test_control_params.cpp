// Invalid gains are rejected by name (and element index).
#include <string>

#include <doctest/doctest.h>

#include "frictionctl/control.hpp"
#include "frictionctl/io/params_io.hpp"

namespace fc = frictionctl;
using fc::io::format_error;

TEST_CASE("control: cascade defaults are the chapter's gains and valid") {
  const fc::CascadeParams<double, 2> p;
  CHECK(p.validate().ok());
  CHECK(p.delta1(0) == 25.0);
  CHECK(p.delta1(1) == 10.0);
  CHECK(p.delta2(0) == 2.3);
  CHECK(p.delta2(1) == 1.0);
  CHECK(fc::CascadeParams<float, 3>().validate().ok());
  CHECK(fc::CascadeParams<double, 1>().validate().ok());
}

TEST_CASE("control: cascade validate names the bad gain and its loop") {
  fc::CascadeParams<double, 2> p;
  p.delta2(1) = 10.0;  // not below delta1
  CHECK(format_error(p.validate()) == "delta1[1] = 10: must be > delta2 10");
  p = {};
  p.delta2(0) = -1.0;
  CHECK(format_error(p.validate()) == "delta2[0] = -1: must be > 0");
  p = {};
  p.lambda(1) = 0.0;
  CHECK(format_error(p.validate()) == "lambda[1] = 0: must be > 0");
  p = {};
  p.p(0) = 1.0;
  CHECK(format_error(p.validate()) == "p[0] = 1: must be > 1");
  p = {};
  p.g(1) = 0.0;
  CHECK(format_error(p.validate()) == "g[1] = 0: must be nonzero");
  p = {};
  p.ff(0) = 1.5;
  CHECK(format_error(p.validate()) == "ff[0] = 1.5: must be <= 1");
  p = {};
  p.u_min = 2.0;
  p.u_max = 1.0;
  CHECK(format_error(p.validate()) == "u_max = 1: must be > u_min");
}

TEST_CASE("control: baseline and switcher parameters validate by name") {
  fc::TwistingParams<double> t;
  CHECK(t.validate().ok());
  t.r2 = 3.0;
  CHECK(format_error(t.validate()) == "r1 = 2: must be > r2 3");
  fc::SuperTwistingParams<double> s;
  CHECK(s.validate().ok());
  s.k2 = 0.0;
  CHECK(format_error(s.validate()) == "k2 = 0: must be > 0");
  fc::PidParams<double> pid;
  CHECK(pid.validate().ok());
  pid.kd = -1.0;
  CHECK(format_error(pid.validate()) == "kd = -1: must be >= 0");
  pid = {};
  pid.u_max = pid.u_min;
  CHECK(std::string(pid.validate().field) == "u_max");
  fc::SwitcherParams<double> sw;
  sw.t_switch = -1.0;
  CHECK(format_error(sw.validate()) == "t_switch = -1: must be >= 0");
  // a switcher reports its parts' errors too
  t = {};
  t.r1 = 0.5;
  const fc::Switcher<fc::Twisting<double>, fc::Cascade2<double>> bad{fc::Twisting<double>(t), {}, {}};
  CHECK(std::string(bad.validate().field) == "r1");
}
