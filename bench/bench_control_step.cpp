// Cost of one sampled step of the 3-loop IHOSMC cascade with observers (the firmware hot path).
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>

#include "frictionctl/control/cascade.hpp"
#include "frictionctl/control/sensor.hpp"

namespace fc = frictionctl;

namespace {

// Measurements and references of a tracking run near the reference (errors of both signs, the
// actuator mostly unsaturated), cycled so that nothing is hoisted out of the timed loop.
template <typename Scalar>
struct Samples {
  static constexpr int n = 1024;
  std::array<fc::Vec<Scalar, 3>, n> y;
  std::array<Scalar, n> r, dr;
  Samples() {
    for (int k = 0; k < n; ++k) {
      const double t = 1e-3 * k * 37.0;
      r[k] = static_cast<Scalar>(0.3 * std::sin(0.5 * t));
      dr[k] = static_cast<Scalar>(0.15 * std::cos(0.5 * t));
      y[k] << static_cast<Scalar>(0.3 * std::sin(0.5 * t) + 1e-3 * std::sin(7.0 * t)),
          static_cast<Scalar>(0.15 * std::cos(0.5 * t) + 5e-3 * std::cos(11.0 * t)),
          static_cast<Scalar>(0.2 * std::sin(3.0 * t));
    }
  }
};

template <typename Scalar>
void run(benchmark::State& state, const fc::CascadeParams<Scalar, 3>& p) {
  static const Samples<Scalar> s;
  fc::Cascade3<Scalar> c(p);
  c.reset(s.y[0], s.r[0]);
  const Scalar dt = Scalar(1e-3);
  int k = 0;
  for (auto _ : state) {
    Scalar u = c.step(s.y[k], s.r[k], s.dr[k], dt);
    benchmark::DoNotOptimize(u);
    k = (k + 1) & (Samples<Scalar>::n - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

}  // namespace

/// The chapter's configuration: p = 2 (sqrt fast path), observers on, saturation at +-10.
template <typename Scalar>
static void BM_Cascade3Step(benchmark::State& state) {
  fc::CascadeParams<Scalar, 3> p;
  p.u_min = Scalar(-10);
  p.u_max = Scalar(10);
  run<Scalar>(state, p);
}
BENCHMARK_TEMPLATE(BM_Cascade3Step, double);
BENCHMARK_TEMPLATE(BM_Cascade3Step, float);

/// A general exponent (p = 3): pow() instead of sqrt.
template <typename Scalar>
static void BM_Cascade3StepPow(benchmark::State& state) {
  fc::CascadeParams<Scalar, 3> p;
  p.p.setConstant(Scalar(3));
  p.u_min = Scalar(-10);
  p.u_max = Scalar(10);
  run<Scalar>(state, p);
}
BENCHMARK_TEMPLATE(BM_Cascade3StepPow, double);
BENCHMARK_TEMPLATE(BM_Cascade3StepPow, float);

/// Firmware: the angle through a 4096-count encoder, the speed from Levant's first-order
/// differentiator of it, the current read directly, then the cascade's step (the
/// induction-motor-encoder preset's sample).
template <typename Scalar>
static void BM_EncoderCascade3Step(benchmark::State& state) {
  static const Samples<Scalar> s;
  fc::CascadeParams<Scalar, 3> p;
  p.u_min = Scalar(-10);
  p.u_max = Scalar(10);
  fc::MeasurementParams<Scalar, 3> mp;
  mp.sensed[0] = true;
  mp.sensor[0].quantize = true;
  mp.sensor[0].counts_per_unit = Scalar(651.8986469044033);
  mp.differentiate = true;
  mp.differentiator.order = 1;
  mp.differentiator.L = Scalar(50);
  fc::MeasurementChain<Scalar, 3> meas(mp);
  fc::Cascade3<Scalar> c(p);
  c.reset(meas.reset(s.y[0]), s.r[0]);
  const Scalar dt = Scalar(1e-3);
  int k = 0;
  for (auto _ : state) {
    Scalar u = c.step(meas.sample(s.y[k], dt), s.r[k], s.dr[k], dt);
    benchmark::DoNotOptimize(u);
    k = (k + 1) & (Samples<Scalar>::n - 1);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_TEMPLATE(BM_EncoderCascade3Step, double);
BENCHMARK_TEMPLATE(BM_EncoderCascade3Step, float);

BENCHMARK_MAIN();
