// The embedded part of the simulation layer: closed-loop composition and streaming metrics.
// (The trace-recording driver, sim/simulate.hpp, and scenarios need frictionctl::sim.)
#pragma once

#include "frictionctl/sim/closed_loop.hpp"
#include "frictionctl/sim/metrics.hpp"
