// Compiled with -fno-exceptions -fno-rtti: every control header instantiated for float, each
// controller closing the loop on a small chained plant. Returns non-zero when one fails to track.
#include <cmath>

#include "frictionctl/control.hpp"
#include "frictionctl/integrate/rk4.hpp"

namespace fc = frictionctl;

namespace {

// Mass with Coulomb friction in chained form: x0' = x1, x1' = -0.5 sign(x1) + u (order 2); order 3
// adds a first-order actuator x2' = -x2 + u driving x1.
template <int N>
struct Plant {
  using State = fc::Vec<float, N>;
  float u = 0.0f;
  void operator()(float, const State& x, State& dx) const noexcept {
    dx(0) = x(1);
    if constexpr (N == 2) {
      dx(1) = -0.5f * fc::sign(x(1)) + u;
    } else {
      dx(1) = -0.5f * fc::sign(x(1)) + x(2);
      dx(2) = -x(2) + u;
    }
  }
};

// Runs a sampled controller for t_end on a sine reference; returns the max |e| over the last 20 %.
template <typename C>
float run(C& c, float t_end) {
  constexpr int N = C::ny;
  Plant<N> plant;
  typename Plant<N>::State x = Plant<N>::State::Zero();
  x(0) = 0.2f;
  const float dt = 1e-3f;
  const int n = static_cast<int>(t_end / dt);
  c.reset(x, 0.0f);
  float worst = 0.0f;
  for (int k = 0; k < n; ++k) {
    const float t = static_cast<float>(k) * dt;
    const float r = 0.3f * std::sin(0.5f * t), dr = 0.15f * std::cos(0.5f * t);
    plant.u = c.step(x, r, dr, dt);
    fc::rk4_step(plant, t, x, dt);
    static_assert(noexcept(fc::rk4_step(plant, t, x, dt)), "a no-throw right-hand side keeps the RK4 step no-throw");
    if (!std::isfinite(x(0))) return 1e9f;
    if (k > n * 4 / 5) worst = std::fmax(worst, std::fabs(x(0) - r));
  }
  return worst;
}

// The same loop with what firmware measures: the position through a 4096-count-per-unit encoder and
// the velocity from Levant's differentiator of it (position-only feedback).
template <typename C>
float run_encoder(C& c, float t_end, float L = 20.0f) {
  Plant<2> plant;
  typename Plant<2>::State x = Plant<2>::State::Zero();
  x(0) = 0.2f;
  fc::MeasurementParams<float, 2> mp;
  mp.sensed[0] = true;
  mp.sensor[0].quantize = true;
  mp.sensor[0].counts_per_unit = 4096.0f;
  mp.differentiate = true;
  mp.channel = 1;
  mp.differentiator.order = 1;
  mp.differentiator.L = L;
  if (!mp.validate().ok()) return 1e9f;
  fc::MeasurementChain<float, 2> meas(mp);
  const float dt = 1e-3f;
  const int n = static_cast<int>(t_end / dt);
  c.reset(meas.reset(x), 0.0f);
  float worst = 0.0f;
  for (int k = 0; k < n; ++k) {
    const float t = static_cast<float>(k) * dt;
    const float r = 0.3f * std::sin(0.5f * t), dr = 0.15f * std::cos(0.5f * t);
    const auto y = k == 0 ? meas.last() : meas.sample(x, dt);
    plant.u = c.step(y, r, dr, dt);
    fc::rk4_step(plant, t, x, dt);
    if (!std::isfinite(x(0))) return 1e9f;
    if (k > n * 4 / 5) worst = std::fmax(worst, std::fabs(x(0) - r));
  }
  return worst;
}

}  // namespace

int main() {
  fc::Cascade2<float> c2;
  fc::Cascade3<float> c3;
  fc::Ihosmc<float> c1;
  if (!c1.validate().ok() || !c2.validate().ok() || !c3.validate().ok()) return 1;
  if (run(c2, 20.0f) > 0.01f) return 2;
  if (run(c3, 20.0f) > 0.01f) return 3;
  fc::TwistingParams<float> tp;
  tp.r1 = 4.0f;
  tp.r2 = 2.0f;
  fc::Twisting<float> tw(tp);
  if (run(tw, 20.0f) > 0.01f) return 4;
  fc::SuperTwisting<float> st;
  if (run(st, 20.0f) > 0.02f) return 5;
  fc::Pid<float> pid;
  if (run(pid, 20.0f) > 0.1f) return 6;
  fc::SwitcherParams<float> sp;
  sp.t_switch = 5.0f;
  fc::Switcher<fc::NullController<float, 2>, fc::Cascade2<float>> sw({}, c2, sp);
  if (run(sw, 25.0f) > 0.01f || !sw.switched()) return 7;
  // implicit discretisations (sampled form)
  tp.implicit = true;
  fc::Twisting<float> twi(tp);
  if (run(twi, 20.0f) > 0.01f) return 8;
  fc::SuperTwistingParams<float> stp;
  stp.implicit = true;
  fc::SuperTwisting<float> sti(stp);
  if (run(sti, 20.0f) > 0.02f) return 9;
  fc::CascadeParams<float, 2> cp;
  cp.implicit = true;
  fc::Cascade2<float> c2i(cp);
  if (run(c2i, 20.0f) > 0.01f) return 10;
  fc::CascadeParams<float, 2> cpp;
  cpp.implicit = true;
  cpp.p = fc::Vec<float, 2>::Constant(3.0f);  // the Newton path of the implicit Hoelder step
  fc::Cascade2<float> c2p(cpp);
  if (run(c2p, 20.0f) > 0.01f) return 11;
  // position-only feedback through the encoder and the differentiator
  fc::Cascade2<float> c2e;
  if (run_encoder(c2e, 20.0f) > 0.002f) return 12;
  // a differentiator slower than the inner loop it feeds destabilises the cascade (docs/control.md)
  fc::Cascade2<float> c2slow;
  if (!(run_encoder(c2slow, 20.0f, 5.0f) > 1.0f)) return 14;
  if (run_encoder(twi, 20.0f) > 0.01f) return 13;
  return 0;
}
