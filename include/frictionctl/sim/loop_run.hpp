// From a normalised loop description (JSON, sim/loop.hpp) to a compiled DynLoop and its run, and the
// registry that makes plant types and friction models available to descriptions. One
// PlantRunner<Plant> is instantiated per plant type and friction model: the library's in
// src/loop_run_*.cpp, a user's own by register_plant / register_friction_plant /
// register_friction_model below, called once before the first loop is built (not thread-safe).
// Not embedded.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "frictionctl/friction.hpp"
#include "frictionctl/io/params_io.hpp"
#include "frictionctl/plants/coulomb_mass.hpp"
#include "frictionctl/plants/induction_motor.hpp"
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

/// The description's sensors and differentiator sections (absent: the controller reads the plant).
template <int N>
MeasurementParams<double, N> build_measurement(const json& desc);  // loop_controllers.cpp (N = 2, 3)

/// The reference or disturbance section as a signal sum.
SignalSum build_signal(const json& section, const std::string& prefix);  // loop.cpp

template <typename T, typename = void>
struct has_friction_model : std::false_type {};
template <typename T>
struct has_friction_model<T, std::void_t<typename T::friction_type::Params>> : std::true_type {};

/// Trace column names of the plant's states: x1..x_chain, then the states after the chain (x3 of
/// the maglev), then the friction states (z, or z1..zn).
std::vector<std::string> state_names(int nx, int n_plant, int nz);

template <typename Fr, typename = void>
struct has_element_states : std::false_type {};
template <typename Fr>
struct has_element_states<Fr, std::void_t<decltype(Fr::element_states), decltype(std::declval<const Fr&>().elements())>>
    : std::true_type {};

/// state_names for a plant, with the friction model's element states named per element (F1, m1,
/// F2, ... for GMS) and the unused ones of its capacity named "" (no trace column).
template <typename Plant>
std::vector<std::string> plant_state_names(const Plant& plant) {
  constexpr int nz = has_friction_model<Plant>::value ? Plant::friction_type::nz : 0;
  std::vector<std::string> names = state_names(Plant::nx, Plant::nx - nz, nz);
  if constexpr (nz > 0) {
    using Fr = typename Plant::friction_type;
    if constexpr (has_element_states<Fr>::value) {
      constexpr int per = Fr::states_per_element;
      const int used = plant.friction().elements();
      for (int i = 0; i < Fr::capacity; ++i)
        for (int j = 0; j < per; ++j)
          names[static_cast<std::size_t>(Plant::nx - nz + i * per + j)] =
              i < used ? std::string(Fr::element_states[j]) + std::to_string(i + 1) : std::string();
    }
  } else {
    (void)plant;
  }
  return names;
}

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
    double replay_seconds(const Loop& loop, long n, bool remembering) const {
      if (x.empty()) return 0.0;
      X dx = X::Zero(loop.n()), acc = X::Zero(loop.n());
      const std::size_t m = x.size();
      const Loop live = loop;  // a copy of its own, as the run's (simulate's `live`)
      const auto t0 = std::chrono::steady_clock::now();
      for (long k = 0; k < n; ++k) {
        const std::size_t i = static_cast<std::size_t>(k) % m;
        if (remembering)
          live.Loop::deriv_remembering(t[i], x[i], dx);
        else
          live.Loop::deriv(t[i], x[i], dx);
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
  void deriv_remembering(double t, const X& x, X& dx) const {
    log->add(t, x);
    Loop::deriv_remembering(t, x, dx);
  }
  std::shared_ptr<Log> log;  // shared: simulate() works on copies
};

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

  static DynLoop<Plant> make_loop(const json& desc) { return make_loop(desc, make_plant(desc)); }
  /// The loop of a description around a plant built elsewhere (one holding Python callables).
  static DynLoop<Plant> make_loop(const json& desc, const Plant& plant) {
    DynLoop<Plant> loop(plant, build_schedule<N>(desc), build_signal(desc.at("reference"), "reference"),
                        build_signal(desc.at("disturbance"), "disturbance"));
    loop.set_measurement(typename DynLoop<Plant>::Sensing(build_measurement<N>(desc)));
    return loop;
  }

  static std::vector<std::string> state_names(const json& desc) { return plant_state_names(make_plant(desc)); }

  static SimSpec spec(const Plant& plant, RunControl* control = nullptr) {
    return SimSpec{plant_state_names(plant), {}, control};
  }

  static RunResult run(const json& desc, const RunSettings& opt, RunControl* control) {
    return run_plant(desc, make_plant(desc), opt, control);
  }
  static RunResult run_plant(const json& desc, const Plant& plant, const RunSettings& opt, RunControl* control) {
    if (!(opt.sample_time > 0.0))  // an implicit discretisation needs samples: never ignore it silently
      for (const json& st : desc.at("schedule")) {
        const std::string c = st.at("controller").get<std::string>();
        if (c != "none" && desc.at(c).value("implicit", false))
          throw std::invalid_argument(c + ".implicit = true: the implicit discretisation is a sampled controller's "
                                          "(sample_time > 0); a continuous run has no samples to solve it on");
      }
    const auto loop = make_loop(desc, plant);
    return simulate(loop, loop.plant().initial_state(), opt, spec(loop.plant(), control));
  }

  // Replays the right-hand-side calls of a run with `opt` (continuous controller), in their
  // order: the same states and the same branch pattern (signs, saturation, stick and slip) as the
  // integrator saw, without the integrator's work in between. See RhsRecorder.
  static double rhs_seconds(const json& desc, long n, RunSettings opt) {
    using Loop = DynLoop<Plant>;
    RhsRecorder<Loop> rec(make_loop(desc));
    opt.sample_time = 0.0;
    if (opt.integrator == "auto") {  // the calls of the integrator auto settles on, not of its attempt
      const auto loop = make_loop(desc);
      opt.integrator = simulate(loop, loop.plant().initial_state(), opt, spec(loop.plant())).solver.at("integrator");
    }
    try {
      simulate(rec, rec.plant().initial_state(), opt, spec(rec.plant()));
    } catch (const SolverFailure&) {
      // a run that fails part-way still recorded the calls up to there
    }
    if (rec.log->x.empty()) throw SolverFailure("rhs_seconds: the run failed before its first RHS call");
    return rec.log->replay_seconds(static_cast<const Loop&>(rec), n, opt.integrator == "rk4");
  }
};

