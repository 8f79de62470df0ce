// All friction models (eq. 1-6), one header each, sharing one interface (docs/friction.md).
#pragma once

#include "frictionctl/friction/coulomb.hpp"
#include "frictionctl/friction/dahl.hpp"
#include "frictionctl/friction/lugre.hpp"
#include "frictionctl/friction/stick_slip.hpp"
#include "frictionctl/friction/stribeck.hpp"
