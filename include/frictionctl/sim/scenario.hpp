// The chapter's numerical examples as named, parameterised runs (the CLI's and fc.run's unit of
// work). Not embedded: uses std::string, JSON and exceptions.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "frictionctl/io/trace.hpp"

namespace frictionctl {

/// How to integrate a scenario. Zero/empty members mean "the scenario's default".
struct RunOptions {
  double t_end = 0.0;        ///< end time [s]
  std::string integrator;    ///< "cvode" or "rk4"
  double rtol = 0.0;         ///< CVODE relative tolerance
  double atol = 0.0;         ///< CVODE absolute tolerance (all components)
  double dt = 0.0;           ///< RK4 step [s]
  double dt_out = 0.0;       ///< output grid spacing of the trace [s]
  double sample_time = -1.0; ///< controller sample time Ts [s]; 0 = continuous controller; < 0 default
  double max_step = -1.0;    ///< CVODE max step [s]; 0 = unlimited; < 0 default
  long max_steps = 0;        ///< CVODE internal steps allowed per output interval
  std::string kernels;       ///< CVODE linear algebra: "eigen" or "sundials" (see CvodeKernels)
  std::string stick_slip;    ///< stiction: "band" (Karnopp band) or "events" (exact, CVODE, continuous)
};

struct RunResult {
  io::Trace trace;
  nlohmann::json options;   ///< the RunOptions actually used
  nlohmann::json solver;    ///< integrator name and statistics
  nlohmann::json metrics;   ///< {"window": [t0, t1], "iae": ..., ...}
  double wall_seconds = 0.0;
};

/// Raised when the integrator fails; says when and why. Maps to exit code 1 in the CLI.
class SolverFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Scenario {
 public:
  virtual ~Scenario() = default;
  virtual std::string name() const = 0;
  virtual std::string summary() const = 0;
  /// The parameter tree: {"section": {"key": value}} with the current values.
  virtual nlohmann::json params() const = 0;
  /// Every parameter with value, unit, doc and allowed range, plus the run defaults.
  virtual nlohmann::json describe() const = 0;
  /// Overrides one parameter from text ("controller.delta1", "25,10").
  virtual void set(const std::string& dotted, const std::string& text) = 0;
  /// Overrides from a (nested or dotted) JSON object.
  virtual void update(const nlohmann::json& obj) = 0;
  /// Throws std::invalid_argument naming the first bad parameter.
  virtual void validate() const = 0;
  virtual RunOptions defaults() const = 0;
  /// Runs with `opt` (unset members take defaults()); throws SolverFailure or std::invalid_argument.
  virtual RunResult run(const RunOptions& opt) const = 0;
  /// Wall time of one closed-loop right-hand-side evaluation [s], averaged over n calls that
  /// replay, in order, the RHS calls of a run with `opt` (unset members: the defaults; always with
  /// the continuous controller; up to 128 Ki calls in blocks spread over the run): the unit by
  /// which benchmarks measure integrator overhead.
  virtual double rhs_seconds(long n, const RunOptions& opt) const = 0;
};

/// Names of the built-in scenarios, in the chapter's order.
std::vector<std::string> scenario_names();
/// A fresh scenario with default parameters; throws std::invalid_argument listing the known names.
std::unique_ptr<Scenario> make_scenario(const std::string& name);

/// Fills unset members of `opt` from `defaults`, then checks every value;
/// throws std::invalid_argument naming the option and its allowed range.
RunOptions resolve_options(const RunOptions& opt, const RunOptions& defaults);
nlohmann::json options_to_json(const RunOptions& opt);
/// Reads the run settings that a config file may carry at top level (t_end, integrator, ...).
RunOptions options_from_json(const nlohmann::json& obj);

/// The JSON sidecar written beside a trace: scenario, parameters, options, solver, metrics, version.
nlohmann::json sidecar(const Scenario& s, const RunResult& r);

}  // namespace frictionctl
