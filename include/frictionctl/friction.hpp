// All friction models, one header each, sharing one interface (docs/friction.md): the chapter's
// eq. (1)-(6) and the elasto-plastic, Maxwell-slip and GMS models that fix LuGre's drift and give
// hysteresis with non-local memory.
#pragma once

#include "frictionctl/friction/coulomb.hpp"
#include "frictionctl/friction/dahl.hpp"
#include "frictionctl/friction/elasto_plastic.hpp"
#include "frictionctl/friction/gms.hpp"
#include "frictionctl/friction/lugre.hpp"
#include "frictionctl/friction/maxwell_slip.hpp"
#include "frictionctl/friction/stick_slip.hpp"
#include "frictionctl/friction/stribeck.hpp"
