// The pool of balanced initial states (the episodes' starts, V-C): made by standing rollouts
// of the balance controller from varied targets, each state checked to be balanced, saved
// as JSON. It simulates, so it lives above control/ with the rollout.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cascade/sim/simulation.h"

namespace cascade::rollout {

using sim::Simulation;
using sim::State;
using sim::World;

struct StatePool {
  std::string robot;
  int nq = 0;
  int nv = 0;
  std::vector<State> states;
};

/// How a pool is made.
struct PoolOptions {
  int count = 16;
  uint64_t seed = 1;
  double settle_seconds = 2.0;   ///< Balance time before a state is taken.
  double height_range = 0.02;    ///< Target base height varies by +-this (m).
  double com_range = 0.02;       ///< Target COM offset varies by +-this (m), each axis.
  double tilt_range = 0.04;      ///< Target roll/pitch varies by +-this (rad).
  double yaw_range = 0.3;        ///< Heading varies by +-this (rad).
};

/// Why a state is, or is not, balanced.
struct BalanceCheck {
  bool balanced = false;
  double max_speed = 0;      ///< Largest |qvel| of the base (m/s or rad/s).
  double com_margin = 0;     ///< Distance of the COM ground projection inside the support.
  std::string reason;        ///< Empty when balanced.
};

/// Checks that the simulation's current state is balanced: both feet on the ground, base
/// nearly still, COM over the support between the feet, upright.
BalanceCheck CheckBalanced(Simulation& sim);

/// Builds a pool with the standing controller. `progress` (may be empty) gets i, count.
bool BuildPool(const World& world, const PoolOptions& options, StatePool* pool, std::string* error,
               void (*progress)(int, int) = nullptr);

/// Saves atomically as JSON; loads with checks (robot, sizes, every number finite).
bool SavePool(const StatePool& pool, const std::string& path, std::string* error);
bool LoadPool(const std::string& path, StatePool* pool, std::string* error);

}  // namespace cascade::rollout
