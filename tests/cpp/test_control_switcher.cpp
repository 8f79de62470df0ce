// Hand-over between controllers at a set time, continuous and sampled forms.
#include <cmath>

#include <doctest/doctest.h>

#include "frictionctl/control/cascade.hpp"
#include "frictionctl/control/null_controller.hpp"
#include "frictionctl/control/pid.hpp"
#include "frictionctl/control/switcher.hpp"
#include "frictionctl/control/twisting.hpp"
#include "test_control_plants.hpp"

namespace fc = frictionctl;
using namespace ctltest;

namespace {

// Integrates the closed loop with the switcher in the continuous form, stopping exactly at the
// switch time as the simulator does; returns u just before and just after on_switch().
template <typename Sw>
std::pair<double, double> around_switch(const Sw& sw, double* err_after = nullptr) {
  constexpr int nc = Sw::nc;
  using Z = fc::Vec<double, 2 + nc>;
  const CoulombMass plant;
  const Reference ref;
  Z z;
  z.template head<2>() << 0.2, 0.0;
  z.template tail<nc>() = sw.initial_state(z.template head<2>(), ref.r(0));
  auto output = [&](double t, const Z& zz) {
    typename Sw::CState xc = zz.template tail<nc>(), dxc;
    return sw.evaluate(t, xc, zz.template head<2>(), ref.r(t), ref.dr(t), dxc);
  };
  auto f = [&](double t, const Z& zz, Z& dz) {
    typename Sw::CState xc = zz.template tail<nc>(), dxc;
    const double u = sw.evaluate(t, xc, zz.template head<2>(), ref.r(t), ref.dr(t), dxc).u;
    fc::Vec<double, 2> dx;
    plant.rhs(t, zz.template head<2>(), u, dx);
    dz.template head<2>() = dx;
    dz.template tail<nc>() = dxc;
  };
  const double ts = sw.switch_time();
  const int n = 20000;
  fc::rk4_integrate(f, 0.0, ts, z, n);
  // left limit: evaluate with A just before ts on the same state
  const double u_before = output(std::nextafter(ts, 0.0), z).u;
  typename Sw::CState xc = z.template tail<nc>();
  sw.on_switch(ts, xc, z.template head<2>(), ref.r(ts), ref.dr(ts));
  z.template tail<nc>() = xc;
  const auto after = output(ts, z);
  CHECK(after.second);
  if (err_after) {
    fc::rk4_integrate(f, ts, ts + 30.0, z, 300000);
    *err_after = std::abs(z(0) - ref.r(ts + 30.0));
  }
  return {u_before, after.u};
}

fc::Twisting<double> twisting() {
  fc::TwistingParams<double> p;
  p.r1 = 4.0;
  p.r2 = 2.0;
  return fc::Twisting<double>(p);
}

}  // namespace

TEST_CASE("control: switcher twisting -> IHOSMC hands over without a bump and keeps tracking") {
  fc::SwitcherParams<double> sp;
  sp.t_switch = 15.0;  // the chapter's pendulum hand-over time
  using Sw = fc::Switcher<fc::Twisting<double>, fc::Cascade2<double>>;
  const Sw sw(twisting(), fc::Cascade2<double>(), sp);
  static_assert(Sw::bumpless_capable());
  double err = 0.0;
  const auto [before, after] = around_switch(sw, &err);
  CHECK(std::abs(before) > 1.0);  // twisting outputs +-r1 +- r2
  CHECK(after == doctest::Approx(before).epsilon(1e-12));
  CHECK(err < 0.01);  // IHOSMC keeps tracking after the hand-over
  sp.bumpless = false;
  const auto [b2, a2] = around_switch(Sw(twisting(), fc::Cascade2<double>(), sp));
  CHECK(std::abs(a2 - b2) > 0.5);  // without it the input jumps
}

TEST_CASE("control: switcher null -> cascade turns control on at t = 50 and then tracks") {
  fc::SwitcherParams<double> sp;
  sp.t_switch = 50.0;
  using Sw = fc::Switcher<fc::NullController<double, 2>, fc::Cascade2<double>>;
  for (bool bumpless : {true, false}) {
    sp.bumpless = bumpless;
    const Sw sw({}, fc::Cascade2<double>(), sp);
    double err = 0.0;
    const auto [before, after] = around_switch(sw, &err);
    CAPTURE(bumpless);
    CHECK(before == 0.0);
    if (bumpless) CHECK(after == doctest::Approx(0.0).epsilon(1e-12).scale(1.0));
    CHECK(err < 0.01);
  }
}

TEST_CASE("control: switcher PID -> IHOSMC in the sampled form: switch at the right sample, u continuous") {
  fc::SwitcherParams<double> sp;
  sp.t_switch = 5.0;
  using Sw = fc::Switcher<fc::Pid<double>, fc::Cascade2<double>>;
  Sw sw(fc::Pid<double>(), fc::Cascade2<double>(), sp);
  const double dt = 1e-3;
  double u_prev = 0.0, jump = 0.0, max_step_elsewhere = 0.0, t_seen = -1.0;
  bool was = false;
  run_sampled(sw, CoulombMass{}, fc::Vec<double, 2>(0.2, 0.0), Reference{}, 10.0, dt, 4, 0.0,
              [&](double t, const auto&, double u) {
                if (sw.switched() && !was) {
                  t_seen = t;
                  jump = std::abs(u - u_prev);
                } else if (t > 1.0) {
                  max_step_elsewhere = std::fmax(max_step_elsewhere, std::abs(u - u_prev));
                }
                was = sw.switched();
                u_prev = u;
              });
  CHECK(t_seen == doctest::Approx(5.0).epsilon(1e-9));
  CHECK(sw.last_switch_bumpless());
  CHECK(jump <= 2.0 * max_step_elsewhere + 1e-9);  // no larger than an ordinary sample-to-sample change
}
