// The coulomb mass of eq. (18) with every friction model of the library, compiled for loops.
#include "frictionctl/friction.hpp"
#include "frictionctl/plants/coulomb_mass.hpp"
#include "frictionctl/sim/loop_run.hpp"

namespace frictionctl::loop_detail {

const std::vector<ModelRunner>& coulomb_mass_runners() {
  static const std::vector<ModelRunner> r = library_model_runners<CoulombMass>();
  return r;
}

}  // namespace frictionctl::loop_detail
