// Everything of sngnn2d::sim, the navigation evaluation (docs/navigation.md).
#pragma once

#include "sngnn2d/sim/astar.hpp"         // 8-connected A*
#include "sngnn2d/sim/controller.hpp"    // robot limits, path tracker
#include "sngnn2d/sim/geometry.hpp"      // segments, polygons
#include "sngnn2d/sim/gmm.hpp"           // Gaussian proxemics baseline
#include "sngnn2d/sim/metrics.hpp"       // tau, d_t, CHC, d_min, si_i, si_p, si_r
#include "sngnn2d/sim/navigation.hpp"    // methods, episode loop, batches
#include "sngnn2d/sim/planner.hpp"       // planner grids with the adapters
#include "sngnn2d/sim/report.hpp"        // JSON, tables, plots
#include "sngnn2d/sim/simulator.hpp"     // the episode simulator
#include "sngnn2d/sim/social_force.hpp"  // Helbing and Molnar 1995
#include "sngnn2d/sim/world.hpp"         // worlds and the scenario generator
