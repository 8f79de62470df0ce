#include <cmath>

#include <doctest/doctest.h>

#include "frictionctl/control/cascade.hpp"
#include "frictionctl/control/null_controller.hpp"
#include "frictionctl/control/switcher.hpp"
#include "frictionctl/integrate/rk4.hpp"

namespace fc = frictionctl;

TEST_CASE("control: the incoming cascade's observer tracks the plant before the hand-over") {
  // y' = eta(t) + g u with eta = sin(0.5 t), driven by the null controller (u = 0) until t = 20.
  using B = fc::Cascade<double, 1>;
  using Sw = fc::Switcher<fc::NullController<double, 1>, B>;
  fc::CascadeParams<double, 1> p;
  p.delta1 << 2.0;
  p.delta2 << 1.0;
  p.lambda << 5.0;
  p.g << 1.0;
  fc::SwitcherParams<double> sp;
  sp.t_switch = 20.0;
  const Sw sw(fc::NullController<double, 1>{}, B(p), sp);
  using X = fc::Vec<double, 1 + Sw::nc>;  // [y; controller states]
  auto f = [&sw](double t, const X& x, X& dx) {
    Sw::CState xc = x.tail<Sw::nc>(), dxc;
    const Sw::Measurement y = x.head<1>();
    const auto out = sw.evaluate(t, xc, y, 0.0, 0.0, dxc);
    dx(0) = std::sin(0.5 * t) + out.u;
    dx.tail<Sw::nc>() = dxc;
  };
  X x;
  x(0) = 0.3;
  x.tail<Sw::nc>() = sw.initial_state(x.head<1>(), 0.0);
  fc::rk4_integrate(f, 0.0, 10.0, x, 10000);
  const double w = x(1 + Sw::nc - 1);  // B's observer state (last controller state)
  const double eta_hat = p.lambda(0) * (w + x(0));
  // First-order lag 1/lambda: amplitude error about w/lambda = 0.1 of the unit-amplitude eta.
  CHECK(std::abs(eta_hat - std::sin(5.0)) < 0.12);
  CHECK(x(1 + Sw::nc - 2) == 0.0);  // B's integral does not run while A is in control
}
