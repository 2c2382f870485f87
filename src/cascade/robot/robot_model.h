// A robot ready to simulate: its description, its MJCF text, and the description's names
// resolved to MuJoCo indices (and checked) for one compiled model.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cascade/robot/description.h"

namespace cascade::robot {

enum Side { kLeft = 0, kRight = 1 };

/// Where one joint lives in a compiled model; -1 where absent.
struct JointIndex {
  int joint = -1;
  int qpos = -1;
  int dof = -1;
  int actuator = -1;  ///< Actuator that drives this joint, if any.
  bool present() const { return joint >= 0; }
};

/// A joint's role on its side of the robot.
enum class JointRole {
  kHipRoll, kHipYaw, kHipPitch, kKnee, kToePitch, kToeRoll,
  kShoulderRoll, kShoulderPitch, kShoulderYaw, kElbow,
};
inline constexpr int kJointRoleCount = 10;

/// Whether a leg supports the robot (stance) or swings during a walking step.
enum class LegRole { kStance, kSwing };

/// A role name such as "stance_knee" or "swing_hip_pitch": leg role plus joint role.
struct GaitRole {
  LegRole leg = LegRole::kStance;
  JointRole joint = JointRole::kKnee;
};

/// Parses "stance_<joint>" / "swing_<joint>"; false for anything else.
bool ParseGaitRole(const std::string& text, GaitRole* out);
/// The inverse of ParseGaitRole.
std::string GaitRoleName(const GaitRole& role);

/// Resolved joint roles and foot objects of one side.
struct SideIndex {
  JointIndex hip_roll, hip_yaw, hip_pitch, knee, toe_pitch, toe_roll;
  JointIndex shoulder_roll, shoulder_pitch, shoulder_yaw, elbow;
  /// The joint playing `role` on this side (absent when joint < 0).
  const JointIndex& joint(JointRole role) const;
  int foot_body = -1;
  int foot_site = -1;
  std::vector<int> foot_geoms;
  std::vector<int> leg_dofs;  ///< Every dof between the base and the foot body.
};

/// The joint roles as one table: a role's name (robot.toml's `[joints.left]` key and the
/// gait-role suffix), where the description names its joint and where the index keeps it.
/// Everything that walks the roles (parsing, resolving, the TOML visitor) reads this table,
/// so a new role is one enum value and one row.
struct JointRoleInfo {
  JointRole role;
  const char* name;
  std::string SideJoints::*joint_name;
  JointIndex SideIndex::*joint_index;
};
inline constexpr std::array<JointRoleInfo, kJointRoleCount> kJointRoles = {{
    {JointRole::kHipRoll, "hip_roll", &SideJoints::hip_roll, &SideIndex::hip_roll},
    {JointRole::kHipYaw, "hip_yaw", &SideJoints::hip_yaw, &SideIndex::hip_yaw},
    {JointRole::kHipPitch, "hip_pitch", &SideJoints::hip_pitch, &SideIndex::hip_pitch},
    {JointRole::kKnee, "knee", &SideJoints::knee, &SideIndex::knee},
    {JointRole::kToePitch, "toe_pitch", &SideJoints::toe_pitch, &SideIndex::toe_pitch},
    {JointRole::kToeRoll, "toe_roll", &SideJoints::toe_roll, &SideIndex::toe_roll},
    {JointRole::kShoulderRoll, "shoulder_roll", &SideJoints::shoulder_roll, &SideIndex::shoulder_roll},
    {JointRole::kShoulderPitch, "shoulder_pitch", &SideJoints::shoulder_pitch, &SideIndex::shoulder_pitch},
    {JointRole::kShoulderYaw, "shoulder_yaw", &SideJoints::shoulder_yaw, &SideIndex::shoulder_yaw},
    {JointRole::kElbow, "elbow", &SideJoints::elbow, &SideIndex::elbow},
}};
static_assert([] {
  for (int i = 0; i < kJointRoleCount; ++i) {
    if (static_cast<int>(kJointRoles[static_cast<size_t>(i)].role) != i) return false;
  }
  return true;
}(), "kJointRoles must list the roles in JointRole order");

inline const JointIndex& SideIndex::joint(JointRole role) const {
  return this->*kJointRoles[static_cast<size_t>(role)].joint_index;
}

/// Per actuator: the joint it drives, its gear and the description's limits and gains.
struct ActuatorIndex {
  std::string name;
  int joint = -1;
  int qpos = -1;
  int dof = -1;
  double gear = 1;
  double torque_limit = 0;  ///< Joint side.
  double kp = 0;
  double kd = 0;
};

/// A passive dof that moves as ratio x the driver dof (rigid-loop approximation).
struct CouplingIndex {
  int dof = -1;
  int driver_dof = -1;
  double ratio = 0;
};

/// All indices the controller and simulation use, for one compiled model.
struct RobotIndex {
  int base_body = -1;
  int imu_site = -1;
  int stand_key = -1;
  std::array<SideIndex, 2> side;
  std::vector<ActuatorIndex> actuators;  ///< In MuJoCo actuator order.
  std::vector<int> locked_actuators;     ///< Actuators of locked joints.
  std::vector<double> locked_angles;
  std::vector<CouplingIndex> couplings;
  /// Mirror sign of each joint role (q_right ~ sign x q_left), from the symmetry pairs.
  std::array<double, kJointRoleCount> mirror_sign{};
  /// Policy-planned joints, in description order, with their roles.
  std::vector<GaitRole> policy_roles;
  double total_mass = 0;
};

/// Resolves and validates `d` against `m`. `file` names the description in messages.
bool ResolveIndex(const RobotDescription& d, const mjModel* m, const std::string& file,
                  RobotIndex* out, std::string* error);

/// The physics step a robot's MJCF may set (s): LoadRobot refuses others.
inline constexpr double kMinTimestep = 1e-5;
inline constexpr double kMaxTimestep = 0.01;

/// A robot loaded from its folder: description plus MJCF (not yet compiled with terrain).
struct RobotAsset {
  RobotDescription description;
  std::string description_path;
  std::string model_path;
  std::string model_xml;     ///< The MJCF compiled: the file, plus the [stand_pose] keyframe if any.
  std::string model_source;  ///< The file as read (what a run folder copies).
  /// Values applied on top of robot.toml (LoadRobot's `set`): what another process needs,
  /// with description_path, to load the same robot.
  std::map<std::string, double> set;
};

/// Finds a robot by name (a folder under the model search path) or by path (a folder
/// holding robot.toml, or the .toml itself), reads the description and the MJCF, compiles
/// it once on flat ground and validates every name and number. One-line error on failure.
bool LoadRobot(const std::string& name_or_path, RobotAsset* out, std::string* error);
/// The same with `set` applied to the description (SetDescriptionValues) before the model
/// is compiled and every name and number checked: a variant of the robot, as a training
/// config's robot_set makes one.
bool LoadRobot(const std::string& name_or_path, const std::map<std::string, double>& set, RobotAsset* out,
               std::string* error);

/// The files an MJCF text names (meshes, skins and height fields under the compiler's
/// meshdir, textures under its texturedir, includes), as paths relative to the model's
/// folder, in order of appearance and each once. Absolute paths are left out: they name the
/// same file from anywhere.
std::vector<std::string> ModelAssetFiles(const std::string& model_xml);

/// The folders searched for robots by name: $CASCADE_MODELS, then the installed and the
/// source `models/` folders.
std::vector<std::string> ModelSearchPath();

/// Number of independent degrees of freedom as the paper counts them: nv minus the dofs
/// of loop-closing joints.
int IndependentDofs(const RobotDescription& d, const mjModel* m);

}  // namespace cascade::robot
