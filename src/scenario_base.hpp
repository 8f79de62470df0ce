// Private to src/: a Scenario implemented by a parameter tree (io/tree.hpp) and a run function.
#pragma once

#include <memory>
#include <string>

#include "frictionctl/io/tree.hpp"
#include "frictionctl/sim/scenario.hpp"

namespace frictionctl::scenarios {

/// Tree provides sections(), `static constexpr const char* name, summary`, `RunOptions run_defaults() const`,
/// `void check() const` (cross-section rules, throws std::invalid_argument) and
/// `RunResult simulate(const RunOptions&) const`.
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
    return tree_.simulate(resolve_options(opt, defaults()));
  }

 private:
  Tree tree_{};
};

std::unique_ptr<Scenario> make_coulomb_mass();
std::unique_ptr<Scenario> make_pendulum();
std::unique_ptr<Scenario> make_induction_motor();
std::unique_ptr<Scenario> make_maglev();

}  // namespace frictionctl::scenarios