/// What the description layer needs of a plant type with a given friction model.
struct Runner {
  RunResult (*run)(const json& desc, const RunSettings& opt, RunControl* control) = nullptr;
  double (*rhs_seconds)(const json& desc, long n, RunSettings opt) = nullptr;
  std::vector<std::string> (*state_names)(const json& desc) = nullptr;
};

template <typename Plant>
Runner runner_of() {
  return Runner{&PlantRunner<Plant>::run, &PlantRunner<Plant>::rhs_seconds, &PlantRunner<Plant>::state_names};
}

/// A runner per friction model name, for a plant with a friction template.
struct ModelRunner {
  std::string model;
  Runner runner;
};

/// A parameter struct as the description layer handles it: a name, defaults, and normalising and
/// describing a section's values.
struct ParamType {
  std::string name;
  std::string summary;
  json (*defaults)();
  json (*normalize)(const json& values, const std::string& prefix);
  json (*describe)(const json& values);
};

template <typename P>
json defaults_of() {
  return io::to_json(P{});
}
template <typename P>
json normalize_as(const json& values, const std::string& prefix) {
  P p{};
  io::update_from_json(p, values, prefix);
  io::throw_if_invalid(p, prefix);
  return io::to_json(p);
}
template <typename P>
json describe_as(const json& values) {
  P p{};
  io::update_from_json(p, values, "");
  return io::describe(p);
}
template <typename P>
ParamType param_type(std::string name, std::string summary) {
  return {std::move(name), std::move(summary), &defaults_of<P>, &normalize_as<P>, &describe_as<P>};
}

template <typename P, typename = void>
struct has_velocity_index : std::false_type {};
template <typename P>
struct has_velocity_index<P, std::void_t<decltype(P::velocity_index)>> : std::true_type {};

/// Every library friction model on PlantT. GMS switches its element modes at velocity reversals,
/// so it needs the plant to say which state is the velocity (velocity_index): a plant of one's own
/// without it is compiled with the other models only.
template <template <typename, typename> class PlantT>
std::vector<ModelRunner> library_model_runners() {
  std::vector<ModelRunner> r{{Coulomb<double>::name, runner_of<PlantT<double, Coulomb<double>>>()},
          {Dahl<double>::name, runner_of<PlantT<double, Dahl<double>>>()},
          {Stribeck<double>::name, runner_of<PlantT<double, Stribeck<double>>>()},
          {LuGre<double>::name, runner_of<PlantT<double, LuGre<double>>>()},
          {StickSlip<double>::name, runner_of<PlantT<double, StickSlip<double>>>()},
          {ElastoPlastic<double>::name, runner_of<PlantT<double, ElastoPlastic<double>>>()},
          {MaxwellSlipN<double>::name, runner_of<PlantT<double, MaxwellSlipN<double>>>()}};
  if constexpr (has_velocity_index<PlantT<double, GmsN<double>>>::value)
    r.push_back({GmsN<double>::name, runner_of<PlantT<double, GmsN<double>>>()});
  return r;
}

/// Most states of a "chained" plant in a compiled loop: its runner is compiled for every size
/// up to this one.
inline constexpr int kMaxChainedStates = 8;

