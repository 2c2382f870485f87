#include "cascade/control/cascade_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cascade/control/motion_policy.h"

namespace cascade::control {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

robot::Side Other(robot::Side s) { return s == robot::kRight ? robot::kLeft : robot::kRight; }

}  // namespace

CascadeController::CascadeController(const mjModel* model, const robot::RobotIndex& index,
                                     const robot::RobotDescription& description, const RegulatorSpec& regulation,
                                     const policy::Policy& policy)
    : index_(index),
      desc_(description),
      policy_(policy),
      plan_(index),
      regulator_(model, index, description, regulation),
      average_(std::max(1, static_cast<int>(std::lround(description.step_duration / model->opt.timestep)))),
      regulator_average_(std::max(
          1, static_cast<int>(
                 std::lround((regulation.velocity_window > 0 ? regulation.velocity_window : description.step_duration) /
                             model->opt.timestep)))),
      velocity_steps_(static_cast<int>(regulation.velocity_steps)),
      steps_average_(velocity_steps_) {
  min_phase_ = desc_.gait.min_phase;
  const mjModel* m = model;
  dt_ = m->opt.timestep;
  features_.assign(FeatureCount(desc_.planar), 0.0);
  action_.assign(policy_.output_count(), 0.0);
  scratch_.assign(policy_.ScratchSize(), 0.0);
  posture_.resize(m->nu);
  const double* key = m->key_qpos + static_cast<size_t>(index_.stand_key) * m->nq;
  for (int a = 0; a < m->nu; ++a) posture_[a] = key[index_.actuators[a].qpos];
  for (size_t i = 0; i < index_.locked_actuators.size(); ++i) posture_[index_.locked_actuators[i]] = index_.locked_angles[i];
  q_ref_.assign(m->nu, kNaN);
  step_start_qpos_.assign(static_cast<size_t>(m->nq), 0.0);
  qd_ref_.assign(m->nu, 0.0);
  planned_of_actuator_.assign(m->nu, -1);
}

void CascadeController::SetCommand(const VelocityCommand& command) {
  target_ = command;
  command_.heading = command.heading;
  if (desc_.gait.command_acceleration <= 0) command_ = command;
}

void CascadeController::SetPolicyParameters(const double* params) { SetParameters(params, &policy_); }

void CascadeController::Reset(const Measurements& m) {
  status_ = ControllerStatus{};
  regulator_.Reset();
  average_.Reset(m.base_velocity_heading[0], m.base_velocity_heading[1]);
  regulator_average_.Reset(m.base_velocity_heading[0], m.base_velocity_heading[1]);
  steps_average_.Reset(m.base_velocity_heading[0], m.base_velocity_heading[1]);
  feature_vbar_x_ = average_.mean_x();
  feature_vbar_y_ = average_.mean_y();
  status_.velocity.vbar_x = regulator_average_.mean_x();
  status_.velocity.vbar_y = regulator_average_.mean_y();
  status_.velocity.last_x = status_.velocity.vbar_x;
  status_.velocity.last_y = status_.velocity.vbar_y;
  status_.step_average_x = m.base_velocity_heading[0];
  status_.step_average_y = m.base_velocity_heading[1];
  step_sum_x_ = step_sum_y_ = 0;
  step_ticks_ = 0;
  if (desc_.gait.command_acceleration > 0) {
    // The ramp starts from the velocity the robot has: zero from a standing state.
    command_ = {m.base_velocity_heading[0], m.base_velocity_heading[1], target_.heading};
  } else {
    command_ = target_;
  }
  StartStep(m, robot::kRight);
}

void CascadeController::StartStep(const Measurements& m, robot::Side stance) {
  status_.stance = stance;
  status_.switched = true;
  status_.last_step_duration = m.time - step_start_;
  step_start_ = m.time;
  // The new swing foot carried weight until now.
  touchdown_time_ = m.time;
  swing_loaded_ = true;
  swing_lifted_ = false;
  ++status_.steps;
  // G: the features of the step that just ended; the left stance sees the mirror image.
  BuildFeatures(desc_.planar, command_, feature_vbar_x_, feature_vbar_y_, features_.data());
  if (stance == robot::kLeft) MirrorFeatures(desc_.planar, features_.data());
  ++status_.policy_queries;
  if (external_actions_) {
    // The step's plan comes from SetStepAction; it starts from these angles.
    std::copy(m.qpos.begin(), m.qpos.end(), step_start_qpos_.begin());
    awaiting_action_ = true;
    return;
  }
  // pi_y: once per step.
  policy_.Evaluate(features_.data(), action_.data(), scratch_.data());
  PlanStep(stance, m.qpos.data());
}

