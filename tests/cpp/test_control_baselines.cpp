// Twisting, super-twisting and PID on the mass with unknown Coulomb friction, and the chapter's
// claim that IHOSMC is smoother than twisting.
#include <cmath>

#include <doctest/doctest.h>

#include "frictionctl/control/cascade.hpp"
#include "frictionctl/control/null_controller.hpp"
#include "frictionctl/control/pid.hpp"
#include "frictionctl/control/super_twisting.hpp"
#include "frictionctl/control/twisting.hpp"
#include "test_control_plants.hpp"

namespace fc = frictionctl;
using namespace ctltest;

namespace {
const fc::Vec<double, 2> x0(0.2, 0.0);
fc::Twisting<double> twisting() {
  fc::TwistingParams<double> p;
  p.r1 = 4.0;  // r1 - r2 must exceed the friction level 0.5 plus the reference's acceleration
  p.r2 = 2.0;
  return fc::Twisting<double>(p);
}
}  // namespace

TEST_CASE("control: twisting tracks the sine exactly in continuous time, at the price of chattering") {
  const Run tw = run_continuous(twisting(), CoulombMass{}, x0, Reference{}, 40.0, 1e-4, 20.0);
  const Run ih = run_continuous(fc::Cascade2<double>(), CoulombMass{}, x0, Reference{}, 40.0, 1e-4, 20.0);
  CHECK(tw.max_err < 1e-4);
  // IHOSMC smoother than twisting (section 4.2): total variation of u per second, orders apart
  CHECK(ih.variation * 100.0 < tw.variation);
}

TEST_CASE("control: twisting's gain condition matters: r1 - r2 below the disturbance bound loses tracking") {
  CoulombMass plant;
  plant.d_amp = 1.0;  // |disturbance + friction + reference acceleration| <= 1.575
  const Run strong = run_continuous(twisting(), plant, x0, Reference{}, 40.0, 1e-4, 20.0);
  fc::TwistingParams<double> p;
  p.r1 = 0.5;
  p.r2 = 0.3;
  const Run weak = run_continuous(fc::Twisting<double>(p), plant, x0, Reference{}, 40.0, 1e-4, 20.0);
  CHECK(strong.max_err < 1e-4);
  CHECK(weak.max_err > 0.1);
}

TEST_CASE("control: super-twisting and PID track the sine on the Coulomb mass within stated bounds") {
  const Run st = run_continuous(fc::SuperTwisting<double>(), CoulombMass{}, x0, Reference{}, 40.0, 1e-4, 20.0);
  const Run pid = run_continuous(fc::Pid<double>(), CoulombMass{}, x0, Reference{}, 40.0, 1e-4, 20.0);
  CHECK(st.max_err < 0.01);
  CHECK(pid.max_err < 0.05);
  // the linear PID cannot cancel the friction step at velocity reversals as the SMC laws do
  CHECK(pid.max_err > st.max_err);
}

TEST_CASE("control: PID and super-twisting integrators do not wind up while saturated") {
  for (bool aw : {true, false}) {
    fc::PidParams<double> pp;
    pp.u_min = -1.0;
    pp.u_max = 1.0;
    pp.anti_windup = aw;
    fc::SuperTwistingParams<double> sp;
    sp.u_min = -1.0;
    sp.u_max = 1.0;
    sp.anti_windup = aw;
    const fc::Vec<double, 2> far(3.0, 0.0);
    // window [10, 15]: the wound-up integrators are still unwinding there
    const Run pid = run_continuous(fc::Pid<double>(pp), CoulombMass{}, far, Reference{}, 15.0, 1e-4, 10.0);
    const Run st = run_continuous(fc::SuperTwisting<double>(sp), CoulombMass{}, far, Reference{}, 15.0, 1e-4, 10.0);
    CAPTURE(aw);
    if (aw) {
      CHECK(pid.max_err < 0.05);
      CHECK(st.max_err < 0.005);
    } else {
      CHECK(pid.max_err > 0.5);
      CHECK(st.max_err > 0.005);
    }
  }
}

TEST_CASE("control: the null controller outputs zero and has no state") {
  const fc::NullController<double, 2> n;
  fc::NullController<double, 2>::CState xc, dxc;
  CHECK(n.evaluate(1.0, xc, {1.0, 2.0}, 3.0, 4.0, dxc).u == 0.0);
  CHECK(fc::NullController<double, 2>::nc == 0);
}
