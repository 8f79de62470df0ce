// Signal sums of loop descriptions: SignalSum::value (what the disturbance needs, no cosines) is
// eval's value bit for bit, for every kind of term and at jumps.
#include <cmath>
#include <cstring>
#include <random>

#include <doctest/doctest.h>

#include "frictionctl/sim/signal.hpp"

namespace fc = frictionctl;
using namespace fc::signal_terms;

TEST_CASE("sim.signal: value(t) equals eval(t)'s value bit for bit") {
  Sines s;
  s.offset = 0.1;
  s.amplitude = {0.5, 0.5, 0.25};
  s.omega = {2.0, 5.0, 1.25};
  s.phase = {0.0, std::acos(-1.0) / 2, 0.3};
  s.envelope_omega = 0.02 * std::acos(-1.0);
  s.envelope_phase = 0.1;
  s.step_fraction = 0.2;
  s.t_step = 75.0;
  Sines plain;
  plain.amplitude = {0.3};
  plain.omega = {0.5};
  plain.phase = {0.0};
  Step st;
  st.t = 60.0;
  st.height = 0.2;
  Ramp rp;
  rp.t0 = 10.0;
  rp.t1 = 30.0;
  rp.height = 0.5;
  Chirp ch;
  Table tb;
  tb.t = {0.0, 20.0, 50.0, 120.0};
  tb.y = {0.0, 1.0, -0.5, 0.25};
  const fc::SignalSum sums[] = {fc::SignalSum({s}), fc::SignalSum({plain}),
                                fc::SignalSum({s, st, rp, ch, tb, plain}), fc::SignalSum()};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> time(0.0, 150.0);
  for (const auto& sum : sums) {
    for (int k = 0; k < 5000; ++k) {
      const double t = k < 4 ? (k == 0 ? 60.0 : k == 1 ? 75.0 : k == 2 ? 0.0 : 10.0) : time(rng);
      double v, dv;
      sum.eval(t, v, dv);
      const double w = sum.value(t);
      REQUIRE(std::memcmp(&v, &w, sizeof v) == 0);
    }
  }
}
