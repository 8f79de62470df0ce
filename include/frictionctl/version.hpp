// The project's version. A plain header, not generated, so that the header-only core compiles
// with nothing but `-I include -I <eigen>`. It must equal pyproject.toml's version: CMake refuses
// to configure when they differ, and tests/python/test_package.py checks it too.
#pragma once

#define FRICTIONCTL_VERSION "0.1.0"
#define FRICTIONCTL_VERSION_MAJOR 0
#define FRICTIONCTL_VERSION_MINOR 1
#define FRICTIONCTL_VERSION_PATCH 0

namespace frictionctl {
inline constexpr const char* version = FRICTIONCTL_VERSION;
}
