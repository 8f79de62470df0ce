// The coulomb mass of eq. (18) with every friction model of the library, compiled for loops.
#include "frictionctl/friction.hpp"
#include "frictionctl/plants/coulomb_mass.hpp"
#include "loop_run.hpp"

namespace frictionctl::loop_detail {

const std::vector<ModelRunner>& coulomb_mass_runners() {
  static const std::vector<ModelRunner> r{
      {Coulomb<double>::name, runner_of<CoulombMass<double, Coulomb<double>>>()},
      {Dahl<double>::name, runner_of<CoulombMass<double, Dahl<double>>>()},
      {Stribeck<double>::name, runner_of<CoulombMass<double, Stribeck<double>>>()},
      {LuGre<double>::name, runner_of<CoulombMass<double, LuGre<double>>>()},
      {StickSlip<double>::name, runner_of<CoulombMass<double, StickSlip<double>>>()},
  };
  return r;
}

}  // namespace frictionctl::loop_detail
