// Sweeps and Monte Carlo over a loop description: grids and random draws over any parameter, run
// in worker threads, one summary row per run (no traces kept, so memory stays flat in the number
// of runs). The same expansion and runner serve `frictionctl sweep`, fc.sweep and its Dask
// executor, so a row is the same whoever computes it. Not embedded.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "frictionctl/sim/scenario.hpp"

namespace frictionctl {

/// One random parameter: `uniform:a:b`, `normal:mean:sd`, `lognormal:mean:sd` (of the logarithm),
/// `rel:f` (uniform within +-f of the loop's own value, f = 0.2 for +-20 %) or `relnormal:f`
/// (normal, sd = f times the loop's value).
struct SweepDraw {
  std::string key;
  std::string kind;  ///< uniform, normal, lognormal, rel, relnormal
  double a = 0.0, b = 0.0;
};

/// Grid axes (their cartesian product, in order, the last axis fastest) times n random draws.
struct SweepSpec {
  std::vector<std::pair<std::string, std::vector<double>>> grid;
  std::vector<SweepDraw> draws;
  long n = 1;              ///< runs per grid point (each with fresh draws)
  std::uint64_t seed = 0;  ///< the sweep's seed; row i draws from the stream (seed, i)
};

/// `0.3:0.6:7` (7 points from 0.3 to 0.6), `log:1e-3:1e-1:5`, or `1,2,5`; key names the axis in errors.
std::vector<double> parse_grid(const std::string& key, const std::string& text);
/// `uniform:a:b`, `normal:m:sd`, `lognormal:m:sd`, `rel:f`, `relnormal:f`.
SweepDraw parse_draw(const std::string& key, const std::string& text);

struct SweepRow {
  long index = 0;
  std::uint64_t seed = 0;
  std::vector<std::pair<std::string, double>> values;  ///< the varied parameters of this run
};

/// The runs of a sweep over `base` (whose values the relative draws scale); throws
/// std::invalid_argument naming a bad key or spec.
std::vector<SweepRow> expand_sweep(const nlohmann::json& base_description, const SweepSpec& spec);

/// Refuses a sweep that varies a run option (a grid or draws key `options.K`) its rows would not
/// use: one their integrator (resolved from `options` over the loop's defaults) does not use, as
/// fc.run refuses it, or one `options` sets for the whole sweep, which overrides the row's value.
/// Either way every row would run the same. Throws std::invalid_argument naming the key.
void check_varied_options(const Scenario& base, const SweepSpec& spec, const RunOptions& options);

/// A pass/fail condition on one metric: `max_abs_error < 0.01` (<, <=, >, >=).
struct SweepCondition {
  std::string metric, op;
  double value = 0.0;
  bool holds(const nlohmann::json& metrics) const;
};
/// Throws std::invalid_argument for a malformed condition or a metric not in metric_names().
SweepCondition parse_condition(const std::string& text);
/// The metrics of a run (RunResult::metrics besides its window), in their order.
const std::vector<std::string>& metric_names();

struct SweepResult {
  long index = 0;
  std::uint64_t seed = 0;
  std::vector<std::pair<std::string, double>> values;
  std::string status;  ///< "ok", "solver failed" or "invalid"
  std::string error;   ///< one line, for a failed run (empty for one that ran)
  std::string note;    ///< what the run's options said they changed (window_note, saturation_note), or empty
  nlohmann::json metrics = nlohmann::json::object();
  long steps = 0;
  double wall_seconds = 0.0;
};

/// Runs `rows` on `jobs` threads (each run builds its own loop from the description); a failing run
/// is a row with its reason, never an exception. `done` counts finished runs; setting `stop`
/// makes the workers finish their current run and return what finished (unrun rows are dropped).
/// `threads_used` receives the threads that ran: jobs, or fewer for fewer rows or where the system
/// would start no more.
std::vector<SweepResult> run_sweep(const nlohmann::json& base_description, const std::vector<SweepRow>& rows,
                                   const RunOptions& options, int jobs, std::atomic<long>* done = nullptr,
                                   const std::atomic<bool>* stop = nullptr, int* threads_used = nullptr);

nlohmann::json to_json(const SweepRow& r);
SweepRow sweep_row_from_json(const nlohmann::json& j);
nlohmann::json to_json(const SweepResult& r);

}  // namespace frictionctl
