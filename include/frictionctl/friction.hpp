// All friction models (eq. 1-6).
#pragma once

#include "frictionctl/friction/stribeck.hpp"
