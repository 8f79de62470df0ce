#include "frictionctl/io/build_info.hpp"

#include <sundials/sundials_version.h>

#include "frictionctl/version.hpp"

namespace frictionctl::io {

std::string version() { return FRICTIONCTL_VERSION; }

std::string sundials_version() {
  char buf[64] = {0};
  if (SUNDIALSGetVersion(buf, static_cast<int>(sizeof buf)) != 0) return "unknown";
  return buf;
}

}  // namespace frictionctl::io
