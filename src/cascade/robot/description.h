// A robot description: everything the controller, trainer and evaluator need to know about
// a biped beyond its MJCF, read from `robot.toml` beside the model. Plain structs with
// defaults; one visitor (VisitDescription) both reads and writes them, so the file format
// and the structs cannot drift apart.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

namespace cascade::robot {

/// Joint roles on one side of the robot. An empty name means the robot lacks that joint.
struct SideJoints {
  std::string hip_roll;
  std::string hip_yaw;
  std::string hip_pitch;
  std::string knee;
  std::string toe_pitch;  ///< Ankle/toe pitch (Cassie's toe motor; Digit's foot pitch).
  std::string toe_roll;   ///< Ankle roll (Digit).
  std::string shoulder_roll;
  std::string shoulder_pitch;
  std::string shoulder_yaw;
  std::string elbow;
  std::string foot_body;  ///< Body whose frame is the foot's orientation.
  std::string foot_site;  ///< Site whose position is "the foot position" (sole centre).
  /// Collision geoms that make up the sole; empty: every collision geom of foot_body.
  std::vector<std::string> foot_geoms;
};

/// Limits and PD gains of one actuator, joint side (N m, N m/rad, N m s/rad).
struct ActuatorSpec {
  double torque_limit = 0;
  double kp = 0;
  double kd = 0;
};

/// One mirrored joint pair: q_right ~ sign * q_left in the mirrored gait.
struct MirrorPair {
  std::string left;
  std::string right;
  double sign = 1;
};

/// A passive joint that, with its loop taken as rigid, moves as ratio x its driver
/// (Cassie's and Digit's tarsus follows the knee through the achilles rod: ratio -1).
struct Coupling {
  std::string joint;
  std::string driver;
  double ratio = -1;
};

/// Weights and coefficients of the reward (13), Table 4. weights order:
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
  std::array<double, 9> weights{0.8, 0.2, 0.1, 0.01, 0.1, 0.5, 0.5, 5, 0};
};

/// One joint planned by the motion policy: a role ("stance_knee", "swing_hip_pitch", ...)
/// and the range (rad) that Bezier coefficients 1..M-1 may take in the right-stance gait
/// (stance = right leg, swing = left leg).
struct PolicyJointSpec {
  std::string role;
  double lo = 0;
  double hi = 0;
};

/// The motion policy pi_y: which joints it plans, and its network's hidden layers.
struct PolicySpec {
  std::vector<PolicyJointSpec> joints;
  std::vector<double> hidden{32, 32, 32, 32};  ///< Units per hidden layer.
};

/// Walking-step state machine (III-C): a step ends when the swing foot's estimated
/// vertical ground reaction exceeds grf_threshold, once tau >= min_phase.
struct GaitSpec {
  double grf_threshold = 100;  ///< N.
  double min_phase = 0.5;      ///< Minimum tau before a contact may end the step.
  double max_phase = 1.5;      ///< A step is ended at this tau whatever the contact.
  double smoothing_phase = 1.0;  ///< Regulations ramp in over tau in [0, smoothing_phase].
  /// The velocity command the controller follows moves toward the one it is given at most
  /// this fast (m/s^2, each axis); 0 means it jumps at once. A jump of v^d from standing
  /// makes the foot-placement regulation (Table 7 gains) throw the first swing foot far
  /// sideways or ahead; a joystick-like ramp avoids that.
  double command_acceleration = 0;
};

/// The velocity commands the robot is meant to follow (m/s, heading frame). Training
/// draws its episodes' commands from these ranges unless its config sets them
/// (train::RobotTrainDefaults); empty means the training defaults (v_x -0.35..0.65,
/// v_y -0.25..0.25: a little beyond the report's grid). A robot that only walks forward
/// (Rabbit) says so here rather than in every training command.
struct CommandSpec {
  std::vector<double> vx;  ///< [min, max], or empty.
  std::vector<double> vy;  ///< [min, max], or empty (a planar robot ignores v_y).
};

/// Feedback regulator gains, Table 7 (and the IK offsets lambda_r, lambda_p).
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
  /// T_step, the per-step average of the paper. The policy's features always use T_step.
  double velocity_window = 0;
  // Each regulation can be switched off.
  bool foot_placement = true;  ///< delta_hr^sw, delta_hp^sw from the velocity errors.
  bool integral = true;        ///< beta_x, beta_y.
  bool heading = true;         ///< delta_hy^sw.
  bool swing_foot = true;      ///< xi_tp, xi_tr.
  bool stance_foot = true;     ///< delta_tp^st, delta_tr^st.
  bool torso = true;           ///< u_hr^st, u_hp^st.
  bool slope_estimate = true;  ///< gamma, sigma from the stance foot; flat ground assumed when off.
};

