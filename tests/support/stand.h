// Runs the standing balance controller in a simulation and records how well it held.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "cascade/control/balance.h"
#include "support/robots.h"

namespace cascade::test {

/// Stands from the simulation's current state for `seconds`, with the balance controller
/// (or zero torques when `zero_torques`). Stops early once the state goes unstable.
inline StandStats RunStanding(sim::Simulation& sim, double seconds, bool zero_torques = false) {
  control::StandingController controller(sim);
  std::vector<double> torques(sim.model()->nu, 0.0);
  StandStats stats;
  const double nominal = sim.description().nominal_height;
  const long steps = std::lround(seconds / sim.model()->opt.timestep);
  for (long i = 0; i <= steps; ++i) {
    const sim::Measurements& m = sim.Measure();
    const double h = PelvisHeight(sim, m);
    stats.min_height = std::min(stats.min_height, h);
    stats.max_height_error = std::max(stats.max_height_error, std::abs(h - nominal));
    stats.max_tilt = std::max({stats.max_tilt, std::abs(m.rpy[0]), std::abs(m.rpy[1])});
    if (sim.Unstable()) {
      stats.unstable = true;
      break;
    }
    if (i == steps) break;
    if (!zero_torques) controller.Compute(sim.model(), sim.data(), m, torques.data());
    sim.SetTorques(torques.data());
    sim.Step();
  }
  return stats;
}

}  // namespace cascade::test
