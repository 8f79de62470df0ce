// No heap allocation in the sampled step path: global operator new is replaced in this test binary
// by a counting one (the count is only read inside the guarded region below).
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include <doctest/doctest.h>

#include "frictionctl/control.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace fc = frictionctl;

TEST_CASE("control: 10^5 sampled steps of every controller allocate nothing") {
  // the counter works: a vector allocation is seen
  const long before_probe = g_allocations.load();
  {
    double* volatile probe = new double[8];  // volatile: the pair may not be elided
    delete[] probe;
  }
  REQUIRE(g_allocations.load() == before_probe + 1);

  fc::SwitcherParams<double> sp;
  sp.t_switch = 50.0;
  fc::Cascade3<double> c3;
  fc::Cascade2<float> c2f;
  fc::Twisting<double> tw;
  fc::SuperTwisting<double> st;
  fc::Pid<double> pid;
  fc::Switcher<fc::NullController<double, 3>, fc::Cascade3<double>> sw({}, c3, sp);
  const fc::Vec<double, 3> y0(0.1, 0.0, 0.0);
  double sink = 0.0;

  const long start = g_allocations.load();
  c3.reset(y0, 0.0);
  c2f.reset({0.1f, 0.0f}, 0.0f);
  tw.reset(y0.head<2>(), 0.0);
  st.reset(y0.head<2>(), 0.0);
  pid.reset(y0.head<2>(), 0.0);
  sw.reset(y0, 0.0);
  for (int k = 0; k < 100000; ++k) {
    const double t = 1e-3 * k;
    const fc::Vec<double, 3> y(0.1 * std::cos(t), -0.1 * std::sin(t), 0.05 * std::sin(2.0 * t));
    const double r = 0.3 * std::sin(0.5 * t), dr = 0.15 * std::cos(0.5 * t);
    sink += c3.step(y, r, dr, 1e-3);
    sink += static_cast<double>(c2f.step(y.head<2>().cast<float>(), static_cast<float>(r), static_cast<float>(dr), 1e-3f));
    sink += tw.step(y.head<2>(), r, dr, 1e-3) + st.step(y.head<2>(), r, dr, 1e-3);
    sink += pid.step(y.head<2>(), r, dr, 1e-3) + sw.step(y, r, dr, 1e-3);
  }
  const long used = g_allocations.load() - start;
  CHECK(sw.switched());
  CHECK(std::isfinite(sink));
  CHECK(used == 0);
}
