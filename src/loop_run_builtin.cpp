// The plants whose friction is part of their own equations: the pendulum (eq. 20) and the
// levitated magnet (eq. 25-26), compiled for loops.
#include "frictionctl/plants/maglev.hpp"
#include "frictionctl/plants/pendulum.hpp"
#include "frictionctl/sim/loop_run.hpp"

namespace frictionctl::loop_detail {

Runner pendulum_runner() { return runner_of<Pendulum<double>>(); }
Runner maglev_runner() { return runner_of<Maglev<double>>(); }

}  // namespace frictionctl::loop_detail
