// The reward (13) with its nine terms, and the early termination (27).
#pragma once

#include <array>
#include <string>

#include "cascade/robot/description.h"

namespace cascade::train {

/// Weights and coefficients of the reward (13), Table 4: robot.toml's [reward] section,
/// read by ReadRewardSpec. weights order:
/// [r_vx, r_vy, r_h, r_u, r_CoM, r_ang, r_angvel, r_fd, r_stf].
struct RewardSpec {
  double rho_v = 1e-3;
  double epsilon = 1e-5;
  double e_vx = 0.1;
  double e_vy = 0.2;
  double height = 0.91;  ///< q_z^d, desired pelvis height (m).
  double e_qz = 0.05;
  double rho_d = 0.01;
  double com_radius = 0.1;  ///< Radius of P about the feet midpoint (m).
  double feet_min = 0.2;    ///< Delta_f min (m).
  double feet_max = 0.4;    ///< Delta_f max (m).
  /// Not in the paper: 0 keeps (14)'s -rho_v / e^2 outside the band, which shrinks as the
  /// error grows, so it gives no pull toward the band; > 0 continues from the band edge's
  /// value with a penalty growing by this much per m/s of error beyond the band.
  double velocity_outside_slope = 0;
  /// Not in the paper: a penalty per simulation tick that the gait.min_phase guard held a
  /// step whose swing foot had already landed (or never lifted), charged when the step
  /// ends. 0 (the default) leaves (13) as it is; > 0 makes landing early cost return, so
  /// that the ground reaction, not the guard, ends the steps (issue 12 item 3).
  double guard_hold = 0;
  /// Not in the paper: a penalty per simulation tick that a step fell short of
  /// short_step_phase x T_step, charged when the step ends. 0 (the default) leaves (13) as
  /// it is; > 0 makes quick steps cost return, so that a gait whose steps the ground ends
  /// (a low gait.min_phase) is pulled toward T_step's pace (issue 12 item 3). The step in
  /// progress when an episode ends is not charged. short_step_phase must lie in
  /// (gait.min_phase, gait.max_phase] when short_step or long_step is on.
  double short_step = 0;
  double short_step_phase = 0.75;
  /// Not in the paper: a bonus per simulation tick of a step that lifted its swing foot and
  /// was not held standing, scaled by the step's duration as a fraction of
  /// short_step_phase x T_step (capped at 1), paid when the step ends. Where short_step
  /// makes a walk of quick steps cost more than a fall, this pays only walking, so a pull
  /// toward T_step's pace never makes falling early the better return. The step in
  /// progress when an episode ends is not paid. 0 (the default) leaves (13) as it is.
  double long_step = 0;
  /// Not in the paper's wording: when > 0, r_vx and r_vy compare the average velocity over
  /// the last `velocity_steps` completed steps (held through the next) instead of the
  /// regulations' running average. A running window shorter than a stride sees the lateral
  /// sway of every step as a tracking error that grows with the step's duration; whole
  /// steps do not. 0 (the default): the regulations' vbar. A whole number, 0 to 16.
  double velocity_steps = 0;
  std::array<double, 9> weights{0.8, 0.2, 0.1, 0.01, 0.1, 0.5, 0.5, 5, 0};
};

/// Early termination bounds (27): robot.toml's [termination] section, read by
/// ReadTerminationSpec. Angles in rad, rates in rad/s, heights in m.
struct TerminationSpec {
  double max_roll = 0.5;
  double max_pitch = 0.5;
  double max_yaw = 0.5;
  double max_roll_rate = 2;
  double max_pitch_rate = 2;
  double max_yaw_rate = 2;
  double min_height = 0.8;
  double max_height = 1.2;
  double feet_min = 0.2;
  double feet_max = 0.4;
};

/// Read [reward] and [termination] of the description's robot.toml (defaults for absent
/// keys) and check them against each other and the robot (the termination heights must
/// bracket robot.nominal_height). On failure return false with "<file>: <key>: <problem>"
/// and leave `out` as it was.
bool ReadRewardSpec(const robot::RobotDescription& description, RewardSpec* out, std::string* error);
bool ReadTerminationSpec(const robot::RobotDescription& description, TerminationSpec* out, std::string* error);
/// The same for a description whose sections were already read without error at load; a
/// bad section then is a caller's bug and aborts with the message.
RewardSpec RewardSpecOf(const robot::RobotDescription& description);
TerminationSpec TerminationSpecOf(const robot::RobotDescription& description);

/// Reward terms in the order of (13):
///   [0] r_vx  [1] r_vy  [2] r_h  [3] r_u  [4] r_CoM  [5] r_ang  [6] r_angvel  [7] r_fd  [8] r_stf
enum RewardTerm { kRewardVx, kRewardVy, kRewardHeight, kRewardTorque, kRewardCom, kRewardAngle,
                  kRewardAngularVelocity, kRewardFeetDistance, kRewardStanceFoot, kRewardTerms };
using RewardVector = std::array<double, kRewardTerms>;

/// Names of the reward terms in order (for logs).
const char* RewardTermName(int term);

/// What one reward evaluation needs, all measured at one simulation step.
struct RewardInputs {
  double vbar_x = 0, vbar_y = 0;   ///< Per-step average velocity, heading frame (m/s).
  double vx_cmd = 0, vy_cmd = 0;   ///< Commanded velocity (m/s).
  double height = 0;               ///< Pelvis height above the ground (m).
  double control_squared = 0;      ///< ||u||^2, each torque divided by its limit.
  double com_to_feet = 0;          ///< d: COM ground projection to the feet midpoint Q (m).
  double roll = 0, pitch = 0, yaw_error = 0;        ///< Torso angles (yaw against the command).
  double roll_rate = 0, pitch_rate = 0, yaw_rate = 0;
  double feet_distance = 0;        ///< Delta_f: horizontal distance between the feet (m).
  double stance_foot_speed2 = 0;   ///< ||v_stf||^2 + ||w_stf||^2.
};

/// The nine unweighted terms. Readings where the paper's text is ambiguous (stated once
/// here, and in the README):
///  - r_vx, r_vy use |vbar - v^d| in the sharp branch (the printed form omits the bars,
///    which would reward any negative error with 1);
///  - r_h inside the band is (q_z/q_z^d)^2 or (q_z^d/q_z)^2, which peaks at 1 at q_z^d (the
///    printed max{., 1} would make it the constant 1);
///  - r_CoM inside P is rho_d / max(d, rho_d), which is bounded by 1 (rho_d / d is unbounded
///    as d -> 0);
///  - r_u = -||u||^2 with each torque divided by its actuator's limit: with torques in N m
///    the term outweighed every other (about -0.3 per step for Cassie, more than the
///    velocity terms earn), so a longer walk scored lower than an early fall.
RewardVector RewardTerms(const RewardSpec& spec, const RewardInputs& in);

/// The weighted sum w^T r.
double WeightedReward(const RewardSpec& spec, const RewardVector& terms);

/// Why an episode ended early: the first bound of (27) violated, in the order checked.
enum class Termination { kNone, kHeight, kPitch, kPitchRate, kFeetDistance, kRoll, kYaw, kRollRate, kYawRate, kUnstable };
inline constexpr int kTerminationKinds = 10;
/// "height", "pitch", ..., "unstable" (the simulation diverged); "none" for kNone.
const char* TerminationName(Termination cause);

/// Early termination (27): the first violated bound, or kNone.
Termination TerminationCause(const TerminationSpec& spec, bool planar, const RewardInputs& in);
/// Only the posture bounds of (27): height, pitch and roll (a fall); kNone otherwise. The
/// gait search ends its episodes on these alone, so that a gait that steps but breaks a
/// rate or feet-distance bound still scores by how long it stays up.
Termination FallCause(const TerminationSpec& spec, bool planar, const RewardInputs& in);
inline bool Terminated(const TerminationSpec& spec, bool planar, const RewardInputs& in) {
  return TerminationCause(spec, planar, in) != Termination::kNone;
}

}  // namespace cascade::train