void CascadeController::PlanStep(robot::Side stance, const double* qpos) {
  plan_.Decode(action_.data(), stance, qpos);
  std::fill(planned_of_actuator_.begin(), planned_of_actuator_.end(), -1);
  for (size_t i = 0; i < plan_.size(); ++i) {
    const int a = plan_.joint(i).joint.actuator;
    if (a >= 0) planned_of_actuator_[a] = static_cast<int>(i);
  }
}

void CascadeController::SetStepAction(const double* action) {
  std::copy(action, action + action_.size(), action_.begin());
  PlanStep(status_.stance, step_start_qpos_.data());
  awaiting_action_ = false;
}

void CascadeController::Compute(const Measurements& m, double* torques) {
  status_.switched = false;
  if (desc_.gait.command_acceleration > 0) {
    const double limit = desc_.gait.command_acceleration * dt_;
    command_.vx += std::clamp(target_.vx - command_.vx, -limit, limit);
    command_.vy += std::clamp(target_.vy - command_.vy, -limit, limit);
  }
  VelocityState& v = status_.velocity;
  if (velocity_steps_ == 0) {
    // Per-step average velocity in the heading frame (a sliding window of one T_step).
    average_.Add(m.base_velocity_heading[0], m.base_velocity_heading[1]);
    regulator_average_.Add(m.base_velocity_heading[0], m.base_velocity_heading[1]);
    feature_vbar_x_ = average_.mean_x();
    feature_vbar_y_ = average_.mean_y();
    v.vbar_x = regulator_average_.mean_x();
    v.vbar_y = regulator_average_.mean_y();
  }
  step_sum_x_ += m.base_velocity_heading[0];
  step_sum_y_ += m.base_velocity_heading[1];
  ++step_ticks_;

  // Stance switching on the swing foot's ground reaction, guarded by a minimum phase.
  const double t_step = desc_.step_duration;
  double tau = (m.time - step_start_) / t_step;
  const robot::Side swing = Other(status_.stance);
  const bool loaded = m.foot[swing].grf[2] >= desc_.gait.grf_threshold;
  const bool landed = tau >= min_phase_ && loaded;
  if (landed || tau >= desc_.gait.max_phase) {
    status_.last_step_end = !landed ? StepEnd::kMaxPhase : swing_loaded_ ? StepEnd::kMinPhase : StepEnd::kGround;
    status_.last_step_lifted = swing_lifted_ || !loaded;
    status_.last_step_guard_hold = status_.last_step_end == StepEnd::kMinPhase ? m.time - touchdown_time_ : 0.0;
    if (velocity_steps_ > 0) {
      // The steps' average moves once per step: v^ls is the value it replaces.
      v.last_x = v.vbar_x;
      v.last_y = v.vbar_y;
      steps_average_.AddStep(step_sum_x_, step_sum_y_, step_ticks_);
      v.vbar_x = feature_vbar_x_ = steps_average_.mean_x();
      v.vbar_y = feature_vbar_y_ = steps_average_.mean_y();
      regulator_.EndStep(v, command_);
    } else {
      regulator_.EndStep(v, command_);
      v.last_x = v.vbar_x;
      v.last_y = v.vbar_y;
    }
    status_.last_step_ticks = std::max(step_ticks_, 1L);
    const double ticks = static_cast<double>(status_.last_step_ticks);
    status_.step_average_x = step_sum_x_ / ticks;
    status_.step_average_y = step_sum_y_ / ticks;
    step_sum_x_ = step_sum_y_ = 0;
    step_ticks_ = 0;
    StartStep(m, swing);
    if (awaiting_action_) return;  // ResumeTick finishes this tick once the step's plan is given.
    tau = 0;
  } else {
    if (loaded && !swing_loaded_) touchdown_time_ = m.time;
    swing_loaded_ = loaded;
    swing_lifted_ = swing_lifted_ || !loaded;
  }
  Track(m, tau, torques);
}

