// The chapter's numerical examples as named, parameterised runs (the CLI's and fc.run's unit of
// work). Not embedded: uses std::string, JSON and exceptions.
#pragma once

#include <atomic>
#include <memory>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "frictionctl/io/trace.hpp"

namespace frictionctl {

/// Run options as a user asks for them: every member unset means "the loop's default". A set
/// member is used as given or refused with a message; it is never replaced silently.
struct RunOptions {
  std::optional<double> t_end;        ///< end time [s]
  std::optional<std::string> integrator;  ///< "auto", "cvode", "dop853", "dopri5", "rodas4" or "rk4"
  std::optional<double> rtol;         ///< relative tolerance of the adaptive integrators
  std::optional<double> atol;         ///< absolute tolerance of the adaptive integrators (all components)
  /// Absolute tolerances of named plant states (the adaptive integrators), used as given in place of atol
  /// (and of the friction states' scaling of it); the other states keep theirs.
  std::optional<std::map<std::string, double>> atol_states;
  std::optional<double> dt;           ///< RK4 step [s] (at most; steps end at output and event times)
  std::optional<double> dt_out;       ///< output grid spacing of the trace [s]
  std::optional<double> sample_time;  ///< controller sample time Ts [s]; 0 = continuous controller
  std::optional<double> max_step;     ///< the adaptive integrators' largest step [s], > 0; inf (JSON null): unlimited
  std::optional<long> max_steps;      ///< internal steps allowed per output interval (adaptive integrators)
  std::optional<std::string> kernels;     ///< CVODE linear algebra: "eigen" or "sundials" (see CvodeKernels)
  std::optional<std::string> stick_slip;  ///< stiction: "band" (Karnopp band), "events" (exact) or "band-events" (the band by events); events need an adaptive integrator, continuous
  /// actuator limits: "switch" (by the sign of u_unsat - limit) or "events" (located crossings and
  /// Filippov sliding along a limit; an adaptive integrator, continuous)
  std::optional<std::string> saturation;
  std::optional<double> window_t0;    ///< metrics window start [s]
  std::optional<double> window_t1;    ///< metrics window end [s] (default: t_end)

