// Umbrella header: the whole header-only (embedded) core. Each layer has its own umbrella.
#pragma once

#include "frictionctl/version.hpp"
#include "frictionctl/core/math.hpp"
#include "frictionctl/core/params.hpp"
#include "frictionctl/core/signals.hpp"
#include "frictionctl/core/types.hpp"
#include "frictionctl/control.hpp"
#include "frictionctl/friction.hpp"
#include "frictionctl/plants.hpp"
#include "frictionctl/integrate.hpp"
#include "frictionctl/sim.hpp"
