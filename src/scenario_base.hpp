// Private to src/: a Scenario implemented by a parameter tree (io/tree.hpp) and a run function.
#pragma once

#include <memory>
#include <string>

#include <algorithm>
#include <chrono>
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
  // The states come from a run with the default options (continuous controller), sampled on its
  // output grid: the RHS is timed on the mix of branches (signs, saturation, stick and slip) a
  // run actually visits, not at one point.
  double rhs_seconds(long n) const override {
    validate();
    const auto loop = tree_.make_loop();
    using X = typename decltype(loop)::State;
    std::vector<double> ts;
    std::vector<X> xs;
    SimSpec spec = tree_.spec();
    spec.on_state = [&](double t, const double* x, int nx) {
      if (nx == X::RowsAtCompileTime) {
        ts.push_back(t);
        xs.push_back(Eigen::Map<const X>(x));
      }
    };
    RunOptions opt = defaults();
    opt.sample_time = 0.0;
    simulate(loop, loop.plant().initial_state(), resolve_options(opt, defaults()), spec);
    // At most 1024 states, spread over the run (they stay in cache; the RHS does not).
    const std::size_t stride = std::max<std::size_t>(1, xs.size() / 1024);
    std::vector<double> ts_s;
    std::vector<X> xs_s;
    for (std::size_t i = 0; i < xs.size(); i += stride) {
      ts_s.push_back(ts[i]);
      xs_s.push_back(xs[i]);
    }
    X dx = X::Zero(), acc = X::Zero();
    const std::size_t m = xs_s.size();
    const auto t0 = std::chrono::steady_clock::now();
    for (long k = 0; k < n; ++k) {
      const std::size_t i = static_cast<std::size_t>(k) % m;
      loop.deriv(ts_s[i], xs_s[i], dx);
      acc += dx;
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
