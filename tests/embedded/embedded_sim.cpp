// The closed loop of a firmware-in-the-loop test, built with -fno-exceptions -fno-rtti for float:
// the motor with LuGre friction under the 3-loop cascade, integrated with RK4, must track; DOP853
// and DOPRI5 on the same loop must report its stiffness as a status; RODAS (linearly implicit) must
// integrate the stiff plant with its input held, as between two samples of a firmware loop, and
// agree with small RK4 steps.
#include <cmath>
#include <utility>

#include "frictionctl/frictionctl.hpp"

int main() {
  using S = float;
  using Plant = frictionctl::InductionMotor<S, frictionctl::LuGre<S>>;
  using Ctrl = frictionctl::Cascade<S, 3>;
  frictionctl::CascadeParams<S, 3> cp;
  cp.delta1 << 25.0f, 100.0f, 500.0f;
  cp.delta2 << 2.3f, 10.0f, 50.0f;
  cp.lambda << 5.0f, 20.0f, 50.0f;
  const frictionctl::InductionMotorParams<S> mp{};
  cp.g << 1.0f, mp.K_T / mp.J, mp.b;
  frictionctl::SignalParams<S, 2> rp;
  rp.amplitude << 1.0f, 0.0f;
  rp.omega << 1.0f, 0.0f;
  frictionctl::SignalParams<S, 2> dp;
  dp.offset = 0.8f;
  const Plant plant(mp);
  const frictionctl::ClosedLoop<Plant, Ctrl> loop{plant, Ctrl(cp), frictionctl::Signal<S, 2>(rp),
                                                  frictionctl::Signal<S, 2>(dp)};
  auto X = loop.initial_state(plant.initial_state());
  auto f = [&loop](S t, const decltype(X)& x, decltype(X)& dx) noexcept { loop.deriv(t, x, dx); };
  static_assert(noexcept(frictionctl::rk4_integrate(f, S(0), S(1), X, 1)), "the embedded closed loop stays no-throw");
  frictionctl::MetricsAccumulator<S> acc(2.0f, 4.0f);
  const S h = 2e-6f;  // explicit RK4 needs small steps on the stiff bristles
  S t = 0;
  for (int k = 0; k < 2000; ++k) {  // 4 s, sampled every 2 ms
    frictionctl::rk4_integrate(f, t, t + 0.002f, X, static_cast<int>(0.002f / h + 0.5f));
    t += 0.002f;
    const auto p = loop.probe(t, X);
    acc.add(t, X(0) - p.r, p.out.u, false);
  }
  const auto m = acc.result();
  if (!(std::isfinite(m.max_abs_error) && m.max_abs_error < 0.05f)) return 1;

  // DOP853 on the same loop: no exception to throw, so the stiff bristles come back as a status.
  using D = frictionctl::Dop853<decltype(f), decltype(X)>;
  static_assert(noexcept(std::declval<D&>().step(S(1))), "the embedded DOP853 step stays no-throw");
  decltype(X) atol = decltype(X)::Constant(1e-6f);
  atol(3) = 1e-9f;  // LuGre's z, of order Fs / sigma0
  frictionctl::Dop853Options<S> o;
  o.rtol = 1e-4f;
  D dop(f, S(0), loop.initial_state(plant.initial_state()), atol, o);
  decltype(X) xo;
  if (dop.advance(S(1), S(1), xo) != frictionctl::Dop853Status::stiff) return 2;
  using D5 = frictionctl::Dopri5<decltype(f), decltype(X)>;
  static_assert(noexcept(std::declval<D5&>().step(S(1))), "the embedded DOPRI5 step stays no-throw");
  frictionctl::Dopri5Options<S> o5;
  o5.rtol = 1e-4f;
  D5 dp5(f, S(0), loop.initial_state(plant.initial_state()), atol, o5);
  if (dp5.advance(S(1), S(1), xo) != frictionctl::Dop853Status::stiff) return 3;

  // RODAS on the plant alone, u held at 6 V, the load 0.8 N m: 0.5 s against RK4 at 1e-6 s.
  struct Held {
    const Plant* p;
    void operator()(S, const Plant::State& x, Plant::State& dx) const noexcept { p->deriv(x, 6.0f, 0.8f, dx); }
    void jacobian(S, const Plant::State& x, Eigen::Matrix<S, Plant::nx, Plant::nx>& J) const noexcept {
      p->jacobian(x, 6.0f, 0.8f, J);
    }
  };
  using R = frictionctl::Rodas4<Held, Plant::State>;
  static_assert(noexcept(std::declval<R&>().step(S(1))), "the embedded RODAS step stays no-throw");
  Plant::State xa = Plant::State::Constant(1e-4f);
  xa(3) = 1e-9f;
  frictionctl::Rodas4Options<S> ro;
  ro.rtol = 1e-4f;
  R ros(Held{&plant}, S(0), plant.initial_state(), xa, ro);
  Plant::State xr, xk = plant.initial_state();
  const Held held{&plant};
  for (int k = 1; k <= 10; ++k) {  // compared every 0.05 s
    const S t0 = 0.05f * static_cast<S>(k - 1), t1 = 0.05f * static_cast<S>(k);
    if (ros.advance(t1, S(0.5), xr) != frictionctl::Dop853Status::ok) return 4;
    frictionctl::rk4_integrate(held, t0, t1, xk, 50000);
    for (int i = 0; i < 3; ++i)
      if (!(std::abs(xr(i) - xk(i)) <= 1e-3f * (1.0f + std::abs(xk(i))))) return 5;
  }
  return 0;
}