void CascadeController::Track(const Measurements& m, double tau, double* torques) {
  const double t_step = desc_.step_duration;
  const VelocityState& v = status_.velocity;
  status_.phase = tau;
  const robot::Side stance = status_.stance;
  const robot::Side sw = Other(stance);

  Regulation& r = status_.regulation;
  regulator_.Compute(m, stance, tau, v, command_, &r);

  // References: planned joints from the Bezier plan; everything else holds its posture.
  const int nu = static_cast<int>(index_.actuators.size());
  for (int a = 0; a < nu; ++a) {
    const int p = planned_of_actuator_[a];
    if (p >= 0) {
      plan_.Reference(static_cast<size_t>(p), tau, t_step, &q_ref_[a], &qd_ref_[a]);
    } else {
      q_ref_[a] = posture_[a];
      qd_ref_[a] = 0;
    }
  }
  // (20): q_reg = q_d + A delta_q.
  const robot::SideIndex& si_sw = index_.side[sw];
  const robot::SideIndex& si_st = index_.side[stance];
  auto offset = [&](const robot::JointIndex& j, double delta) {
    if (j.actuator >= 0) q_ref_[j.actuator] += delta;
  };
  auto target = [&](const robot::JointIndex& j, double value) {
    if (j.actuator >= 0) {
      q_ref_[j.actuator] = value;
      qd_ref_[j.actuator] = 0;
    }
  };
  offset(si_sw.hip_roll, r.delta[kSwingHipRoll]);
  offset(si_sw.hip_pitch, r.delta[kSwingHipPitch]);
  offset(si_sw.hip_yaw, r.delta[kSwingHipYaw]);
  if (regulator_.gains().swing_foot) {
    target(si_sw.toe_pitch, r.delta[kSwingToePitch]);
    target(si_sw.toe_roll, r.delta[kSwingToeRoll]);
  }
  // The stance toe follows the ground (its own position) plus the stance regulation: the
  // narrow foot is left unactuated in pitch, as in the paper's single support.
  if (si_st.toe_pitch.actuator >= 0 && planned_of_actuator_[si_st.toe_pitch.actuator] < 0) {
    target(si_st.toe_pitch, m.qpos[si_st.toe_pitch.qpos] + r.delta[kStanceToePitch]);
  }
  if (si_st.toe_roll.actuator >= 0 && planned_of_actuator_[si_st.toe_roll.actuator] < 0) {
    target(si_st.toe_roll, m.qpos[si_st.toe_roll.qpos] + r.delta[kStanceToeRoll]);
  }

  // (21): joint PD on every tracked joint.
  for (int a = 0; a < nu; ++a) {
    const robot::ActuatorIndex& ai = index_.actuators[a];
    torques[a] = ai.kp * (q_ref_[a] - m.qpos[ai.qpos]) + ai.kd * (qd_ref_[a] - m.qvel[ai.dof]);
  }
  // IV-B: the stance hip roll and pitch hold the torso upright by torque. A joint the
  // policy also plans (Rabbit's stance hip) keeps its PD and gets the torque on top.
  if (regulator_.gains().torso) {
    auto torso = [&](const robot::JointIndex& j, double u) {
      if (j.actuator < 0) return;
      if (planned_of_actuator_[j.actuator] < 0) {
        torques[j.actuator] = u;
        q_ref_[j.actuator] = kNaN;
      } else {
        torques[j.actuator] += u;
      }
    };
    torso(si_st.hip_roll, r.torso_roll_torque);
    torso(si_st.hip_pitch, r.torso_pitch_torque);
  }
  // (5): admissible torques.
  for (int a = 0; a < nu; ++a) {
    const double limit = index_.actuators[a].torque_limit;
    torques[a] = std::clamp(torques[a], -limit, limit);
  }
}

}  // namespace cascade::control