/// The plant section of a loop whose plant is a chained form of eq. (7) with f(x, d) and g(x)
/// given as Python callables (fc.ChainedPlant). A description records the sizes and the initial
/// state; the callables cannot be data, so only Python runs such a loop (python/src/bind_loop_chained.cpp).
struct ChainedSection {
  int n = 2;                        ///< states
  int j = 2;                        ///< chained states the controllers measure
  std::vector<double> x0{0.0, 0.0};  ///< initial state, n values
  template <typename Self, typename F>
  static void fields(Self& s, F&& f) {
    f(field::closed("n", "-", "number of states (chain first, then internal states)", 2, kMaxChainedStates), s.n);
    f(field::closed("j", "-", "chained states x_1..x_j the controllers measure (2 or 3)", 2, 3), s.j);
    f(field::real("x0", "-", "initial state, n values"), s.x0);
  }
  ParamError validate() const noexcept {
    ParamError e = check_fields(*this);
    if (!e.ok()) return e;
    if (j > n) return {"j", "must be <= n =", static_cast<double>(j), static_cast<double>(n)};
    if (static_cast<int>(x0.size()) != n)
      return {"x0", "must have n values: has", static_cast<double>(x0.size()), static_cast<double>(n)};
    return {};
  }
};

const std::vector<ModelRunner>& coulomb_mass_runners();
const std::vector<ModelRunner>& induction_motor_runners();
Runner pendulum_runner();
Runner maglev_runner();

}  // namespace frictionctl::loop_detail

namespace frictionctl {

/// A plant type as loop descriptions know it.
struct PlantInfo {
  loop_detail::ParamType params;   ///< params.name is the description's "type"
  int n_chain = 2;                 ///< chained states the controllers measure: 2 or 3
  bool rotary = false;             ///< friction parameters in N m and rad/s (describe's units)
  std::string default_friction;    ///< the default friction model; empty: friction is part of the equations
  std::string builtin_friction;    ///< what that built-in friction is (for the message refusing a model)
  std::vector<loop_detail::ModelRunner> runners;  ///< per friction model, for a plant with a friction template
  loop_detail::Runner builtin_runner;             ///< for a plant with built-in friction
  /// The plant parameter that sets the chain's length, for a plant whose chain is a parameter (the
  /// chained plant's "j"); empty: n_chain.
  std::string chain_param{};
};

/// Adds a plant type; throws std::invalid_argument if the name is taken or the chain is not 2 or 3.
void add_plant_type(PlantInfo info);
/// Adds a friction model; per_plant: {plant type, the runner of that plant with this model}.
void add_friction_model(loop_detail::ParamType params, const std::vector<loop_detail::ModelRunner>& per_plant);
/// Adds the runner of a registered friction model on a registered friction-template plant.
void add_model_runner(const std::string& plant_type, loop_detail::ModelRunner runner);

/// A plant whose friction is written into its own equations (like the pendulum's eq. 20): one
/// class with Params (reflected fields), n_chain, nx, State, deriv, jacobian, friction_force,
/// nominal_gains and initial_state.
template <typename Plant>
void register_plant(const std::string& type, const std::string& summary, const std::string& builtin_friction,
                    bool rotary = false) {
  PlantInfo info{loop_detail::param_type<typename Plant::Params>(type, summary), Plant::n_chain, rotary, "",
                 builtin_friction, {}, loop_detail::runner_of<Plant>()};
  add_plant_type(std::move(info));
}

/// A plant template PlantT<Scalar, Friction> (like CoulombMass): compiled with every library
/// friction model, `default_model` when a description names none.
template <template <typename, typename> class PlantT>
void register_friction_plant(const std::string& type, const std::string& summary, const std::string& default_model,
                             bool rotary = false) {
  using Params = typename PlantT<double, Coulomb<double>>::Params;
  PlantInfo info{loop_detail::param_type<Params>(type, summary), PlantT<double, Coulomb<double>>::n_chain, rotary,
                 default_model, "", loop_detail::library_model_runners<PlantT>(), {}};
  add_plant_type(std::move(info));
}

/// A friction model class (like friction/dahl.hpp: Params, nz, State, dz, force, partials,
/// steady_force) on the library's friction-template plants, coulomb-mass and induction-motor.
template <typename Model>
void register_friction_model(const std::string& name, const std::string& summary) {
  add_friction_model(loop_detail::param_type<typename Model::Params>(name, summary),
                     {{"coulomb-mass", loop_detail::runner_of<CoulombMass<double, Model>>()},
                      {"induction-motor", loop_detail::runner_of<InductionMotor<double, Model>>()}});
}

/// Compiles friction model Model on the friction-template plant PlantT, both registered already
/// under the names given (a model of one's own on a plant of one's own).
template <template <typename, typename> class PlantT, typename Model>
void register_friction_pair(const std::string& plant_type, const std::string& model) {
  add_model_runner(plant_type, {model, loop_detail::runner_of<PlantT<double, Model>>()});
}

}  // namespace frictionctl
