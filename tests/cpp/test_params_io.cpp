#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include <doctest/doctest.h>

#include "frictionctl/control/cascade.hpp"
#include "frictionctl/core/math.hpp"
#include "frictionctl/friction/lugre.hpp"
#include "frictionctl/friction/stribeck.hpp"
#include "frictionctl/io/output.hpp"
#include "frictionctl/io/params_io.hpp"

namespace io = frictionctl::io;
using P = frictionctl::StribeckParams<double>;

TEST_CASE("params_io: overrides by name from text and JSON") {
  P p;
  io::set_field_text(p, "Fc", "0.25");
  CHECK(p.Fc == 0.25);
  io::set_field(p, "vs", nlohmann::json(0.002));
  CHECK(p.vs == 0.002);
  io::update_from_json(p, nlohmann::json{{"Fs", 2.0}, {"Fv", 0.0}});
  CHECK(p.Fs == 2.0);
  CHECK(p.Fv == 0.0);
  CHECK(io::to_json(p)["Fs"].get<double>() == 2.0);
}

TEST_CASE("params_io: unknown keys suggest the closest, bad values name the field") {
  P p;
  try {
    io::set_field_text(p, "Fcc", "1");
    FAIL("no exception");
  } catch (const io::UnknownKey& e) {
    CHECK(std::string(e.what()) == "unknown parameter 'Fcc' (did you mean 'Fc'?)");
  }
  CHECK_THROWS_WITH_AS(io::set_field_text(p, "Fc", "abc"), "Fc: expected a number, got 'abc'", std::invalid_argument);
  // decimal only (strtod reads hexadecimal too); an overflow is refused, an underflow is the number read
  CHECK_THROWS_WITH_AS(io::parse_number("0x10", "Fc"), "Fc: expected a decimal number, got '0x10'", std::invalid_argument);
  CHECK_THROWS_WITH_AS(io::parse_number("-0X1p3", "Fc"), "Fc: expected a decimal number, got '-0X1p3'",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(io::parse_number("1e999", "Fc"), "Fc: '1e999' is out of range (beyond 1.8e308)",
                       std::invalid_argument);
  CHECK(io::parse_number("1e-320", "Fc") == 1e-320);
  CHECK(io::parse_number("-1e-400", "Fc") == 0.0);
  CHECK(io::parse_number(" 0.5 ", "Fc") == 0.5);
  CHECK(std::isinf(io::parse_number("inf", "Fc")));  // the range check names it: "must be finite"
  CHECK_THROWS_WITH_AS(io::set_field(p, "Fc", nlohmann::json("x")), "Fc: expected a number, got \"x\"",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(io::update_from_json(p, nlohmann::json::array()), doctest::Contains("expected a JSON object"),
                       std::invalid_argument);
}

TEST_CASE("params_io: describe lists every field with unit and range") {
  const auto d = io::describe(P{});
  REQUIRE(d.size() == 5);
  CHECK(d[2]["name"] == "vs");
  CHECK(d[2]["unit"] == "m/s");
  CHECK(d[2]["range"] == "(0, inf)");
  CHECK(d[0]["range"] == "[0, inf)");
}

TEST_CASE("params_io: an absent limit is an infinity, null in JSON, and only where the field admits it") {
  constexpr double inf = std::numeric_limits<double>::infinity();
  frictionctl::CascadeParams<double, 2> c;
  CHECK(c.u_min == -inf);  // no actuator limit by default (it was +-1e9, which clipped a larger u)
  CHECK(c.u_max == inf);
  CHECK(c.validate().ok());
  CHECK(io::to_json(c)["u_max"].dump() == "null");  // JSON has no inf
  io::set_field(c, "u_max", nlohmann::json(10.0));
  io::set_field(c, "u_min", nlohmann::json(-10.0));
  io::set_field(c, "u_max", nlohmann::json(nullptr));  // null: the infinity u_max admits
  CHECK(c.u_max == inf);
  io::set_field(c, "u_min", nlohmann::json(nullptr));
  CHECK(c.u_min == -inf);
  io::set_field(c, "u_min", nlohmann::json("-inf"));  // how the Python layer passes -math.inf
  CHECK(c.u_min == -inf);
  CHECK_THROWS_WITH_AS(io::set_field(c, "u_min", nlohmann::json("inf"), "controller."),
                       "controller.u_min = inf: must be finite, or -inf", std::invalid_argument);
  io::set_field_text(c, "u_max", "inf");  // the command line's spelling
  CHECK(c.u_max == inf);
  c.u_max = -inf;
  CHECK(io::format_error(c.validate()) == "u_max = -inf: must be finite, or inf");
  // the ranges say which end is admitted
  const auto d = io::describe(frictionctl::CascadeParams<double, 2>{});
  for (const auto& f : d) {
    if (f["name"] == "u_min") CHECK(f["range"] == "[-inf, inf)");
    if (f["name"] == "u_max") CHECK(f["range"] == "(-inf, inf]");
  }
  // a field that admits no infinity refuses null and "inf" by name
  P p;
  CHECK_THROWS_WITH_AS(io::set_field(p, "Fc", nlohmann::json(nullptr)), "Fc: expected a number, got null",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(io::set_field(p, "Fc", nlohmann::json("inf")), "Fc = inf: must be finite", std::invalid_argument);
  // LuGre's vd: inf (the default) keeps sigma1 constant, as exp(-(v/vd)^2) does as vd grows; 0 is refused
  frictionctl::LuGreParams<double> l;
  CHECK(l.vd == inf);
  CHECK(frictionctl::LuGre<double>(l).sigma1(0.5) == l.sigma1);
  l.vd = 1e6;
  CHECK(frictionctl::LuGre<double>(l).sigma1(0.5) == doctest::Approx(l.sigma1).epsilon(1e-12));
  l.vd = 0.0;
  CHECK(io::format_error(l.validate()) == "vd = 0: must be > 0");
}

TEST_CASE("math helpers: sign, sig, sat") {
  using frictionctl::sat;
  using frictionctl::sig;
  using frictionctl::sign;
  CHECK(sign(0.0) == 0.0);
  CHECK(sign(-3.0) == -1.0);
  CHECK(sig(-4.0, 0.5) == doctest::Approx(-2.0));
  CHECK(sig(0.0, 0.5) == 0.0);
  CHECK(sat(12.0, 10.0) == 10.0);
  CHECK(sat(-12.0, 10.0) == -10.0);
}

TEST_CASE("output: format_double round-trips") {
  for (double x : {0.1, 1.0 / 3.0, -2.5e-300, 1e22, 123456789.123456789}) {
    CHECK(std::strtod(io::format_double(x).c_str(), nullptr) == x);
  }
  CHECK(io::format_double(0.5) == "0.5");
}

TEST_CASE("output: format_double is the shortest exact text, and spells non-finite values nan, inf, -inf") {
  // Exact round trip, sign of zero included, down to the subnormals and up to the largest double.
  for (double x : {0.1 + 0.2, 1.0 / 3.0, 5e-324, 2.2250738585072014e-308, 1.7976931348623157e308, -0.0,
                   9007199254740993.0, 0.30000000000000004, 100000.0, 1e-5}) {
    const std::string s = io::format_double(x);
    CHECK_MESSAGE(std::strtod(s.c_str(), nullptr) == x, s);
    CHECK(std::signbit(std::strtod(s.c_str(), nullptr)) == std::signbit(x));
  }
  CHECK(io::format_double(0.1 + 0.2) == "0.30000000000000004");
  CHECK(io::format_double(100000.0) == "1e+05");  // to_chars takes the shorter of fixed and scientific
  CHECK(io::format_double(100.0) == "100");
  CHECK(io::format_double(1e22) == "1e+22");
  CHECK(io::format_double(std::nan("")) == "nan");
  CHECK(io::format_double(-std::nan("")) == "nan");
  CHECK(io::format_double(HUGE_VAL) == "inf");
  CHECK(io::format_double(-HUGE_VAL) == "-inf");
}
