// Private to src/: a Scenario implemented by a parameter tree (io/tree.hpp) and a run function.
#pragma once

#include <memory>
#include <string>

#include <chrono>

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
  return o;
}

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
  double rhs_seconds(long n) const override {
    validate();
    const auto loop = tree_.make_loop();
    using X = typename decltype(loop)::State;
    X x = loop.initial_state(loop.plant().initial_state()), dx = X::Zero(), acc = X::Zero();
    const auto t0 = std::chrono::steady_clock::now();
    for (long k = 0; k < n; ++k) {
      loop.deriv(1e-3 * static_cast<double>(k % 1000), x, dx);
      acc += dx;
      x(0) += 1e-12;  // keep the compiler from hoisting the call
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    volatile double sink = acc.sum();
    (void)sink;
    return s / static_cast<double>(n);
  }

 private:
  Tree tree_{};
};

std::unique_ptr<Scenario> make_coulomb_mass();
std::unique_ptr<Scenario> make_pendulum();
std::unique_ptr<Scenario> make_induction_motor();
std::unique_ptr<Scenario> make_maglev();

}  // namespace frictionctl::scenarios
