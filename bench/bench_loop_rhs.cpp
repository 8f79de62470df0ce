// Cost of the runtime composition: the closed-loop right-hand side of a loop description
// (DynLoop: controllers behind a virtual call, runtime-sized state, signal sums) against the same
// loop composed at compile time (the embedded ClosedLoop with Signal<2>), on the same states.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <memory>

#include "frictionctl/control/cascade.hpp"
#include "frictionctl/control/switcher.hpp"
#include "frictionctl/control/twisting.hpp"
#include "frictionctl/friction/lugre.hpp"
#include "frictionctl/integrate/rk4.hpp"
#include "frictionctl/plants/induction_motor.hpp"
#include "frictionctl/plants/pendulum.hpp"
#include "frictionctl/sim/closed_loop.hpp"
#include "frictionctl/sim/dyn_loop.hpp"

namespace fc = frictionctl;

namespace {

constexpr int kStates = 256;

template <typename Loop, typename X>
void time_rhs(benchmark::State& state, const Loop& loop, const std::array<X, kStates>& xs, X dx) {
  int k = 0;
  double t = 0.0;
  for (auto _ : state) {
    loop.deriv(t, xs[k], dx);
    benchmark::DoNotOptimize(dx.data());
    k = (k + 1) & (kStates - 1);
    t += 1e-3;
  }
  state.SetItemsProcessed(state.iterations());
}

// ---- pendulum: twisting until 15, then the 2-loop cascade (the preset) ----
fc::CascadeParams<double, 2> pendulum_cascade() {
  fc::CascadeParams<double, 2> c;
  c.delta1 << 12.0, 7.0;
  c.delta2 << 1.0, 0.5;
  c.lambda << 2.0, 10.0;
  c.u_min = -50.0;
  c.u_max = 50.0;
  return c;
}
fc::TwistingParams<double> pendulum_twisting() {
  fc::TwistingParams<double> t;
  t.r1 = 30.0;
  t.r2 = 15.0;
  t.u_min = -50.0;
  t.u_max = 50.0;
  return t;
}

template <typename X>
std::array<X, kStates> states(int n) {
  std::array<X, kStates> xs;
  for (int k = 0; k < kStates; ++k) {
    X x(n);
    for (int i = 0; i < n; ++i) x(i) = 0.3 * std::sin(0.7 * k + 1.3 * i) + 1e-3 * i;
    xs[static_cast<std::size_t>(k)] = x;
  }
  return xs;
}

/// A whole fixed-step run: 1 s of the preset's RK4 (dt = 1e-4, 10^4 steps, 4 x 10^4 right-hand
/// sides) from the same initial state, so both loops take the same steps; the integrator's work on
/// the state vectors (runtime-sized for the description) is included.
template <typename Loop, typename X>
void time_rk4_run(benchmark::State& state, const Loop& loop, const X& x0) {
  for (auto _ : state) {
    X x = x0;
    fc::rk4_integrate([&loop](double t, const X& xx, X& dx) { loop.deriv(t, xx, dx); }, 0.0, 1.0, x, 10000);
    benchmark::DoNotOptimize(x.data());
  }
  state.SetItemsProcessed(state.iterations() * 40000);
}

using PendulumSwitcher = fc::Switcher<fc::Twisting<double, 2>, fc::Cascade<double, 2>>;
using PendulumCompileTime = fc::ClosedLoop<fc::Pendulum<double>, PendulumSwitcher>;
using PendulumDescription = fc::DynLoop<fc::Pendulum<double>>;

PendulumCompileTime pendulum_compile_time() {
  fc::SwitcherParams<double> sp;
  sp.t_switch = 1e9;  // twisting drives, the cascade tracks: the preset's first phase
  fc::SignalParams<double, 2> r, d;
  r.amplitude(0) = 1.0;
  r.omega(0) = 1.0;
  d.amplitude << 0.5, 0.5;
  d.omega << 2.0, 5.0;
  d.phase(1) = M_PI / 2;
  return PendulumCompileTime(
      fc::Pendulum<double>(),
      PendulumSwitcher(fc::Twisting<double, 2>(pendulum_twisting()), fc::Cascade<double, 2>(pendulum_cascade()), sp),
      fc::Signal<double, 2>(r), fc::Signal<double, 2>(d));
}

PendulumDescription pendulum_description() {
  fc::Schedule<2>::Stage a, b;
  a.controller = std::make_shared<fc::ControllerModel<fc::Twisting<double, 2>>>(fc::Twisting<double, 2>(pendulum_twisting()));
  b.t_on = 1e9;
  b.controller = std::make_shared<fc::ControllerModel<fc::Cascade<double, 2>>>(fc::Cascade<double, 2>(pendulum_cascade()));
  fc::signal_terms::Sines r, d;
  r.amplitude = {1.0};
  r.omega = {1.0};
  r.phase = {0.0};
  d.amplitude = {0.5, 0.5};
  d.omega = {2.0, 5.0};
  d.phase = {0.0, M_PI / 2};
  return PendulumDescription(fc::Pendulum<double>(), fc::Schedule<2>({a, b}), fc::SignalSum({r}), fc::SignalSum({d}));
}

void BM_PendulumRhs_CompileTime(benchmark::State& state) {
  const auto loop = pendulum_compile_time();
  using X = PendulumCompileTime::State;
  time_rhs(state, loop, states<X>(X::RowsAtCompileTime), X());
}
BENCHMARK(BM_PendulumRhs_CompileTime);

void BM_PendulumRhs_Description(benchmark::State& state) {
  const auto loop = pendulum_description();
  using X = PendulumDescription::State;
  time_rhs(state, loop, states<X>(loop.n()), X(loop.n()));
}
BENCHMARK(BM_PendulumRhs_Description);

// The same initial state for both: the pendulum at rest, the controllers' own initial states.
void BM_PendulumRk4Run_CompileTime(benchmark::State& state) {
  const auto loop = pendulum_compile_time();
  time_rk4_run(state, loop, loop.initial_state(fc::Pendulum<double>().initial_state()));
}
BENCHMARK(BM_PendulumRk4Run_CompileTime)->Unit(benchmark::kMillisecond);

void BM_PendulumRk4Run_Description(benchmark::State& state) {
  const auto loop = pendulum_description();
  time_rk4_run(state, loop, loop.initial_state(fc::Pendulum<double>().initial_state()));
}
BENCHMARK(BM_PendulumRk4Run_Description)->Unit(benchmark::kMillisecond);

// ---- induction motor with LuGre, 3-loop cascade (the preset) ----
fc::CascadeParams<double, 3> motor_cascade() {
  fc::CascadeParams<double, 3> c;
  c.delta1 << 25.0, 100.0, 500.0;
  c.delta2 << 2.3, 10.0, 50.0;
  c.lambda << 5.0, 20.0, 50.0;
  c.g << 1.0, 100.0, 50.0;
  c.u_min = -100.0;
  c.u_max = 100.0;
  return c;
}
using Motor = fc::InductionMotor<double, fc::LuGre<double>>;

void BM_MotorRhs_CompileTime(benchmark::State& state) {
  fc::SignalParams<double, 2> r, d;
  r.amplitude(0) = 5.6;
  r.omega(0) = 0.4 * M_PI;
  r.envelope_omega = 0.02 * M_PI;
  d.offset = 0.8;
  const fc::ClosedLoop<Motor, fc::Cascade<double, 3>> loop(Motor{}, fc::Cascade<double, 3>(motor_cascade()),
                                                           fc::Signal<double, 2>(r), fc::Signal<double, 2>(d));
  using X = typename std::decay_t<decltype(loop)>::State;
  time_rhs(state, loop, states<X>(X::RowsAtCompileTime), X());
}
BENCHMARK(BM_MotorRhs_CompileTime);

void BM_MotorRhs_Description(benchmark::State& state) {
  using Loop = fc::DynLoop<Motor>;
  fc::Schedule<3>::Stage a;
  a.controller = std::make_shared<fc::ControllerModel<fc::Cascade<double, 3>>>(fc::Cascade<double, 3>(motor_cascade()));
  fc::signal_terms::Sines r;
  r.amplitude = {5.6};
  r.omega = {0.4 * M_PI};
  r.phase = {0.0};
  r.envelope_omega = 0.02 * M_PI;
  fc::signal_terms::Constant d;
  d.value = 0.8;
  const Loop loop(Motor{}, fc::Schedule<3>({a}), fc::SignalSum({r}), fc::SignalSum({d}));
  using X = Loop::State;
  time_rhs(state, loop, states<X>(loop.n()), X(loop.n()));
}
BENCHMARK(BM_MotorRhs_Description);

}  // namespace

BENCHMARK_MAIN();
