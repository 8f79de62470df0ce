// The induction motor of eq. (21) with every friction model of the library, compiled for loops.
#include "frictionctl/friction.hpp"
#include "frictionctl/plants/induction_motor.hpp"
#include "frictionctl/sim/loop_run.hpp"

namespace frictionctl::loop_detail {

const std::vector<ModelRunner>& induction_motor_runners() {
  static const std::vector<ModelRunner> r = library_model_runners<InductionMotor>();
  return r;
}

}  // namespace frictionctl::loop_detail
