// Runs the standing balance controller in a simulation and records how well it held.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "cascade/control/balance.h"
#include "cascade/rollout/rollout.h"
#include "support/robots.h"

namespace cascade::test {

/// Stands from the simulation's current state for `seconds`, with the balance controller
/// (or zero torques when `zero_torques`), through a Rollout. Stops early once the state goes
/// unstable. The statistics cover every tick's state and the final one.
inline StandStats RunStanding(sim::Simulation& sim, double seconds, bool zero_torques = false) {
  struct ZeroTorques final : control::Controller {
    void ComputeTick(const sim::Measurements&, const mjData*, double* torques) override {
      (void)torques;  // The rollout's torques start at zero and stay there.
    }
  };
  struct Stats final : rollout::Observer {
    StandStats stats;
    void Add(const sim::Simulation& sim, const sim::Measurements& m) {
      const double h = PelvisHeight(sim, m);
      stats.min_height = std::min(stats.min_height, h);
      stats.max_height_error = std::max(stats.max_height_error, std::abs(h - sim.description().nominal_height));
      stats.max_tilt = std::max({stats.max_tilt, std::abs(m.rpy[0]), std::abs(m.rpy[1])});
    }
    void OnTick(rollout::Rollout& run) override { Add(run.sim(), run.measured()); }
    void OnEnd(rollout::Rollout& run) override {
      if (run.end() == rollout::End::kUnstable) {
        stats.unstable = true;
      } else {
        Add(run.sim(), run.sim().Measure());
      }
    }
  } watch;
  control::StandingController balance(sim.model(), sim.index(), sim.description(),
                                      control::StandSpecOf(sim.description()));
  ZeroTorques zero;
  rollout::Rollout run(sim, zero_torques ? static_cast<control::Controller&>(zero) : balance);
  run.AddObserver(&watch);
  run.Start(std::lround(seconds / sim.model()->opt.timestep));
  run.Run();
  return watch.stats;
}

}  // namespace cascade::test
