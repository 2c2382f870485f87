// The feedback regulator pi_m (IV): trajectory regulations (20)-(26) and the torso torque
// regulation (IV-B), with Table 7's gains from the robot description.
//
// Joint directions (which way a hip joint moves the foot forward or to the left, how a toe
// joint tilts the foot, how a hip torque turns the torso) are read off the model by
// forward kinematics at the standing keyframe, so the same code serves any robot and the
// paper's side signs S_y, S_theta fall out of the model.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <span>
#include <string>

#include "cascade/control/features.h"
#include "cascade/control/measurements.h"
#include "cascade/robot/robot_model.h"

namespace cascade::control {

/// Feedback regulator gains, Table 7 (and the IK offsets lambda_r, lambda_p): robot.toml's
/// [regulator] section, read by ReadRegulatorSpec.
struct RegulatorSpec {
  double kp_hip_roll_swing = 1;
  double kd_hip_roll_swing = 0.05;
  double kp_hip_pitch_swing = 0.6;
  double kd_hip_pitch_swing = 0.01;
  double kp_toe_pitch_stance = 0;
  double kp_toe_roll_stance = 0;
  double kp_torso_roll = 100;
  double kd_torso_roll = 20;
  double kp_torso_pitch = 100;
  double kd_torso_pitch = 20;
  double lambda_roll = 0;
  double lambda_pitch = 0;
  double ki_hip_pitch_swing = 0.05;  ///< PI term beta_x: gain on the summed velocity error.
  double ki_hip_roll_swing = 0.05;   ///< PI term beta_y.
  double beta_limit = 0.1;           ///< |beta| bound (rad), anti-windup.
  double torso_pitch = 0;            ///< Desired torso pitch q_theta^d (rad).
  /// Window (s) of the velocity average vbar that the regulations compare; 0 means one
  /// T_step, the per-step average of the paper. The policy's features use T_step (unless
  /// velocity_steps > 0).
  double velocity_window = 0;
  /// When > 0: vbar is instead the average over the last `velocity_steps` completed steps,
  /// held through the next step, for the regulations and the policy's features alike, and
  /// v^ls is the previous step's vbar. 0: the sliding window above. A whole number (read
  /// as a number so that --set robot_set.regulator.velocity_steps=1 reaches it).
  double velocity_steps = 0;
  // Each regulation can be switched off.
  bool foot_placement = true;  ///< delta_hr^sw, delta_hp^sw from the velocity errors.
  bool integral = true;        ///< beta_x, beta_y.
  bool heading = true;         ///< delta_hy^sw.
  bool swing_foot = true;      ///< xi_tp, xi_tr.
  bool stance_foot = true;     ///< delta_tp^st, delta_tr^st.
  bool torso = true;           ///< u_hr^st, u_hp^st.
  bool slope_estimate = true;  ///< gamma, sigma from the stance foot; flat ground assumed when off.
};

/// Reads [regulator] of the description's robot.toml (defaults for absent keys). On failure
/// returns false with "<file>: regulator.<key>: <problem>" and leaves `out` as it was.
bool ReadRegulatorSpec(const robot::RobotDescription& description, RegulatorSpec* out, std::string* error);
/// The same for a description whose sections were already read without error at load; a
/// bad section then is a caller's bug and aborts with the message.
RegulatorSpec RegulatorSpecOf(const robot::RobotDescription& description);

/// The regulation vector delta_q of (22), in joint space of the current step's legs:
///   [0] delta_hr^sw  swing hip roll offset (lateral foot placement, with beta_y)
///   [1] delta_hp^sw  swing hip pitch offset (longitudinal foot placement, with beta_x)
///   [2] delta_hy^sw  swing hip yaw offset (heading)
///   [3] xi_tp        swing toe pitch target (swing foot parallel to the ground)
///   [4] xi_tr        swing toe roll target
///   [5] delta_tp^st  stance toe pitch offset (speed tracking, Digit)
///   [6] delta_tr^st  stance toe roll offset
enum RegulationTerm { kSwingHipRoll, kSwingHipPitch, kSwingHipYaw, kSwingToePitch, kSwingToeRoll,
                      kStanceToePitch, kStanceToeRoll, kRegulationTerms };

struct Regulation {
  std::array<double, kRegulationTerms> delta{};
  double beta_x = 0, beta_y = 0;       ///< PI terms (rad), already inside delta[1], delta[0].
  double slope_pitch = 0;              ///< sigma: ground inclination along the heading (rad).
  double slope_roll = 0;               ///< gamma: ground inclination across (rad).
  double torso_roll_torque = 0;        ///< u_hr^st (N m) on the stance hip roll.
  double torso_pitch_torque = 0;       ///< u_hp^st (N m) on the stance hip pitch.
};

/// Velocities the regulator compares (heading frame, m/s).
struct VelocityState {
  double vbar_x = 0, vbar_y = 0;  ///< Average over the last T_step (or velocity_steps steps).
  double last_x = 0, last_y = 0;  ///< vbar at the end of the previous step (v^ls).
};

class FeedbackRegulator {
 public:
  /// Reads joint directions off `model` at the description's standing keyframe. Lifetime:
  /// holds references to `index` and to the gait of `d`, which must outlive it; `gains` is
  /// copied. A copy (part of a controller's snapshot) shares them; assignment is deleted.
  FeedbackRegulator(const mjModel* model, const robot::RobotIndex& index, const robot::RobotDescription& d,
                    const RegulatorSpec& gains);
  FeedbackRegulator(const FeedbackRegulator&) = default;
  FeedbackRegulator& operator=(const FeedbackRegulator&) = delete;

