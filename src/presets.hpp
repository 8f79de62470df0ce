// Private to src/: the chapter's four scenarios as loop descriptions.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace frictionctl::presets {

/// In the chapter's order.
std::vector<std::string> names();
/// The description; throws std::invalid_argument listing the known names.
nlohmann::json description(const std::string& name);

}  // namespace frictionctl::presets
