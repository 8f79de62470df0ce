// Umbrella header: the whole header-only core.
#pragma once

#include "frictionctl/version.hpp"
#include "frictionctl/core/math.hpp"
#include "frictionctl/core/params.hpp"
#include "frictionctl/core/types.hpp"
#include "frictionctl/friction/stribeck.hpp"