  /// Members set in `over` replace those here.
  RunOptions& merge(const RunOptions& over);
};

/// Every run option decided: what a run uses and records in its sidecar.
struct RunSettings {
  double t_end = 0.0;
  std::string integrator;
  double rtol = 0.0, atol = 0.0, dt = 0.0, dt_out = 0.0, sample_time = 0.0;
  double max_step = std::numeric_limits<double>::infinity();  ///< > 0; inf: unlimited
  long max_steps = 0;
  std::map<std::string, double> atol_states;  ///< named plant states' absolute tolerances (none: empty)
  std::string kernels, stick_slip, saturation;
  double window_t0 = 0.0, window_t1 = 0.0;
  std::string window_note;  ///< set when the loop's default window did not fit t_end and was widened
  std::string saturation_note;  ///< set when the loop's default saturation = events did not fit the run
};

struct RunResult {
  io::Trace trace;
  nlohmann::json options;   ///< the RunSettings actually used
  nlohmann::json solver;    ///< integrator name and statistics
  nlohmann::json metrics;   ///< {"window": [t0, t1], "iae": ..., ...}
  double wall_seconds = 0.0;
};

/// Watches and stops a run from another thread: the simulated time reached (updated at every
/// output row) and a request to stop, seen at the next output row. `keep_trace`, set before the
/// run starts, says whether the run records its trace; a run without one (a sweep's) computes
/// only the output rows its metrics window holds, the same metrics bit for bit.
struct RunControl {
  std::atomic<double> t{0.0};
  std::atomic<bool> cancel{false};
  bool keep_trace = true;
};

/// Raised by a run stopped through RunControl::cancel.
class RunInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Raised when the integrator fails; says when and why. Maps to exit code 1 in the CLI.
class SolverFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Raised when a one-step method (DOP853, DOPRI5, RODAS) fails in a loop run: a SolverFailure
/// that also carries the work done until then (integrator = auto records it for DOPRI5's attempt).
class OneStepFailure : public SolverFailure {
 public:
  OneStepFailure(const std::string& what, long steps_done, long rhs_done)
      : SolverFailure(what), steps(steps_done), rhs_evals(rhs_done) {}
  long steps;      ///< attempted steps until the failure
  long rhs_evals;  ///< right-hand sides until the failure
};

/// Raised when DOP853's or DOPRI5's stiffness test fires (Hairer's: |h lambda| above the method's
/// stability limit on 15 tested steps). A SolverFailure to anyone who asked for that method;
/// integrator = auto catches it and runs the loop again under a stiff method.
class StiffnessDetected : public OneStepFailure {
 public:
  StiffnessDetected(const std::string& what, long steps_done, long rhs_done, double t_stiff, double h_lambda)
      : OneStepFailure(what, steps_done, rhs_done), t(t_stiff), hlamb(h_lambda) {}
  double t;      ///< where the test fired
  double hlamb;  ///< the last |h lambda| it measured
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
  /// The loop's default run options (every member set).
  virtual RunOptions defaults() const = 0;
  /// Runs with settings from resolve_options(); throws SolverFailure or std::invalid_argument.
  virtual RunResult run(const RunSettings& opt, RunControl* control = nullptr) const = 0;
  /// Wall time of one closed-loop right-hand-side evaluation [s], averaged over n calls that
  /// replay, in order, the RHS calls of a run with `opt` (unset members: the defaults; always with
  /// the continuous controller; up to 128 Ki calls in blocks spread over the run): the unit by
  /// which benchmarks measure integrator overhead.
  virtual double rhs_seconds(long n, const RunOptions& opt) const = 0;
  /// The plant's state names, in state order ("" for a state without a trace column).
  virtual std::vector<std::string> state_names() const = 0;
};

/// Where each state of options.atol_states sits in the plant state: `names` as SimSpec's (one per
/// state, "" for one without a column). Throws std::invalid_argument for a name that is empty or
/// not a state, listing the states.
std::vector<std::pair<std::size_t, double>> atol_state_indices(const std::map<std::string, double>& atol_states,
                                                               const std::vector<std::string>& names);

/// Names of the built-in scenarios, in the chapter's order.
std::vector<std::string> scenario_names();
/// A fresh scenario with default parameters; throws std::invalid_argument listing the known names.
std::unique_ptr<Scenario> make_scenario(const std::string& name);

/// The integrators that choose their own steps (every one but rk4), as messages name them:
/// "auto, cvode, dop853, dopri5 or rodas4".
const std::string& adaptive_integrators_text();

/// Whether a run with `integrator` uses the run option `key`: rtol, atol, atol_states, max_step and
/// max_steps only the adaptive ones (adaptive_integrators_text), dt only rk4, kernels only cvode
/// and a continuous auto run (which runs CVODE where the loop is stiff; a sampled one runs DOPRI5
/// or RODAS, never CVODE); the other options every integrator. `sampled`: the run's sample_time > 0.
bool option_used_by(const std::string& key, const std::string& integrator, bool sampled);
/// The run options that only some integrators use (those option_used_by can refuse).
const std::vector<std::string>& integrator_option_keys();
/// Why a run with `integrator` does not use the option `key`, and what to do instead, in one line
/// ("rk4 takes fixed steps and has no tolerances (the run's integrator: rk4); use ..., or drop
/// NAME"), where NAME is how the caller spelled the option.
std::string unused_option_reason(const std::string& key, const std::string& integrator, bool sampled,
                                 const std::string& name);

/// The run option a key of a loop's options section names, and the rest of the key:
/// "options.rtol" -> {"rtol", ""}, "options.atol_states.x2" -> {"atol_states", "x2"},
/// "options.window.0" -> {"window", "0"}; a key outside the options section -> {"", ""}.
std::pair<std::string, std::string> option_of_key(const std::string& key);
/// The value `request` gives that option (with `sub`: the member of atol_states, the end 0 or 1 of
/// window), or null where it gives none.
nlohmann::json requested_value(const RunOptions& request, const std::string& option, const std::string& sub);
/// A value of requested_value in a message: a number as the CLI writes it, anything else as JSON.
std::string option_value_text(const nlohmann::json& v);
/// A run that changes its loop's options through its parameter overrides (fc.run's keywords
/// `**{"options.rtol": 1e-7}` or `options={...}`, the CLI's --set options.rtol=1e-7) asks for them
/// as it asks for a run option: refuses such a key when the run's integrator does not use the
/// option, and when `request` gives the same option too (it would win, silently). The loop's own
/// options section, its defaults, is never refused. Throws std::invalid_argument naming the key.
void check_option_overrides(const std::vector<std::string>& keys, const RunOptions& request,
                            const RunSettings& resolved);

/// Fills unset members of `opt` from `defaults`, then checks every value;
/// throws std::invalid_argument naming the option and its allowed range. An option set in `opt`
/// that the resolved integrator does not use is refused (option_used_by); the defaults' own are
/// kept for a run that switches integrator, and left out of options_to_json(RunSettings).
RunSettings resolve_options(const RunOptions& opt, const RunOptions& defaults);
/// Resolves against the loop's defaults.
RunSettings resolve_options(const RunOptions& opt, const Scenario& s);
/// The settings the run used: the options its integrator does not use are left out.
nlohmann::json options_to_json(const RunSettings& opt);
/// The set members only.
nlohmann::json options_to_json(const RunOptions& opt);
/// Reads run options (t_end, integrator, ...); unknown keys are errors when `strict`.
RunOptions options_from_json(const nlohmann::json& obj, bool strict = false);
/// Names of the run options, as JSON keys.
const std::vector<std::string>& option_keys();

/// The JSON sidecar written beside a trace: scenario, parameters, options, solver, metrics, version.
nlohmann::json sidecar(const Scenario& s, const RunResult& r);

}  // namespace frictionctl
