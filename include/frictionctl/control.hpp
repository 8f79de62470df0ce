// All controllers (section 3): the IHOSMC cascade with uncertainty observers and the baselines.
#pragma once

#include "frictionctl/control/cascade.hpp"
#include "frictionctl/control/differentiator.hpp"
#include "frictionctl/control/ihosmc.hpp"
#include "frictionctl/control/null_controller.hpp"
#include "frictionctl/control/pid.hpp"
#include "frictionctl/control/sampled.hpp"
#include "frictionctl/control/saturation.hpp"
#include "frictionctl/control/sensor.hpp"
#include "frictionctl/control/super_twisting.hpp"
#include "frictionctl/control/switcher.hpp"
#include "frictionctl/control/twisting.hpp"
#include "frictionctl/control/uncertainty_observer.hpp"
