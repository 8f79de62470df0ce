#include <cmath>
#include <string>

#include <doctest/doctest.h>

#include "frictionctl/friction/coulomb.hpp"
#include "frictionctl/integrate/rk4.hpp"
#include "frictionctl/io/params_io.hpp"

using frictionctl::Coulomb;
using frictionctl::CoulombParams;
using frictionctl::Vec;

namespace {

// doctest::Approx adds 1.0 to its tolerance scale, which makes it absolute for micro-metre
// quantities; this one is purely relative.
doctest::Approx rel(double x, double eps) { return doctest::Approx(x).epsilon(eps).scale(0.0); }

}  // namespace

namespace {

// A block of mass m under a constant applied force, integrated with fixed-step RK4:
// m x'' = f_applied - F(v, f_applied). Returns (x, v) at t_end and the largest |v| seen.
struct BlockRun {
  double x, v, v_max_abs;
};

BlockRun run_block(const Coulomb<double>& c, double mass, double f_applied, double v0, double t_end, double h,
                   double t_record_from = 0.0) {
  Vec<double, 2> s;
  s << 0.0, v0;
  auto rhs = [&](double, const Vec<double, 2>& y, Vec<double, 2>& dy) {
    dy(0) = y(1);
    dy(1) = (f_applied - c.force(y(1), 0.0, f_applied)) / mass;
  };
  double v_max = 0.0;
  const int n = static_cast<int>(std::lround(t_end / h));
  for (int i = 0; i < n; ++i) {
    frictionctl::rk4_step(rhs, i * h, s, h);
    if ((i + 1) * h >= t_record_from) v_max = std::max(v_max, std::abs(s(1)));
  }
  return {s(0), s(1), v_max};
}

}  // namespace

TEST_CASE("coulomb: a block under a force below Fs stays stuck, above Fs it breaks away") {
  CoulombParams<double> p;  // Fc = 1, Fs = 1.5
  for (const double dv : {0.0, 1e-4}) {
    p.dv = dv;
    const Coulomb<double> c(p);
    for (const double f : {0.0, 0.7, 1.2, 1.49, -1.49}) {
      const BlockRun r = run_block(c, 2.0, f, 0.0, 1.0, 1e-3);
      CHECK(r.x == 0.0);
      CHECK(r.v_max_abs == 0.0);
      CHECK(c.sticks(0.0, f));
    }
    // Above breakaway: inside the band the net force is f - Fs sign(f) until |v| = dv (at t_esc),
    // then (f - Fc sign(f)): two phases of constant acceleration.
    for (const double f : {1.51, 3.0, -2.0}) {
      CHECK_FALSE(c.sticks(0.0, f));
      const double m = 2.0, t = 1.0, sg = f > 0 ? 1.0 : -1.0;
      const BlockRun r = run_block(c, m, f, 0.0, t, 1e-4);
      const double t_esc = dv * m / (std::abs(f) - p.Fs), a = (f - sg * p.Fc) / m;
      const double v_exp = sg * dv + a * (t - t_esc);
      const double x_exp = 0.5 * sg * dv * t_esc + sg * dv * (t - t_esc) + 0.5 * a * (t - t_esc) * (t - t_esc);
      CHECK(r.v == rel(v_exp, 1e-3));
      CHECK(r.x == rel(x_exp, 1e-3));
    }
  }
}

TEST_CASE("coulomb: a sliding block decelerates at (Fc - f)/m and the Karnopp band holds it") {
  // v0 = 1 against f = 0.5 < Fc: it stops at t = m v0 / (Fc - f) = 2 s, then f < Fs keeps it stuck.
  CoulombParams<double> p;
  p.dv = 1e-3;  // wider than one step's velocity change while sliding, h (Fc - f)/m = 5e-4
  const Coulomb<double> c(p);
  const BlockRun mid = run_block(c, 1.0, 0.5, 1.0, 1.0, 1e-3);
  CHECK(mid.v == rel(0.5, 1e-9));
  CHECK(mid.x == rel(0.75, 1e-9));
  const BlockRun end = run_block(c, 1.0, 0.5, 1.0, 4.0, 1e-3, 2.1);
  CHECK(end.v_max_abs <= p.dv);
  // Stopping distance m v0^2 / (2 (Fc - f)) = 1, plus a creep of at most dv (t - 2) in the band.
  CHECK(end.x == rel(1.0, 3e-3));
}

