// The induction motor of eq. (21) with every friction model of the library, compiled for loops.
#include "frictionctl/friction.hpp"
#include "frictionctl/plants/induction_motor.hpp"
#include "loop_run.hpp"

namespace frictionctl::loop_detail {

const std::vector<ModelRunner>& induction_motor_runners() {
  static const std::vector<ModelRunner> r{
      {Coulomb<double>::name, runner_of<InductionMotor<double, Coulomb<double>>>()},
      {Dahl<double>::name, runner_of<InductionMotor<double, Dahl<double>>>()},
      {Stribeck<double>::name, runner_of<InductionMotor<double, Stribeck<double>>>()},
      {LuGre<double>::name, runner_of<InductionMotor<double, LuGre<double>>>()},
      {StickSlip<double>::name, runner_of<InductionMotor<double, StickSlip<double>>>()},
  };
  return r;
}

}  // namespace frictionctl::loop_detail
