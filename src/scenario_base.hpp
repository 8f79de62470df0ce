// Private to src/: a Scenario implemented by a parameter tree (io/tree.hpp) and a run function.
#pragma once

#include <memory>
#include <string>

#include <algorithm>
#include <chrono>
#include <type_traits>
#include <vector>

#include "frictionctl/io/tree.hpp"
#include "frictionctl/sim/scenario.hpp"
#include "frictionctl/sim/simulate.hpp"

namespace frictionctl::scenarios {

/// Tree provides sections(), `static constexpr const char* name, summary`, `RunOptions run_defaults() const`,
/// `void check() const` (cross-section rules, throws std::invalid_argument), `make_loop() const` (the
/// ClosedLoop with the tree's parameters) and `SimSpec spec() const`.
/// A scenario's default run options: the integrator, t_end, and what differs between scenarios.
inline RunOptions run_defaults_with(const char* integrator, double t_end, double atol, double dt, double dt_out,
                                    double max_step) {
  RunOptions o;
  o.integrator = integrator;
  o.t_end = t_end;
  o.rtol = 1e-6;
  o.atol = atol;
  o.dt = dt;
  o.dt_out = dt_out;
  o.sample_time = 0.0;  // continuous controller
  o.max_step = max_step;
  o.max_steps = 100000;
  o.kernels = "eigen";
  o.stick_slip = "band";
  return o;
}

/// A closed loop that logs the (t, X) of its deriv() calls, for timing the RHS on a real run.
/// Calls are kept in blocks of 1024 consecutive ones; when the log is full, every other block is
/// dropped and only every second block is kept from then on, so the log spans the whole run in
/// at most `cap` calls whatever its length.
template <typename Loop>
struct RhsRecorder : Loop {
  // The replay calls Loop::deriv on the recorder itself; a virtual deriv would log into the
  // vector being replayed.
  static_assert(!std::is_polymorphic_v<Loop>, "RhsRecorder needs a non-virtual deriv()");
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
      X dx = X::Zero(), acc = X::Zero();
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
  typename Loop::PlantState initial_plant_state() const { return this->plant().initial_state(); }
  void deriv(double t, const X& x, X& dx) const {
    log->add(t, x);
    Loop::deriv(t, x, dx);
  }
  std::shared_ptr<Log> log;  // shared: simulate() works on a const reference
};

template <typename Tree>
class TreeScenario final : public Scenario {
 public:
  std::string name() const override { return Tree::name; }
  std::string summary() const override { return Tree::summary; }
  nlohmann::json params() const override { return io::tree_to_json(tree_); }
  nlohmann::json describe() const override {
    return {{"name", Tree::name},
            {"summary", Tree::summary},
            {"parameters", io::tree_describe(tree_)},
            {"run_defaults", options_to_json(tree_.run_defaults())}};
  }
  void set(const std::string& dotted, const std::string& text) override { io::set_dotted(tree_, dotted, text); }
  void update(const nlohmann::json& obj) override { io::update_tree(tree_, obj); }
  void validate() const override {
    io::validate_tree(tree_);
    tree_.check();
  }
  RunOptions defaults() const override { return tree_.run_defaults(); }
  RunResult run(const RunOptions& opt) const override {
    validate();
    const auto loop = tree_.make_loop();
    return simulate(loop, loop.plant().initial_state(), resolve_options(opt, defaults()), tree_.spec());
  }
  // Replays the right-hand-side calls of the scenario's default run (continuous controller), in
  // their order: the same states and the same branch pattern (signs, saturation, stick and slip) as
  // the integrator saw, without the integrator's work in between. See RhsRecorder.
  double rhs_seconds(long n, const RunOptions& run_opt) const override {
    validate();
    using Loop = std::decay_t<decltype(tree_.make_loop())>;
    RhsRecorder<Loop> rec(tree_.make_loop());
    RunOptions opt = run_opt;
    opt.sample_time = 0.0;
    try {
      simulate(rec, rec.initial_plant_state(), resolve_options(opt, defaults()), tree_.spec());
    } catch (const SolverFailure&) {
      // a run that fails part-way still recorded the calls up to there
    }
    if (rec.log->x.empty()) throw SolverFailure(std::string("rhs_seconds: the run of ") + Tree::name +
                                                " failed before its first RHS call");
    return rec.log->replay_seconds(static_cast<const Loop&>(rec), n);
  }

 private:
  Tree tree_{};
};

std::unique_ptr<Scenario> make_coulomb_mass();
std::unique_ptr<Scenario> make_pendulum();
std::unique_ptr<Scenario> make_induction_motor();
std::unique_ptr<Scenario> make_maglev();

}  // namespace frictionctl::scenarios
