// No heap allocation in the sampled step path. Global operator new is replaced in this test binary
// by a counting one, and so is malloc (Eigen's dynamic matrices allocate through malloc, not new);
// both forward to glibc's allocator, so free() stays consistent.
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include <Eigen/Core>
#include <doctest/doctest.h>

#include "frictionctl/control.hpp"
#include "frictionctl/friction.hpp"
#include "frictionctl/plants/body_friction.hpp"
#include "frictionctl/plants/coulomb_mass.hpp"
#include "frictionctl/plants/induction_motor.hpp"
#include "frictionctl/integrate/rodas4.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

// Under AddressSanitizer (scripts/sanitize) the sanitizer owns malloc and new: the counting
// replacements are left out and the test is skipped there; it runs in every normal build.
#if defined(__SANITIZE_ADDRESS__)
#define FC_ALLOC_COUNTING 0
#else
#define FC_ALLOC_COUNTING 1
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  ++g_allocations;
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t m) {
  ++g_allocations;
  return __libc_calloc(n, m);
}
void* realloc(void* p, std::size_t n) {
  ++g_allocations;
  return __libc_realloc(p, n);
}
}

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++g_allocations;
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#endif

namespace fc = frictionctl;

namespace {
volatile int g_size = 8;
int volatile_size() { return g_size; }
}  // namespace

TEST_CASE("control: 10^5 sampled steps of every controller allocate nothing" * doctest::skip(!FC_ALLOC_COUNTING)) {
  // the counter works: a new-expression and an Eigen dynamic vector are both seen
  const long before_probe = g_allocations.load();
  {
    double* volatile probe = new double[8];  // volatile: the pair may not be elided
    delete[] probe;
  }
  REQUIRE(g_allocations.load() == before_probe + 1);
  {
    Eigen::VectorXd v = Eigen::VectorXd::Ones(volatile_size());
    REQUIRE(v.sum() == doctest::Approx(8.0));
  }
  REQUIRE(g_allocations.load() >= before_probe + 2);

  fc::SwitcherParams<double> sp;
  sp.t_switch = 50.0;
  fc::Cascade3<double> c3;
  fc::Cascade2<float> c2f;
  fc::Twisting<double> tw;
  fc::SuperTwisting<double> st;
  fc::Pid<double> pid;
  fc::Switcher<fc::NullController<double, 3>, fc::Cascade3<double>> sw({}, c3, sp);
  // the implicit discretisations and the firmware measurement chain (issue 19)
  fc::TwistingParams<double> twp;
  twp.implicit = true;
  fc::Twisting<double> twi(twp);
  fc::SuperTwistingParams<double> stp;
  stp.implicit = true;
  fc::SuperTwisting<double> sti(stp);
  fc::CascadeParams<double, 3> cip;
  cip.implicit = true;
  cip.p = fc::Vec<double, 3>::Constant(3.0);
  fc::Cascade3<double> c3i(cip);
  fc::MeasurementParams<double, 3> mp;
  mp.sensed[0] = mp.sensed[2] = true;
  mp.sensor[0].quantize = true;
  mp.sensor[0].counts_per_unit = 651.9;
  mp.sensor[2].noise_sd = 0.01;
  mp.sensor[2].delay = 2;
  mp.differentiate = true;
  mp.differentiator.order = 1;
  mp.differentiator.filter = 1;
  mp.differentiator.L = 50.0;
  fc::MeasurementChain<double, 3> meas(mp);
  const fc::Vec<double, 3> y0(0.1, 0.0, 0.0);
  double sink = 0.0;

  const long start = g_allocations.load();
  c3.reset(y0, 0.0);
  c2f.reset({0.1f, 0.0f}, 0.0f);
  tw.reset(y0.head<2>(), 0.0);
  st.reset(y0.head<2>(), 0.0);
  pid.reset(y0.head<2>(), 0.0);
  sw.reset(y0, 0.0);
  twi.reset(y0.head<2>(), 0.0);
  sti.reset(y0.head<2>(), 0.0);
  c3i.reset(meas.reset(y0), 0.0);
  for (int k = 0; k < 100000; ++k) {
    const double t = 1e-3 * k;
    const fc::Vec<double, 3> y(0.1 * std::cos(t), -0.1 * std::sin(t), 0.05 * std::sin(2.0 * t));
    const double r = 0.3 * std::sin(0.5 * t), dr = 0.15 * std::cos(0.5 * t);
    sink += c3.step(y, r, dr, 1e-3);
    sink += static_cast<double>(c2f.step(y.head<2>().cast<float>(), static_cast<float>(r), static_cast<float>(dr), 1e-3f));
    sink += tw.step(y.head<2>(), r, dr, 1e-3) + st.step(y.head<2>(), r, dr, 1e-3);
    sink += pid.step(y.head<2>(), r, dr, 1e-3) + sw.step(y, r, dr, 1e-3);
    sink += twi.step(y.head<2>(), r, dr, 1e-3) + sti.step(y.head<2>(), r, dr, 1e-3);
    sink += c3i.step(meas.sample(y, 1e-3), r, dr, 1e-3);
  }
  const long used = g_allocations.load() - start;
  CHECK(sw.switched());
  CHECK(std::isfinite(sink));
  CHECK(used == 0);
}

