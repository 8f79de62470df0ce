// The registry of built-in scenarios (the chapter's section 4, in its order).
#include <stdexcept>

#include "scenario_base.hpp"

namespace frictionctl {

namespace {
struct Entry {
  const char* name;
  std::unique_ptr<Scenario> (*make)();
};
const Entry kScenarios[] = {
    {"coulomb-mass", &scenarios::make_coulomb_mass},
    {"pendulum", &scenarios::make_pendulum},
    {"induction-motor", &scenarios::make_induction_motor},
    {"maglev", &scenarios::make_maglev},
};
}  // namespace

std::vector<std::string> scenario_names() {
  std::vector<std::string> names;
  for (const auto& e : kScenarios) names.emplace_back(e.name);
  return names;
}

std::unique_ptr<Scenario> make_scenario(const std::string& name) {
  for (const auto& e : kScenarios)
    if (name == e.name) return e.make();
  std::string known;
  for (const auto& e : kScenarios) known += std::string(known.empty() ? "" : ", ") + e.name;
  throw std::invalid_argument("unknown scenario '" + name + "'; known: " + known);
}

}  // namespace frictionctl
