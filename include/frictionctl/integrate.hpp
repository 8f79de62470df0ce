// Header-only integrators (CVODE's wrapper is in integrate/cvode.hpp and needs frictionctl::sim).
#pragma once

#include "frictionctl/integrate/rk4.hpp"
#include "frictionctl/integrate/one_step.hpp"
#include "frictionctl/integrate/dop853.hpp"
#include "frictionctl/integrate/dop853_roots.hpp"
#include "frictionctl/integrate/dopri5.hpp"
#include "frictionctl/integrate/rodas4.hpp"