/// One regulation's switch: its name (its key under [regulator] in robot.toml and the word
/// `cascade run --disable` takes), its flag in RegulatorSpec, and what it regulates.
struct RegulationSwitch {
  const char* name;
  bool RegulatorSpec::*enabled;
  const char* what;
};

/// Every regulation that can be switched off: the one list robot.toml's keys, `--disable`
/// and its help come from.
inline constexpr RegulationSwitch kRegulationSwitches[] = {
    {"foot_placement", &RegulatorSpec::foot_placement, "swing hip roll and pitch from the velocity errors"},
    {"integral", &RegulatorSpec::integral, "the PI terms beta_x, beta_y"},
    {"heading", &RegulatorSpec::heading, "swing hip yaw toward the commanded heading"},
    {"swing_foot", &RegulatorSpec::swing_foot, "swing toe pitch and roll to the ground slope"},
    {"stance_foot", &RegulatorSpec::stance_foot, "stance toe pitch and roll offsets"},
    {"torso", &RegulatorSpec::torso, "stance hip roll and pitch torques that hold the torso"},
    {"slope_estimate", &RegulatorSpec::slope_estimate, "the ground slope estimated from the stance foot"},
};

/// Early termination bounds (27). Angles in rad, rates in rad/s, heights in m.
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

/// Gains of the model-based standing balance controller (see control/balance.h).
struct StandSpec {
  double kp_com = 60;       ///< COM-over-feet feedback (1/s^2), through the ankles or hips.
  double kd_com = 12;
  double kp_torso = 200;    ///< Torso orientation PD on the hips (N m/rad).
  double kd_torso = 20;
  double kp_height = 40;    ///< Base height feedback (1/s^2).
  double kd_height = 10;
  double foot_moment_weight = 10;  ///< Cost of ankle moments against forces when sharing load.
  double posture_scale = 1;  ///< Scales the actuators' PD gains for the standing posture.
};

/// The whole description of one robot.
struct RobotDescription {
  std::string name;
  std::string model_file = "robot.xml";  ///< Relative to the description's folder.
  bool planar = false;                   ///< Sagittal-plane robot (Rabbit): x components only.
  std::string base_body;                 ///< The floating base (pelvis/torso).
  std::string stand_keyframe = "stand";
  /// The standing pose, for a model without the keyframe: joint name -> angle (rad); the
  /// others keep their qpos0. LoadRobot adds it to the model as keyframe stand_keyframe,
  /// with the base upright and lowered until the lower foot site touches z = 0.
  std::map<std::string, double> stand_pose;
  /// Static world geoms of the model to leave out (vendor floors, stairs): they neither
  /// collide nor show. "*" drops every one. Each experiment builds its own ground.
  std::vector<std::string> drop_world_geoms;
  double nominal_height = 1.0;  ///< Base height when standing on flat ground (m).
  double step_duration = 0.4;   ///< T_step (s).
  std::string imu_site;
  SideJoints left;
  SideJoints right;
  std::vector<std::string> loop_joints;    ///< Loop-closing joints: not independent DoF.
  std::map<std::string, double> locked_joints;  ///< Joints held at fixed angles (rad).
  std::map<std::string, ActuatorSpec> actuators;  ///< Keyed by MJCF actuator name.
  std::vector<MirrorPair> symmetry;
  std::vector<Coupling> couplings;
  PolicySpec policy;
  GaitSpec gait;
  CommandSpec commands;
  RewardSpec reward;
  RegulatorSpec regulator;
  TerminationSpec termination;
  StandSpec stand;

  /// Folder the description was read from (not stored in the file).
  std::string folder;
};

/// Reads `path` (a robot.toml). On failure returns false and sets `error` to one line:
/// "<file>: <key>: <problem>". Unknown keys are errors, so typos do not pass silently.
bool ReadDescription(const std::string& path, RobotDescription* out, std::string* error);

/// Parses description text; `name` is used in messages.
bool ParseDescription(const std::string& text, const std::string& name, RobotDescription* out,
                      std::string* error);

/// Writes a description as TOML text (the same keys ReadDescription accepts).
std::string WriteDescription(const RobotDescription& description);

}  // namespace cascade::robot
