// A model-based standing balance controller for double support: joint PD holds the
// posture while a desired wrench on the robot (COM position and base height by PD, plus
// gravity; base orientation by PD) is shared between the two feet by weighted least
// squares and mapped to joint torques through the feet's Jacobians (tau = -J^T F).
#pragma once

#include <mujoco/mujoco.h>

#include <string>
#include <vector>

#include "cascade/control/controller.h"
#include "cascade/control/measurements.h"
#include "cascade/robot/robot_model.h"

namespace cascade::control {

/// Gains of the standing balance controller: robot.toml's [stand] section, read by ReadStandSpec.
struct StandSpec {
  double kp_com = 60;  ///< COM-over-feet feedback (1/s^2), through the ankles or hips.
  double kd_com = 12;
  double kp_torso = 200;  ///< Torso orientation PD on the hips (N m/rad).
  double kd_torso = 20;
  double kp_height = 40;  ///< Base height feedback (1/s^2).
  double kd_height = 10;
  double foot_moment_weight = 10;  ///< Cost of ankle moments against forces when sharing load.
  double posture_scale = 1;        ///< Scales the actuators' PD gains for the standing posture.
};

/// Reads [stand] of the description's robot.toml (defaults for absent keys). On failure
/// returns false with "<file>: stand.<key>: <problem>" and leaves `out` as it was.
bool ReadStandSpec(const robot::RobotDescription& description, StandSpec* out, std::string* error);
/// The same for a description whose sections were already read without error at load
/// (LoadRobot's callers that check the layers); a bad section then is a caller's bug and
/// aborts with the message.
StandSpec StandSpecOf(const robot::RobotDescription& description);

/// What to hold. Offsets are in the heading frame relative to the feet midpoint.
struct StandTarget {
  double height_offset = 0;  ///< Base height above its nominal stance height (m).
  double com_forward = 0; ///< COM offset ahead of the feet midpoint (m).
  double com_left = 0;    ///< COM offset to the left (m).
  double roll = 0;        ///< Base roll and pitch targets (rad).
  double pitch = 0;
  double yaw = 0;         ///< Heading to hold (rad).
};

class StandingController final : public Controller {
 public:
  /// Takes gains, posture (the stand keyframe) and indices from the robot: `model` is the
  /// compiled model whose state ComputeTick is given (a simulation's model); `gains` are
  /// copied. Lifetime: holds `model`, `index` and `description` by reference; they must
  /// outlive the controller.
  StandingController(const mjModel* model, const robot::RobotIndex& index, const robot::RobotDescription& description,
                     const StandSpec& gains);
  ~StandingController() override = default;
  StandingController(const StandingController&) = delete;
  StandingController& operator=(const StandingController&) = delete;

  void SetTarget(const StandTarget& target) { target_ = target; }
  const StandTarget& target() const { return target_; }

  /// Computes joint-side torques (one per actuator, MuJoCo order). Allocation-free.
  void Compute(const mjModel* m, const mjData* d, const Measurements& meas, double* torques);
  void ComputeTick(const Measurements& meas, const mjData* state, double* torques) override {
    Compute(model_, state, meas, torques);
  }

 private:
  const mjModel* model_;
  const robot::RobotIndex& index_;
  const robot::RobotDescription& desc_;
  StandSpec gains_;
  StandTarget target_;
  std::vector<double> posture_;  // Target joint angle per actuator.
  std::vector<double> jacp_, jacr_;
  bool point_feet_ = false;
  bool planar_ = false;
  double ground_offset_ = 0;  // Base height minus feet height at the keyframe.
};

}  // namespace cascade::control
