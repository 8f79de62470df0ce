// One-line messages for DOP853, DOPRI5 and RODAS failures, shared by the loop runner (sim/simulate.hpp) and the
// plant integrator of the Python module (fc.integrate). Not part of the embedded core: it builds
// strings, for the layers that report a failure to a user.
#pragma once

#include <string>

#include "frictionctl/integrate/dop853.hpp"
#include "frictionctl/integrate/dopri5.hpp"
#include "frictionctl/integrate/rodas4.hpp"
#include "frictionctl/io/params_io.hpp"

namespace frictionctl {

/// A DOP853, DOPRI5 or RODAS failure as one line: when, what, and what to do. `t_next` is the output the
/// solver was heading for, `max_steps` its work budget per output interval, and `use_cvode` how the
/// caller's interface names CVODE ("integrator = cvode", "method='cvode'"), or empty where the caller
/// takes that way itself (integrator = auto's attempt): then the message gives no such advice. RODAS, a
/// stiff solver (no stiffness test), is not told to try CVODE for stiffness.
template <typename Solver>
std::string dop853_failure(Dop853Status st, const Solver& ode, double t_next, long max_steps,
                           const std::string& use_cvode) {
  const std::string name = Solver::name;
  const bool explicit_method = Solver::stiffness_limit > 0.0;
  const std::string at = name + ": " + std::string(to_string(st)) + " at t = " + io::format_number(ode.t());
  const bool advise = !use_cvode.empty();
  switch (st) {
    case Dop853Status::too_much_work:
      return at + ": " + std::to_string(max_steps) + " steps (max_steps) did not reach the next output at t = " +
             io::format_number(t_next) + " (next step " + io::format_number(ode.next_step()) + "); raise max_steps" +
             (explicit_method && advise ? ", or use " + use_cvode + " if the system is stiff" : std::string());
    case Dop853Status::stiff:
      return name + ": the system became stiff at t = " + io::format_number(ode.stiff_time()) + " (|h lambda| = " +
             io::format_number(ode.stiffness_estimate()) + " > " + io::format_number(Solver::stiffness_limit) +
             " on 15 tested steps: an explicit method would need tiny steps)" + (advise ? "; use " + use_cvode : "");
    case Dop853Status::non_finite:
      if (!explicit_method)
        return at + ": the right-hand side, its Jacobian or its time derivative was not finite (at the step's " +
               "start, or in its stages while the step shrank to " + io::format_number(ode.next_step()) + ")";
      return at + ": the right-hand side stayed non-finite while the step shrank to " +
             io::format_number(ode.next_step());
    default:
      if (!explicit_method)
        return at + ": the step shrank below the resolution of t, or I - h gamma J stayed singular through five " +
               "halvings of the step (a discontinuity or a singularity there?)" + (advise ? "; use " + use_cvode : "");
      return at + ": the step shrank below the resolution of t (a discontinuity or a singularity there?); use " +
             (advise ? use_cvode + ", or " : std::string()) + "rk4 with a fixed step";
  }
}

}  // namespace frictionctl
