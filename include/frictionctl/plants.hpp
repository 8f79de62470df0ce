// All plants of section 4 (eq. 18-26) and the generic chained form (eq. 7).
#pragma once

#include "frictionctl/plants/chained.hpp"
#include "frictionctl/plants/coulomb_mass.hpp"
#include "frictionctl/plants/induction_motor.hpp"
#include "frictionctl/plants/maglev.hpp"
#include "frictionctl/plants/pendulum.hpp"