TEST_CASE("coulomb: force levels, sign and stiction balance") {
  CoulombParams<double> p;
  p.Fv = 0.2;
  const Coulomb<double> c(p);
  CHECK(c.force(2.0, 0.0, 100.0) == doctest::Approx(1.0 + 0.4));  // sliding ignores f_applied
  CHECK(c.force(-2.0, 0.0, 0.0) == doctest::Approx(-1.4));
  CHECK(c.force(0.0, 0.0, 0.9) == 0.9);    // balances the applied force...
  CHECK(c.force(0.0, 0.0, -7.0) == -1.5);  // ...up to Fs
  CHECK(c.force(0.0, 0.0, 0.0) == 0.0);
  CHECK(c.steady_force(0.0) == 0.0);
  Vec<double, 0> z;
  CHECK(c.force(z, 0.0, 3.0, 1.2) == 1.2);
  for (double v = 1e-9; v < 1e3; v *= 3.1) {
    CHECK(c.steady_force(-v) == -c.steady_force(v));
    CHECK(c.steady_force(v) >= p.Fc);
  }
}

TEST_CASE("coulomb: float and double agree to float precision") {
  CoulombParams<float> pf;
  pf.Fv = 0.3f;
  CoulombParams<double> pd;
  pd.Fv = 0.3;
  const Coulomb<float> cf(pf);
  const Coulomb<double> cd(pd);
  for (int i = -50; i <= 50; ++i) {
    const double v = 0.037 * i, f = 0.05 * i;
    CHECK(static_cast<double>(cf.force(static_cast<float>(v), 0.0f, static_cast<float>(f))) ==
          doctest::Approx(cd.force(v, 0.0, f)).epsilon(1e-6));
  }
}

TEST_CASE("coulomb: validate names the bad field") {
  CoulombParams<double> p;
  CHECK(p.validate().ok());
  p.Fs = 0.5;
  CHECK(frictionctl::io::format_error(p.validate()) == "Fs = 0.5: must be >= Fc");
  p = {};
  p.dv = -1.0;
  CHECK(frictionctl::io::format_error(p.validate()) == "dv = -1: must be >= 0");
  p = {};
  p.Fv = INFINITY;
  CHECK(std::string(p.validate().field) == "Fv");
  p = {};
  p.Fc = -0.1;
  CHECK(std::string(p.validate().field) == "Fc");
}

TEST_CASE("coulomb: event-tracked modes override the band: stick holds, slides are smooth in v") {
  CoulombParams<double> p;
  p.Fc = 0.3;
  p.Fs = 0.45;
  p.Fv = 0.1;
  p.dv = 1e-3;
  Coulomb<double> c(p);
  CHECK(c.mode() == frictionctl::StictionMode::band);
  CHECK(c.force(5e-4, 0.0, 0.2) == 0.2);  // band: inside dv counts as rest

  c.set_mode(frictionctl::StictionMode::stick);
  // Held whatever the velocity says: F cancels the applied force, dF/dv = 0. Past Fs too (a
  // trial step overshooting breakaway stays smooth; the simulator ends the phase at Fs).
  CHECK(c.force(0.0, 0.0, 0.2) == 0.2);
  CHECK(c.force(0.01, 0.0, -0.4) == -0.4);
  CHECK(c.force(0.0, 0.0, 0.46) == 0.46);
  CHECK(c.sticks(0.0, 0.44));
  CHECK(c.sticks(0.0, 0.46));
  CHECK(c.partials({}, 0.01).dF_dv == 0.0);

  c.set_mode(frictionctl::StictionMode::slide_positive);
  // +Fc + Fv v for any v, also a slightly negative one within a trial step, and never stuck.
  CHECK(c.force(2.0, 0.0, 0.1) == doctest::Approx(0.3 + 0.1 * 2.0));
  CHECK(c.force(-1e-6, 0.0, 0.1) == doctest::Approx(0.3 - 1e-7));
  CHECK(c.force(0.0, 0.0, 0.1) == doctest::Approx(0.3));
  CHECK_FALSE(c.sticks(0.0, 0.0));
  CHECK(c.partials({}, 5e-4).dF_dv == 0.1);

  c.set_mode(frictionctl::StictionMode::slide_negative);
  CHECK(c.force(1e-6, 0.0, 0.1) == doctest::Approx(-0.3 + 1e-7));
  CHECK(c.force(-2.0, 0.0, 0.0) == doctest::Approx(-0.3 - 0.2));
  // steady_force is the sliding curve in every mode
  CHECK(c.steady_force(-2.0) == doctest::Approx(-0.5));
}
