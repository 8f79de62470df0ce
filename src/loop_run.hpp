// Private to src/: from a normalised loop description (JSON, see loop.cpp) to a compiled DynLoop
// and its run. One PlantRunner<Plant> is instantiated per plant type and friction model, in the
// loop_run_*.cpp files; loop.cpp picks one by name.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "frictionctl/io/params_io.hpp"
#include "frictionctl/sim/dyn_loop.hpp"
#include "frictionctl/sim/scenario.hpp"
#include "frictionctl/sim/signal.hpp"
#include "frictionctl/sim/simulate.hpp"

namespace frictionctl::loop_detail {

using nlohmann::json;

/// A section's parameters without its "type"/"model" key, into a Params struct (already validated
/// by the description layer; validated again here, cheaply, so a runner never sees a bad struct).
template <typename P>
P params_from(const json& section, const std::string& prefix) {
  P p{};
  json values = section;
  values.erase("type");
  values.erase("model");
  io::update_from_json(p, values, prefix);
  io::throw_if_invalid(p, prefix);
  return p;
}

/// The stages of the description's schedule as AnyControllers for a plant with a chain of N states.
template <int N>
Schedule<N> build_schedule(const json& desc);  // loop_controllers.cpp (N = 2, 3)

/// The reference or disturbance section as a signal sum.
SignalSum build_signal(const json& section, const std::string& prefix);  // loop.cpp

/// Trace column names of the plant's states: x1..x_chain, then the states after the chain (x3 of
/// the maglev), then the friction states (z, or z1..zn).
std::vector<std::string> state_names(int nx, int n_chain, int n_plant, int nz);

/// A closed loop that logs the (t, X) of its deriv() calls, for timing the RHS on a real run.
/// Calls are kept in blocks of 1024 consecutive ones; when the log is full, every other block is
/// dropped and only every second block is kept from then on, so the log spans the whole run in
/// at most `cap` calls whatever its length.
template <typename Loop>
struct RhsRecorder : Loop {
  using X = typename Loop::State;
  struct Log {
    static constexpr std::size_t block = 1024, cap = 128 * 1024;
    std::vector<double> t;
    std::vector<X> x;
    std::vector<std::size_t> blk;
    std::size_t calls = 0, stride = 1;
    void add(double tt, const X& xx) {
      const std::size_t b = calls++ / block;
      if (b % stride != 0) return;
      t.push_back(tt);
      x.push_back(xx);
      blk.push_back(b);
      if (x.size() < cap) return;
      stride *= 2;
      std::size_t j = 0;
      for (std::size_t i = 0; i < x.size(); ++i) {
        if (blk[i] % stride != 0) continue;
        t[j] = t[i];
        x[j] = x[i];
        blk[j] = blk[i];
        ++j;
      }
      t.resize(j);
      x.resize(j);
      blk.resize(j);
    }
    double replay_seconds(const Loop& loop, long n) const {
      if (x.empty()) return 0.0;
      X dx = X::Zero(loop.n()), acc = X::Zero(loop.n());
      const std::size_t m = x.size();
      const auto t0 = std::chrono::steady_clock::now();
      for (long k = 0; k < n; ++k) {
        const std::size_t i = static_cast<std::size_t>(k) % m;
        loop.Loop::deriv(t[i], x[i], dx);
        acc += dx;
      }
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      volatile double sink = acc.sum();
      (void)sink;
      return s / static_cast<double>(n);
    }
  };
  explicit RhsRecorder(const Loop& l) : Loop(l), log(std::make_shared<Log>()) {}
  void deriv(double t, const X& x, X& dx) const {
    log->add(t, x);
    Loop::deriv(t, x, dx);
  }
  std::shared_ptr<Log> log;  // shared: simulate() works on copies
};

template <typename T, typename = void>
struct has_friction_model : std::false_type {};
template <typename T>
struct has_friction_model<T, std::void_t<typename T::friction_type::Params>> : std::true_type {};

/// Runs a description on the plant type Plant (its friction model included in the type).
template <typename Plant>
struct PlantRunner {
  static constexpr int N = Plant::n_chain;

  static Plant make_plant(const json& desc) {
    const auto pp = params_from<typename Plant::Params>(desc.at("plant"), "plant.");
    if constexpr (has_friction_model<Plant>::value) {
      using Fr = typename Plant::friction_type;
      return Plant(pp, Fr(params_from<typename Fr::Params>(desc.at("friction"), "friction.")));
    } else {
      return Plant(pp);
    }
  }

  static DynLoop<Plant> make_loop(const json& desc) {
    return DynLoop<Plant>(make_plant(desc), build_schedule<N>(desc), build_signal(desc.at("reference"), "reference"),
                          build_signal(desc.at("disturbance"), "disturbance"));
  }

  static SimSpec spec() {
    constexpr int nz = has_friction_model<Plant>::value ? Plant::friction_type::nz : 0;
    return SimSpec{state_names(Plant::nx, Plant::n_chain, Plant::nx - nz, nz), {}};
  }

  static RunResult run(const json& desc, const RunSettings& opt) {
    const auto loop = make_loop(desc);
    return simulate(loop, loop.plant().initial_state(), opt, spec());
  }

  // Replays the right-hand-side calls of a run with `opt` (continuous controller), in their
  // order: the same states and the same branch pattern (signs, saturation, stick and slip) as the
  // integrator saw, without the integrator's work in between. See RhsRecorder.
  static double rhs_seconds(const json& desc, long n, RunSettings opt) {
    using Loop = DynLoop<Plant>;
    RhsRecorder<Loop> rec(make_loop(desc));
    opt.sample_time = 0.0;
    try {
      simulate(rec, rec.plant().initial_state(), opt, spec());
    } catch (const SolverFailure&) {
      // a run that fails part-way still recorded the calls up to there
    }
    if (rec.log->x.empty()) throw SolverFailure("rhs_seconds: the run failed before its first RHS call");
    return rec.log->replay_seconds(static_cast<const Loop&>(rec), n);
  }
};

/// What loop.cpp needs of a plant type with a given friction model.
struct Runner {
  RunResult (*run)(const json& desc, const RunSettings& opt);
  double (*rhs_seconds)(const json& desc, long n, RunSettings opt);
};

template <typename Plant>
constexpr Runner runner_of() {
  return Runner{&PlantRunner<Plant>::run, &PlantRunner<Plant>::rhs_seconds};
}

/// Runners by friction model name, per plant (loop_run_*.cpp).
struct ModelRunner {
  const char* model;
  Runner runner;
};
const std::vector<ModelRunner>& coulomb_mass_runners();
const std::vector<ModelRunner>& induction_motor_runners();
Runner pendulum_runner();
Runner maglev_runner();

}  // namespace frictionctl::loop_detail
