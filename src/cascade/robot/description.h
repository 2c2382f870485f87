// A robot description: what every layer needs to know about a biped beyond its MJCF (its
// joints, feet, actuators, gait, policy ranges), read from `robot.toml` beside the model.
// Plain structs with defaults; one visitor (VisitDescription) both reads and writes them,
// so the file format and the structs cannot drift apart. The sections that belong to one
// layer are that layer's: [regulator] and [stand] are read by control/ (RegulatorSpec,
// StandSpec), [reward] and [termination] by train/ (RewardSpec, TerminationSpec), each
// with its own field list from the description's parsed file; this layer knows only
// their names.
#pragma once

#include <array>
#include <initializer_list>
#include <map>
#include <string>
#include <vector>

#include "cascade/io/toml_document.h"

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
  /// Below this base height above the ground a run counts as fallen (m); 0 means
  /// 0.6 x nominal_height.
  double fall_height = 0;
  PolicySpec policy;
  GaitSpec gait;
  CommandSpec commands;

  /// The file as parsed, for the sections the upper layers read (kLayerSections); an
  /// override of one of their keys (`cascade run --disable`) is a Set on it.
  io::TomlDocument file;
  /// Folder the description was read from (not stored in the file).
  std::string folder;

  /// fall_height, or its default.
  double FallHeight() const { return fall_height > 0 ? fall_height : 0.6 * nominal_height; }
};

/// The sections of robot.toml that the upper layers own and read themselves; any other
/// unknown section or key is an error of ReadDescription.
inline constexpr std::initializer_list<const char*> kLayerSections = {"regulator", "stand", "reward", "termination"};

/// Reads `path` (a robot.toml). On failure returns false and sets `error` to one line:
/// "<file>: <key>: <problem>". Unknown keys are errors, so typos do not pass silently.
bool ReadDescription(const std::string& path, RobotDescription* out, std::string* error);

/// Parses description text; `name` is used in messages.
bool ParseDescription(const std::string& text, const std::string& name, RobotDescription* out,
                      std::string* error);

/// Sets numbers at dotted keys of the description's file ("gait.min_phase" -> 0.5, any
/// section, the upper layers' too) and reads the robot's own sections again, so the values
/// read like the file's own. On failure (an unknown key, a wrong type) returns false with
/// "<file>: <key>: <problem>" and leaves `description` as it was.
bool SetDescriptionValues(const std::map<std::string, double>& values, RobotDescription* description,
                          std::string* error);

/// Writes a description as TOML text (the same keys ReadDescription accepts).
std::string WriteDescription(const RobotDescription& description);

}  // namespace cascade::robot