  /// Forgets the PI integral.
  void Reset();
  /// Adds a finished step's velocity error to the PI integral.
  void EndStep(const VelocityState& v, const VelocityCommand& command);

  /// Computes all terms for the current tick. tau is the step phase. Allocation-free.
  void Compute(const Measurements& m, robot::Side stance, double tau, const VelocityState& v,
               const VelocityCommand& command, Regulation* out) const;

  /// Direction signs and sensitivities read off the model (for tests and inspection).
  struct Directions {
    double hip_pitch_forward = 0;  ///< sign of d(foot x)/d(hip pitch), pelvis frame
    double hip_roll_left = 0;      ///< sign of d(foot y)/d(hip roll)
    double hip_yaw_left = 0;       ///< sign of d(foot yaw)/d(hip yaw)
    double toe_pitch = 0;          ///< d(foot pitch)/d(toe pitch)
    double toe_roll = 0;           ///< d(foot roll)/d(toe roll)
    double hip_roll_tilt = 0;      ///< d(foot roll relative to pelvis)/d(hip roll)
    double hip_pitch_tilt = 0;     ///< d(foot pitch relative to pelvis)/d(hip pitch)
  };
  const Directions& directions(robot::Side side) const { return dir_[side]; }

  /// Pitch and roll of a foot relative to its flat standing orientation, in its heading
  /// frame, from the IMU orientation (measured roll/pitch/yaw) and forward kinematics.
  void FootTilt(const Measurements& m, robot::Side side, double* pitch, double* roll) const;

  const RegulatorSpec& gains() const { return gains_; }

  /// What one tick's regulations read, computed once per Compute.
  struct Tick {
    const Measurements& m;
    const VelocityCommand& command;
    robot::Side stance, swing;
    double ramp;       ///< tau / smoothing_phase, clamped to [0, 1].
    double ex, ex_ls;  ///< vbar_x - v_x^d, vbar_x - v_x^ls.
    double ey, ey_ls;
  };
  // One regulation each, in the order Regulations() applies them.
  void ApplyIntegral(const Tick& t, Regulation* r) const;
  void ApplyFootPlacement(const Tick& t, Regulation* r) const;
  void ApplyHeading(const Tick& t, Regulation* r) const;
  void ApplySlopeEstimate(const Tick& t, Regulation* r) const;
  void ApplySwingFoot(const Tick& t, Regulation* r) const;
  void ApplyStanceFoot(const Tick& t, Regulation* r) const;
  void ApplyTorso(const Tick& t, Regulation* r) const;

 private:
  const robot::RobotIndex& index_;
  RegulatorSpec gains_;
  const robot::GaitSpec& gait_;
  std::array<Directions, 2> dir_{};
  std::array<std::array<double, 9>, 2> foot_rel_nominal_{};  // Foot in base frame at the keyframe.
  double integral_x_ = 0, integral_y_ = 0;
};

/// One regulation: its name (its switch under [regulator] in robot.toml and the word
/// `cascade run --disable` takes), its flag in RegulatorSpec, what it regulates, and the
/// terms it adds to a tick's Regulation.
struct RegulationEntry {
  const char* name;
  bool RegulatorSpec::*enabled;
  const char* what;
  void (FeedbackRegulator::*apply)(const FeedbackRegulator::Tick&, Regulation*) const;
};

/// Every regulation, in the order Compute applies the enabled ones (the integral before
/// the foot placement that adds it; the slope estimate before the swing foot that uses
/// it): the one list robot.toml's switches, `--disable` and its help come from.
std::span<const RegulationEntry> Regulations();

}  // namespace cascade::control
