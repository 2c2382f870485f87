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
};

}  // namespace cascade::control
