// The joint trajectories of one walking step (III-C): Bezier polynomials whose
// coefficients come from the motion policy's action, with impact invariance
// (alpha[0] = measured position at the switch), continuity (alpha[M] = alpha^L[0], i.e.
// the mirror joint's measured position with its mirror sign) and gait symmetry
// (alpha^L = T alpha^R).
#pragma once

#include <vector>

#include "cascade/control/bezier.h"
#include "cascade/robot/robot_model.h"

namespace cascade::control {

/// One planned joint during the current step.
struct PlannedJoint {
  robot::GaitRole role;
  robot::JointIndex joint;   ///< The joint that plays the role this step.
  robot::JointIndex mirror;  ///< The joint of the mirror role (stance <-> swing) this step.
  double sign = 1;           ///< Mirror sign of the role's joint pair.
  BezierCoefficients alpha{};
};

/// The symmetry map T of (12) for the planned joints, N x N row-major: alpha^L = T alpha^R.
/// In role coordinates (the policy plans "swing knee", not "left knee") T is the diagonal
/// of mirror signs: swapping legs is the change of roles, and roll and yaw flip sign.
std::vector<double> SymmetryMatrix(const robot::RobotIndex& index);

class StepPlan {
 public:
  explicit StepPlan(const robot::RobotIndex& index);

  /// Decodes `action` (N x 4 right-stance coefficients, the action layout of
  /// motion_policy.h) for a step whose stance leg is `stance`, with `qpos` measured at the
  /// switch. Allocation-free.
  void Decode(const double* action, robot::Side stance, const double* qpos);

  /// Reference position and velocity of planned joint i at phase tau.
  void Reference(size_t i, double tau, double step_duration, double* q, double* qd) const;

  size_t size() const { return joints_.size(); }
  const PlannedJoint& joint(size_t i) const { return joints_[i]; }
  robot::Side stance() const { return stance_; }

 private:
  const robot::RobotIndex& index_;
  std::vector<PlannedJoint> joints_;
  robot::Side stance_ = robot::kRight;
};

}  // namespace cascade::control
