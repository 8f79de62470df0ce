// What this build of frictionctl is: its version and the SUNDIALS it links.
#pragma once

#include <string>

namespace frictionctl::io {

/// "0.1.0"
std::string version();
/// The SUNDIALS version this build links at run time, e.g. "6.4.1".
std::string sundials_version();

}  // namespace frictionctl::io
