#include "cascade/control/step_plan.h"

#include "cascade/control/motion_policy.h"

namespace cascade::control {

std::vector<double> SymmetryMatrix(const robot::RobotIndex& index) {
  const size_t n = index.policy_roles.size();
  std::vector<double> t(n * n, 0.0);
  for (size_t i = 0; i < n; ++i) t[i * n + i] = index.mirror_sign[static_cast<int>(index.policy_roles[i].joint)];
  return t;
}

StepPlan::StepPlan(const robot::RobotIndex& index) : index_(index) {
  for (const robot::GaitRole& role : index.policy_roles) {
    PlannedJoint j;
    j.role = role;
    j.sign = index.mirror_sign[static_cast<int>(role.joint)];
    joints_.push_back(j);
  }
}

void StepPlan::Decode(const double* action, robot::Side stance, const double* qpos) {
  stance_ = stance;
  const robot::Side swing = stance == robot::kRight ? robot::kLeft : robot::kRight;
  // The policy plans the right-stance gait; the left stance applies T (the mirror signs).
  const bool mirrored = stance == robot::kLeft;
  for (size_t i = 0; i < joints_.size(); ++i) {
    PlannedJoint& j = joints_[i];
    const bool is_stance = j.role.leg == robot::LegRole::kStance;
    j.joint = index_.side[is_stance ? stance : swing].joint(j.role.joint);
    j.mirror = index_.side[is_stance ? swing : stance].joint(j.role.joint);
    j.alpha[0] = qpos[j.joint.qpos];
    for (int k = 1; k <= kFreeCoefficients; ++k) {
      const double a = action[i * kFreeCoefficients + (k - 1)];
      j.alpha[k] = mirrored ? j.sign * a : a;
    }
    j.alpha[kBezierOrder] = j.sign * qpos[j.mirror.qpos];
  }
}

void StepPlan::Reference(size_t i, double tau, double step_duration, double* q, double* qd) const {
  const BezierPoint p = EvaluateBezier(joints_[i].alpha, tau);
  *q = p.value;
  *qd = (tau >= 0 && tau <= 1) ? p.d_tau / step_duration : 0.0;
}

}  // namespace cascade::control