namespace {
// deriv, jacobian, the friction model's advance/partials/force, and the element-mode switches of a
// plant with friction model Fr, along a sliding-and-reversing trajectory.
template <typename Plant>
double step_plant(const Plant& p, int n) {
  using Fr = typename Plant::friction_type;
  typename Plant::State x = p.initial_state(), dx;
  fc::Mat<double, Plant::nx> J;
  typename Fr::State z = Fr::State::Zero();
  double g[fc::Gms<double, 8>::n_roots > Fr::nz ? fc::Gms<double, 8>::n_roots : Fr::nz] = {};
  double sink = 0.0;
  for (int k = 0; k < n; ++k) {
    const double t = 1e-3 * k, v = 3e-3 * std::sin(t);
    x(1) = v;
    p.deriv(x, 2.0 * std::sin(t), 0.1, dx);
    p.jacobian(x, 2.0 * std::sin(t), 0.1, J);
    x += 1e-6 * dx;
    fc::settle_friction_modes(p, x);
    fc::friction_mode_roots(p, x, g);
    z = p.friction().advance(z, v, 1e-3);
    const auto P = p.friction().partials(z, v);
    sink += J(1, 1) + P.dF_dv + p.friction().force(z, v) + p.friction_force(x, 0.0, 0.0) + g[0];
  }
  return sink;
}
}  // namespace

TEST_CASE("friction: elasto-plastic, Maxwell-slip and GMS steps on the plants allocate nothing" *
          doctest::skip(!FC_ALLOC_COUNTING)) {
  const fc::CoulombMass<double, fc::ElastoPlastic<double>> m1;
  const fc::CoulombMass<double, fc::MaxwellSlipN<double>> m2;
  const fc::InductionMotor<double, fc::GmsN<double>> m3;
  const fc::CoulombMass<float, fc::Gms<float, 3>> m4;
  const long start = g_allocations.load();
  double sink = step_plant(m1, 20000) + step_plant(m2, 20000) + step_plant(m3, 20000);
  {
    using P = fc::CoulombMass<float, fc::Gms<float, 3>>;
    P::State x = m4.initial_state(), dx;
    for (int k = 0; k < 20000; ++k) {
      x(1) = 3e-3f * std::sin(1e-3f * static_cast<float>(k));
      m4.deriv(x, 1.0f, 0.0f, dx);
      x += 1e-6f * dx;
      fc::settle_friction_modes(m4, x);
    }
    sink += static_cast<double>(x.sum());
  }
  const long used = g_allocations.load() - start;
  CHECK(std::isfinite(sink));
  CHECK(used == 0);
}

namespace {
// The motor's stiff plant with its input held, as between two samples: RODAS's system.
struct HeldMotor {
  using Plant = fc::InductionMotor<double, fc::LuGre<double>>;
  Plant p;
  void operator()(double, const Plant::State& x, Plant::State& dx) const noexcept { p.deriv(x, 6.0, 0.8, dx); }
  void jacobian(double, const Plant::State& x, Eigen::Matrix<double, 4, 4>& J) const noexcept {
    p.jacobian(x, 6.0, 0.8, J);
  }
};
}  // namespace

