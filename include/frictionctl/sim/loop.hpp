// Loops as data: one JSON description of a closed loop, the same in C++, Python, the CLI and the
// sidecar of every run.
//
//   {
//     "plant":       {"type": "coulomb-mass", "m": 1, ...},            plant type and parameters
//     "friction":    {"model": "lugre", "sigma0": 1e5, ...},           any model, on plants with a friction force
//     "controller":  {"type": "ihosmc", "delta1": [25, 10], ...},      named controller sections ...
//     "twisting":    {"type": "twisting", "r1": 30, ...},
//     "schedule":    [{"t": 0, "controller": "twisting"},              ... and when each drives (optional
//                     {"t": 15, "controller": "controller", "bumpless": false}],   with one section)
//     "reference":   {"type": "sines", "amplitude": [0.3], ...}  or  [term, term, ...] (their sum)
//     "disturbance": ...,
//     "options":     {"t_end": 100, "integrator": "cvode", ...}       the loop's run defaults
//   }
//
// Plant types: plant_types(); friction models: friction_models(); controller types:
// controller_types() (ihosmc, twisting, super-twisting, pid, none); signal terms:
// signal_term_types() (sines, constant, step, ramp, chirp, table). Every combination runs compiled:
// the plant and its friction model are one concrete type (instantiated in src/loop_run_*.cpp), the
// controllers sit behind one virtual call per evaluation (sim/dyn_loop.hpp). The chapter's four
// scenarios are presets of this description (preset(name)). Not embedded.
#pragma once

#include <algorithm>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "frictionctl/sim/scenario.hpp"
#include "frictionctl/sim/signal.hpp"

namespace frictionctl {

/// A runnable loop from its description: checked and completed with defaults (every missing
/// parameter takes its type's default); throws std::invalid_argument naming the first bad field.
std::unique_ptr<Scenario> make_loop(const nlohmann::json& description);

/// A copy of a loop made by make_loop, without checking its description again (what a sweep's
/// rows start from); throws std::invalid_argument for another kind of scenario.
std::unique_ptr<Scenario> copy_loop(const Scenario& s);

/// The description of a built-in preset (the chapter's scenarios); throws for an unknown name.
nlohmann::json preset(const std::string& name);

/// The whole, normalised description of a loop made by make_loop or make_scenario (with its
/// "name", "summary" and "options").
nlohmann::json loop_description(const Scenario& s);

/// A reference or disturbance section (one term object, or an array of terms) as a signal;
/// `name` prefixes error messages.
SignalSum make_signal(const nlohmann::json& section, const std::string& name);

/// The value at a dotted name ("plant.m", "controller.lambda.1") of a normalised description;
/// throws io::UnknownKey (with a suggestion) if there is none.
nlohmann::json description_value(const nlohmann::json& description, const std::string& dotted);

/// Orders dotted changes the way descriptions apply them: `plant.type` first (it decides the chain
/// the other sections' defaults are made for), then the other type and model changes (each resets
/// its section), then the values; each group in the order given.
template <typename V>
void order_changes(std::vector<std::pair<std::string, V>>& changes) {
  auto rank = [](const std::string& k) {
    const auto dot = k.rfind('.');
    const std::string leaf = dot == std::string::npos ? k : k.substr(dot + 1);
    return k == "plant.type" ? 0 : (leaf == "type" || leaf == "model") ? 1 : 2;
  };
  std::stable_sort(changes.begin(), changes.end(),
                   [&](const auto& a, const auto& b) { return rank(a.first) < rank(b.first); });
}

/// Refuses changes that give one value twice, which order_changes would resolve silently: the
/// same key twice, or a key inside a section also given as an object ("plant.m" beside
/// "plant": {"m": ...}). The message names the value and how it was given each time.
void refuse_repeated_changes(const std::vector<std::pair<std::string, nlohmann::json>>& changes);

std::vector<std::string> plant_types();
std::vector<std::string> friction_models();
std::vector<std::string> controller_types();
std::vector<std::string> signal_term_types();

}  // namespace frictionctl
