// What a rollout drives: anything that turns one tick's measurements into one torque per
// actuator. The cascade controller reads only the measurements; the standing balance
// controller is model-based and also reads the model's state (its feet's Jacobians).
#pragma once

#include <mujoco/mujoco.h>

#include "cascade/control/measurements.h"

namespace cascade::control {

class Controller {
 public:
  virtual ~Controller() = default;
  /// One control tick: joint-side torques, one per actuator (MuJoCo order), from `m` and,
  /// for a model-based controller, `state` (the mjData of the model it was built for).
  virtual void ComputeTick(const Measurements& m, const mjData* state, double* torques) = 0;

  /// True when the last ComputeTick stopped short of its torques to wait for a decision from
  /// outside (the step-level MDP: the next step's plan). The rollout then pauses inside the
  /// tick and finishes it with ResumeTick once the decision is given.
  virtual bool AwaitingDecision() const { return false; }
  /// Finishes the tick ComputeTick paused, with the same measurements.
  virtual void ResumeTick(const Measurements& m, const mjData* state, double* torques) {
    (void)m, (void)state, (void)torques;
  }
};

}  // namespace cascade::control