TEST_CASE("integrate: RODAS steps and restarts allocate nothing, fixed-size and fixed-capacity" *
          doctest::skip(!FC_ALLOC_COUNTING)) {
  using X = HeldMotor::Plant::State;
  const HeldMotor sys = HeldMotor();
  X atol = X::Constant(1e-9);
  atol(3) = 1e-14;
  fc::Rodas4Options<double> o;
  fc::Rodas4<HeldMotor, X> ros(sys, 0.0, sys.p.initial_state(), atol, o);
  // the same plant in a runtime-sized state of fixed capacity (the loop runner's kind)
  using VC = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 8, 1>;
  using MC = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 8, 8>;
  struct HeldDyn {
    const HeldMotor* m;
    void operator()(double t, const VC& x, VC& dx) const noexcept {
      X xs = x, d;
      (*m)(t, xs, d);
      dx = d;
    }
    void jacobian(double t, const VC& x, MC& J) const noexcept {
      Eigen::Matrix<double, 4, 4> j4;
      m->jacobian(t, X(x), j4);
      J = j4;
    }
  };
  const VC x0 = sys.p.initial_state(), a0 = atol;
  fc::Rodas4<HeldDyn, VC> rd(HeldDyn{&sys}, 0.0, x0, a0, o);
  const long start = g_allocations.load();
  double sink = 0.0;
  for (int k = 1; k <= 200; ++k) {  // 0.2 s in samples of 1 ms, a restart at each
    const double tk = 1e-3 * k;
    X x = X::Zero();
    VC xd(4);
    REQUIRE(ros.advance(tk, tk, x) == fc::Dop853Status::ok);
    REQUIRE(rd.advance(tk, tk, xd) == fc::Dop853Status::ok);
    ros.reinit(tk, x);
    rd.reinit(tk, xd);
    sink += x(1) + xd(1);
  }
  const long used = g_allocations.load() - start;
  CHECK(std::isfinite(sink));
  CHECK(used == 0);
}

namespace {
// 20 states: a chain of stiff decays x_i' = -lambda_i x_i + x_(i-1), lambda_i from 10 to 1e5. Beyond
// 16 unknowns Eigen's LU is blocked and its products take their workspace from the stack.
constexpr int kChain = 20;
using VChain = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 24, 1>;
using MChain = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 24, 24>;
struct Chain {
  static double lambda(int i) { return std::pow(10.0, 1.0 + 4.0 * i / (kChain - 1)); }
  void operator()(double, const VChain& x, VChain& dx) const noexcept {
    for (int i = 0; i < kChain; ++i) dx(i) = -lambda(i) * x(i) + (i > 0 ? x(i - 1) : 1.0);
  }
  void jacobian(double, const VChain&, MChain& J) const noexcept {
    J.setZero(kChain, kChain);
    for (int i = 0; i < kChain; ++i) {
      J(i, i) = -lambda(i);
      if (i > 0) J(i, i - 1) = 1.0;
    }
  }
};
}  // namespace

TEST_CASE("integrate: RODAS on 20 states of fixed capacity (Eigen's blocked LU) allocates nothing" *
          doctest::skip(!FC_ALLOC_COUNTING)) {
  // the chain's steady state, x_i = x_(i-1) / lambda_i with x_(-1) = 1 (from 0.1 down to 1e-60),
  // is reached by t = 5 (e^-50); atol at 1e-6 of it holds every state to its own scale
  VChain xs(kChain), atol(kChain);
  for (int i = 0; i < kChain; ++i) {
    xs(i) = (i == 0 ? 1.0 : xs(i - 1)) / Chain::lambda(i);
    atol(i) = 1e-6 * xs(i);
  }
  const VChain x0 = VChain::Zero(kChain);
  fc::Rodas4Options<double> o;
  fc::Rodas4<Chain, VChain> ros(Chain{}, 0.0, x0, atol, o);
  const long start = g_allocations.load();
  VChain x(kChain);
  for (int k = 1; k <= 50; ++k) {
    REQUIRE(ros.advance(0.1 * k, 5.0, x) == fc::Dop853Status::ok);
    if (k % 10 == 0) ros.reinit(ros.t(), ros.state());
  }
  const long used = g_allocations.load() - start;
  CHECK(used == 0);
  CHECK(ros.stats().decompositions > 20);
  for (int i = 0; i < kChain; ++i) CHECK(std::abs(x(i) - xs(i)) <= 1e-4 * xs(i));
}
