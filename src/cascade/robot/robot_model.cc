#include "cascade/robot/robot_model.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <utility>

#include "cascade/io/toml_fields.h"
#include "cascade/mj/handles.h"

#ifndef CASCADE_SOURCE_MODELS_DIR
#define CASCADE_SOURCE_MODELS_DIR ""
#endif

namespace cascade::robot {
namespace fs = std::filesystem;
namespace {

std::string Num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

bool ResolveJoint(const mjModel* m, const std::string& key, const std::string& name, JointIndex* out,
                  io::FileProblems* check) {
  if (name.empty()) return true;
  const int id = mj_name2id(m, mjOBJ_JOINT, name.c_str());
  if (id < 0) return check->Fail(key, "no joint named '" + name + "' in the model");
  if (m->jnt_type[id] != mjJNT_HINGE && m->jnt_type[id] != mjJNT_SLIDE) {
    return check->Fail(key, "joint '" + name + "' must be a hinge or slide joint");
  }
  out->joint = id;
  out->qpos = m->jnt_qposadr[id];
  out->dof = m->jnt_dofadr[id];
  for (int a = 0; a < m->nu; ++a) {
    if (m->actuator_trntype[a] == mjTRN_JOINT && m->actuator_trnid[2 * a] == id) out->actuator = a;
  }
  return true;
}

bool ResolveSide(const mjModel* m, const std::string& p, const SideJoints& s, int base_body, SideIndex* out,
                 io::FileProblems* check) {
  for (const JointRoleInfo& r : kJointRoles) {
    ResolveJoint(m, p + r.name, s.*r.joint_name, &(out->*r.joint_index), check);
  }
  if (!check->ok()) return false;
  if (!out->hip_pitch.present()) return check->Fail(p + "hip_pitch", "required");
  if (!out->knee.present()) return check->Fail(p + "knee", "required");

  out->foot_body = mj_name2id(m, mjOBJ_BODY, s.foot_body.c_str());
  if (s.foot_body.empty()) return check->Fail(p + "foot_body", "required");
  if (out->foot_body < 0) return check->Fail(p + "foot_body", "no body named '" + s.foot_body + "'");
  out->foot_site = mj_name2id(m, mjOBJ_SITE, s.foot_site.c_str());
  if (s.foot_site.empty()) return check->Fail(p + "foot_site", "required");
  if (out->foot_site < 0) return check->Fail(p + "foot_site", "no site named '" + s.foot_site + "'");
  if (s.foot_geoms.empty()) {
    // Unnamed: the foot body's own collision geoms (a vendor's MJCF seldom names them).
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_bodyid[g] == out->foot_body && (m->geom_contype[g] != 0 || m->geom_conaffinity[g] != 0)) {
        out->foot_geoms.push_back(g);
      }
    }
    if (out->foot_geoms.empty()) {
      return check->Fail(p + "foot_geoms", "not given, and body '" + s.foot_body +
                                               "' has no collision geom (contype or conaffinity not 0) to use");
    }
  }
  for (const std::string& g : s.foot_geoms) {
    const int id = mj_name2id(m, mjOBJ_GEOM, g.c_str());
    if (id < 0) return check->Fail(p + "foot_geoms", "no geom named '" + g + "'");
    if (m->geom_conaffinity[id] == 0 && m->geom_contype[id] == 0) {
      return check->Fail(p + "foot_geoms", "geom '" + g + "' has contype = conaffinity = 0: it never touches the ground");
    }
    out->foot_geoms.push_back(id);
  }
  // The leg's dofs: every dof on the path from the foot body up to (not including) the base.
  for (int b = out->foot_body; b != base_body; b = m->body_parentid[b]) {
    if (b == 0) return check->Fail(p + "foot_body", "'" + s.foot_body + "' is not below the base body");
    for (int j = m->body_jntadr[b]; j >= 0 && j < m->body_jntadr[b] + m->body_jntnum[b]; ++j) {
      for (int k = 0; k < (m->jnt_type[j] == mjJNT_BALL ? 3 : 1); ++k) {
        out->leg_dofs.push_back(m->jnt_dofadr[j] + k);
      }
    }
  }
  return true;
}

}  // namespace

bool ParseGaitRole(const std::string& text, GaitRole* out) {
  std::string rest;
  if (text.rfind("stance_", 0) == 0) {
    out->leg = LegRole::kStance;
    rest = text.substr(7);
  } else if (text.rfind("swing_", 0) == 0) {
    out->leg = LegRole::kSwing;
    rest = text.substr(6);
  } else {
    return false;
  }
  for (const JointRoleInfo& r : kJointRoles) {
    if (rest == r.name) {
      out->joint = r.role;
      return true;
    }
  }
  return false;
}

std::string GaitRoleName(const GaitRole& role) {
  return std::string(role.leg == LegRole::kStance ? "stance_" : "swing_") +
         kJointRoles[static_cast<size_t>(role.joint)].name;
}

bool ResolveIndex(const RobotDescription& d, const mjModel* m, const std::string& file,
                  RobotIndex* out, std::string* error) {
  io::FileProblems check(file);
  RobotIndex index;
  if (d.name.empty()) check.Fail("robot.name", "required");
  index.base_body = mj_name2id(m, mjOBJ_BODY, d.base_body.c_str());
  if (check.ok() && index.base_body <= 0) {
    check.Fail("robot.base_body", "no body named '" + d.base_body + "' in the model");
  }
  if (check.ok() && m->body_parentid[index.base_body] != 0) {
    check.Fail("robot.base_body", "'" + d.base_body + "' must be a child of the world body");
  }
  if (check.ok() && !d.imu_site.empty()) {
    index.imu_site = mj_name2id(m, mjOBJ_SITE, d.imu_site.c_str());
    if (index.imu_site < 0) check.Fail("robot.imu_site", "no site named '" + d.imu_site + "'");
  }
  if (check.ok()) {
    index.stand_key = mj_name2id(m, mjOBJ_KEY, d.stand_keyframe.c_str());
    if (index.stand_key < 0) {
      check.Fail("robot.stand_keyframe", "no keyframe named '" + d.stand_keyframe +
                                             "' (add it to the MJCF, or give the pose in robot.toml's [stand_pose])");
    }
  }
  if (check.ok() && !(d.nominal_height > 0 && d.nominal_height < 5)) {
    check.Fail("robot.nominal_height", "must be in (0, 5) m, got " + Num(d.nominal_height));
  }
  if (check.ok() && !(d.step_duration >= 0.1 && d.step_duration <= 2)) {
    check.Fail("robot.step_duration", "must be in [0.1, 2] s, got " + Num(d.step_duration));
  }
  if (check.ok()) ResolveSide(m, "joints.left.", d.left, index.base_body, &index.side[kLeft], &check);
  if (check.ok()) ResolveSide(m, "joints.right.", d.right, index.base_body, &index.side[kRight], &check);
  for (const std::string& j : d.loop_joints) {
    if (check.ok() && mj_name2id(m, mjOBJ_JOINT, j.c_str()) < 0) {
      check.Fail("robot.loop_joints", "no joint named '" + j + "'");
    }
  }

  // Actuators: the description lists every model actuator, each driving one joint.
  if (check.ok() && d.actuators.size() != static_cast<size_t>(m->nu)) {
    check.Fail("actuators", "the model has " + std::to_string(m->nu) + " actuators, the description lists " +
                                std::to_string(d.actuators.size()));
  }
  for (const auto& [name, spec] : d.actuators) {
    if (!check.ok()) break;
    const std::string key = "actuators." + name;
    const int a = mj_name2id(m, mjOBJ_ACTUATOR, name.c_str());
    if (a < 0) {
      check.Fail(key, "no actuator named '" + name + "' in the model");
      break;
    }
    if (m->actuator_trntype[a] != mjTRN_JOINT) {
      check.Fail(key, "must drive a joint directly");
      break;
    }
    const double gear = m->actuator_gear[6 * a];
    const double model_limit = m->actuator_ctrllimited[a]
                                   ? gear * std::max(std::abs(m->actuator_ctrlrange[2 * a]),
                                                     std::abs(m->actuator_ctrlrange[2 * a + 1]))
                                   : INFINITY;
    if (!(spec.torque_limit > 0)) {
      check.Fail(key + ".torque_limit", "must be positive, got " + Num(spec.torque_limit));
    } else if (spec.torque_limit > model_limit * (1 + 1e-6)) {
      check.Fail(key + ".torque_limit", Num(spec.torque_limit) + " N m exceeds the model's gear x ctrlrange = " +
                                            Num(model_limit) + " N m");
    } else if (!(spec.kp >= 0) || !(spec.kd >= 0)) {
      check.Fail(key, "kp and kd must be >= 0");
    }
  }
  if (check.ok()) {
    index.actuators.resize(m->nu);
    for (int a = 0; a < m->nu; ++a) {
      ActuatorIndex& ai = index.actuators[a];
      ai.name = mj_id2name(m, mjOBJ_ACTUATOR, a);
      ai.joint = m->actuator_trnid[2 * a];
      ai.qpos = m->jnt_qposadr[ai.joint];
      ai.dof = m->jnt_dofadr[ai.joint];
      ai.gear = m->actuator_gear[6 * a];
      const ActuatorSpec& spec = d.actuators.at(ai.name);
      ai.torque_limit = spec.torque_limit;
      ai.kp = spec.kp;
      ai.kd = spec.kd;
    }
  }
  for (const auto& [name, angle] : d.locked_joints) {
    if (!check.ok()) break;
    JointIndex j;
    ResolveJoint(m, "locked_joints." + name, name, &j, &check);
    if (check.ok() && j.actuator < 0) check.Fail("locked_joints." + name, "joint has no actuator to hold it");
    if (check.ok()) {
      index.locked_actuators.push_back(j.actuator);
      index.locked_angles.push_back(angle);
    }
  }

  for (size_t i = 0; i < d.couplings.size() && check.ok(); ++i) {
    const Coupling& c = d.couplings[i];
    const std::string key = "coupling[" + std::to_string(i) + "]";
    JointIndex passive, driver;
    ResolveJoint(m, key + ".joint", c.joint, &passive, &check);
    ResolveJoint(m, key + ".driver", c.driver, &driver, &check);
    if (check.ok() && (!passive.present() || !driver.present())) check.Fail(key, "joint and driver are required");
    if (check.ok() && driver.actuator < 0) check.Fail(key + ".driver", "'" + c.driver + "' has no actuator");
    if (check.ok() && !(std::abs(c.ratio) > 0 && std::abs(c.ratio) < 10)) {
      check.Fail(key + ".ratio", "must be non-zero with |ratio| < 10, got " + Num(c.ratio));
    }
    if (check.ok()) index.couplings.push_back({passive.dof, driver.dof, c.ratio});
  }

  // Symmetry: each pair names two joints; each joint at most once; sign is +1 or -1.
  std::set<std::string> seen;
  for (size_t i = 0; i < d.symmetry.size() && check.ok(); ++i) {
    const MirrorPair& p = d.symmetry[i];
    const std::string key = "symmetry[" + std::to_string(i) + "]";
    for (const std::string& j : {p.left, p.right}) {
      if (mj_name2id(m, mjOBJ_JOINT, j.c_str()) < 0) {
        check.Fail(key, "no joint named '" + j + "'");
        break;
      }
      if (!seen.insert(j).second) {
        check.Fail(key, "joint '" + j + "' appears in more than one pair");
        break;
      }
    }
    if (check.ok() && p.sign != 1 && p.sign != -1) {
      check.Fail(key + ".sign", "must be 1 or -1, got " + Num(p.sign));
    }
  }

  // Mirror signs per role: a role present on both sides needs a symmetry pair.
  for (int r = 0; r < kJointRoleCount && check.ok(); ++r) {
    const JointIndex& left = index.side[kLeft].joint(static_cast<JointRole>(r));
    const JointIndex& right = index.side[kRight].joint(static_cast<JointRole>(r));
    if (left.present() != right.present()) {
      check.Fail(std::string("joints.") + (left.present() ? "right." : "left.") + kJointRoles[static_cast<size_t>(r)].name,
                 "the role is given on one side only");
      break;
    }
    if (!left.present()) continue;
    const std::string lname = mj_id2name(m, mjOBJ_JOINT, left.joint);
    const std::string rname = mj_id2name(m, mjOBJ_JOINT, right.joint);
    bool found = false;
    for (const MirrorPair& p : d.symmetry) {
      if (p.left == lname && p.right == rname) {
        index.mirror_sign[r] = p.sign;
        found = true;
      }
    }
    if (!found) check.Fail("symmetry", "no pair mirrors " + lname + " and " + rname);
  }

  // Policy joints: known roles, present in the model, a non-empty range, no repeats.
  for (size_t i = 0; i < d.policy.joints.size() && check.ok(); ++i) {
    const PolicyJointSpec& j = d.policy.joints[i];
    const std::string key = "policy.joints[" + std::to_string(i) + "]";
    GaitRole role;
    if (!ParseGaitRole(j.role, &role)) {
      check.Fail(key + ".role", "'" + j.role + "' is not stance_<joint> or swing_<joint> (joints: hip_roll, hip_yaw, "
                                "hip_pitch, knee, toe_pitch, toe_roll, shoulder_roll, shoulder_pitch, shoulder_yaw, elbow)");
      break;
    }
    if (!index.side[kLeft].joint(role.joint).present()) {
      check.Fail(key + ".role", "the robot has no " + std::string(kJointRoles[static_cast<size_t>(role.joint)].name) + " joint");
      break;
    }
    if (!(j.lo < j.hi)) {
      check.Fail(key, "lo " + Num(j.lo) + " must be below hi " + Num(j.hi));
      break;
    }
    for (const GaitRole& other : index.policy_roles) {
      if (other.leg == role.leg && other.joint == role.joint) check.Fail(key + ".role", "'" + j.role + "' appears twice");
    }
    index.policy_roles.push_back(role);
  }
  for (double h : d.policy.hidden) {
    if (check.ok() && !(h >= 1 && h <= 4096 && h == std::floor(h))) {
      check.Fail("policy.hidden", "layer sizes must be whole numbers in [1, 4096], got " + Num(h));
    }
  }
  const GaitSpec& gait = d.gait;
  if (check.ok() && !(gait.grf_threshold > 0)) check.Fail("gait.grf_threshold", "must be positive");
  if (check.ok() && !(gait.min_phase >= 0 && gait.min_phase < gait.max_phase)) {
    check.Fail("gait.min_phase", "must be in [0, gait.max_phase)");
  }
  if (check.ok() && !(gait.smoothing_phase > 0)) check.Fail("gait.smoothing_phase", "must be positive");
  if (check.ok() && !(gait.command_acceleration >= 0 && std::isfinite(gait.command_acceleration))) {
    check.Fail("gait.command_acceleration", "must be finite and >= 0 (0: no ramp)");
  }
  for (const auto& [key, range] : {std::pair<const char*, const std::vector<double>*>{"commands.vx", &d.commands.vx},
                                   {"commands.vy", &d.commands.vy}}) {
    if (!check.ok() || range->empty()) continue;
    if (range->size() != 2 || !std::isfinite((*range)[0]) || !std::isfinite((*range)[1]) ||
        !((*range)[0] <= (*range)[1])) {
      check.Fail(key, "must be [min, max] in m/s with min <= max (or absent: the training defaults)");
    }
  }

  if (check.ok() && !(d.fall_height >= 0 && d.fall_height < d.nominal_height)) {
    check.Fail("robot.fall_height", Num(d.fall_height) + " must be below robot.nominal_height " +
                                        Num(d.nominal_height) + " (or 0: 0.6 x nominal_height)");
  }
  if (!check.ok()) {
    *error = check.error();
    return false;
  }
  index.total_mass = mj_getTotalmass(m);
  *out = std::move(index);
  return true;
}

int IndependentDofs(const RobotDescription& d, const mjModel* m) {
  int dofs = m->nv;
  for (const std::string& name : d.loop_joints) {
    const int j = mj_name2id(m, mjOBJ_JOINT, name.c_str());
    if (j < 0) continue;
    dofs -= m->jnt_type[j] == mjJNT_BALL ? 3 : (m->jnt_type[j] == mjJNT_FREE ? 6 : 1);
  }
  return dofs;
}

std::vector<std::string> ModelSearchPath() {
  std::vector<std::string> path;
  if (const char* env = std::getenv("CASCADE_MODELS"); env && *env) path.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    path.push_back((exe.parent_path() / "../share/cascade/models").lexically_normal().string());
    path.push_back((exe.parent_path() / "models").string());
  }
  if (*CASCADE_SOURCE_MODELS_DIR) path.emplace_back(CASCADE_SOURCE_MODELS_DIR);
  return path;
}

namespace {

// A [stand_pose] becomes the model's keyframe: qpos0 with the pose's joints set, the base
// upright at the origin and lowered until the lower foot site rests on z = 0. The keyframe
// goes into the MJCF text, so every compiled scene (any terrain) has it.
bool AddStandPose(RobotAsset* asset, std::string* error) {
  const RobotDescription& d = asset->description;
  if (d.stand_pose.empty()) return true;
  if (d.stand_keyframe.empty() || d.stand_keyframe.find_first_of("\"<>&") != std::string::npos) {
    *error = asset->description_path + ": robot.stand_keyframe: '" + d.stand_keyframe +
             "' cannot name the keyframe [stand_pose] makes (empty, or with \" < > &)";
    return false;
  }
  mj::LoadResult loaded = mj::LoadXmlString(asset->model_xml, asset->model_path);
  if (!loaded.model) {
    *error = loaded.error;
    return false;
  }
  const mjModel* m = loaded.model.get();
  if (mj_name2id(m, mjOBJ_KEY, d.stand_keyframe.c_str()) >= 0) {
    *error = asset->description_path + ": stand_pose: the model already has the keyframe '" + d.stand_keyframe +
             "'; give the standing pose in one place (remove [stand_pose] or the keyframe)";
    return false;
  }
  mj::DataPtr data = mj::MakeData(m);
  mjData* x = data.get();
  for (const auto& [joint, angle] : d.stand_pose) {
    const int j = mj_name2id(m, mjOBJ_JOINT, joint.c_str());
    if (j < 0 || (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE)) {
      *error = asset->description_path + ": stand_pose." + joint + ": " +
               (j < 0 ? "no joint of that name in the model" : "not a hinge or slide joint");
      return false;
    }
    if (m->jnt_limited[j] && !(angle >= m->jnt_range[2 * j] && angle <= m->jnt_range[2 * j + 1])) {
      *error = asset->description_path + ": stand_pose." + joint + ": " + Num(angle) +
               " rad lies outside the joint's range [" + Num(m->jnt_range[2 * j]) + ", " +
               Num(m->jnt_range[2 * j + 1]) + "]";
      return false;
    }
    x->qpos[m->jnt_qposadr[j]] = angle;
  }
  const int base = mj_name2id(m, mjOBJ_BODY, d.base_body.c_str());
  if (base <= 0) {
    *error = asset->description_path + ": robot.base_body: no body named '" + d.base_body + "' in the model";
    return false;
  }
  // A planar robot's base (slide and hinge joints) is placed by its keyframe instead.
  const int free = m->body_jntnum[base] == 1 ? m->body_jntadr[base] : -1;
  if (free < 0 || m->jnt_type[free] != mjJNT_FREE) {
    *error = asset->description_path + ": stand_pose: robot.base_body '" + d.base_body +
             "' has no free joint of its own to place on the ground (a planar robot, or one whose base is not a "
             "child of the world, gives its standing keyframe in the MJCF)";
    return false;
  }
  const int q = m->jnt_qposadr[free];
  x->qpos[q + 0] = 0;
  x->qpos[q + 1] = 0;
  x->qpos[q + 3] = 1;
  x->qpos[q + 4] = x->qpos[q + 5] = x->qpos[q + 6] = 0;
  mj_kinematics(m, x);
  double lowest = INFINITY;
  for (const SideJoints* side : {&d.left, &d.right}) {
    const int site = mj_name2id(m, mjOBJ_SITE, side->foot_site.c_str());
    if (site >= 0) lowest = std::min(lowest, x->site_xpos[3 * site + 2]);
  }
  if (!std::isfinite(lowest)) {
    *error = asset->description_path + ": stand_pose: needs joints.left.foot_site and joints.right.foot_site to "
             "put the feet on the ground";
    return false;
  }
  x->qpos[q + 2] -= lowest;
  std::string qpos;
  char number[32];
  for (int i = 0; i < m->nq; ++i) {
    std::snprintf(number, sizeof number, "%.17g", x->qpos[i]);
    qpos += (i ? " " : "") + std::string(number);
  }
  const size_t end = asset->model_xml.rfind("</mujoco>");
  if (end == std::string::npos) {
    *error = asset->model_path + ": no </mujoco> to add the standing keyframe before";
    return false;
  }
  asset->model_xml.insert(end, "<keyframe><key name=\"" + d.stand_keyframe + "\" qpos=\"" + qpos +
                                   "\"/></keyframe>\n");
  return true;
}

// Every name in robot.drop_world_geoms must be a static world geom of the model.
bool CheckDroppedGeoms(const RobotAsset& asset, const mjModel* m, std::string* error) {
  for (const std::string& name : asset.description.drop_world_geoms) {
    if (name == "*") continue;
    const int g = mj_name2id(m, mjOBJ_GEOM, name.c_str());
    if (g < 0 || m->geom_bodyid[g] != 0) {
      *error = asset.description_path + ": robot.drop_world_geoms: " +
               (g < 0 ? "no geom named '" + name + "' in " + asset.model_path
                      : "'" + name + "' belongs to a body, not to the world");
      return false;
    }
  }
  return true;
}

}  // namespace

bool LoadRobot(const std::string& name_or_path, RobotAsset* out, std::string* error) {
  return LoadRobot(name_or_path, {}, out, error);
}

bool LoadRobot(const std::string& name_or_path, const std::map<std::string, double>& set, RobotAsset* out,
               std::string* error) {
  fs::path toml_path;
  std::error_code ec;
  bool by_name = false;
  if (fs::is_directory(name_or_path, ec) && fs::path(name_or_path).extension() == ".toml") {
    *error = name_or_path + ": is a directory, not a robot description";
    return false;
  }
  if (fs::is_directory(name_or_path, ec)) {
    toml_path = fs::path(name_or_path) / "robot.toml";
  } else if (fs::is_regular_file(name_or_path, ec)) {
    toml_path = name_or_path;
  } else if (name_or_path.find('/') == std::string::npos) {
    std::vector<std::string> available;
    for (const std::string& dir : ModelSearchPath()) {
      if (fs::is_regular_file(fs::path(dir) / name_or_path / "robot.toml", ec)) {
        toml_path = fs::path(dir) / name_or_path / "robot.toml";
        by_name = true;
        break;
      }
      for (const auto& entry : fs::directory_iterator(dir, ec)) {
        if (fs::is_regular_file(entry.path() / "robot.toml", ec)) {
          available.push_back(entry.path().filename().string());
        }
      }
    }
    if (toml_path.empty()) {
      std::string list;
      std::set<std::string> unique(available.begin(), available.end());
      for (const std::string& a : unique) list += (list.empty() ? "" : ", ") + a;
      *error = "unknown robot '" + name_or_path + "' (available: " + (list.empty() ? "none found" : list) +
               "; or give a folder holding robot.toml)";
      return false;
    }
  } else {
    *error = name_or_path + ": no such robot folder or robot.toml";
    return false;
  }

  RobotAsset asset;
  asset.description_path = toml_path.string();
  if (!ReadDescription(asset.description_path, &asset.description, error)) return false;
  if (!SetDescriptionValues(set, &asset.description, error)) return false;
  asset.set = set;
  if (by_name && asset.description.name != name_or_path) {
    // A policy names its robot: a copied robot.toml that kept another robot's name would
    // let that robot's policies run on this one.
    *error = asset.description_path + ": robot.name is '" + asset.description.name + "', but this folder is robot '" +
             name_or_path + "' (a robot found by name must carry its folder's name)";
    return false;
  }
  asset.model_path = (toml_path.parent_path() / asset.description.model_file).string();
  if (fs::is_directory(asset.model_path, ec)) {
    *error = asset.model_path + ": is a directory, not a model file";
    return false;
  }
  std::ifstream in(asset.model_path, std::ios::binary);
  if (!in) {
    *error = asset.description_path + ": robot.model: cannot open '" + asset.model_path + "'";
    return false;
  }
  std::ostringstream text;
  text << in.rdbuf();
  asset.model_xml = text.str();
  asset.model_source = asset.model_xml;
  if (!AddStandPose(&asset, error)) return false;

  mj::LoadResult loaded = mj::LoadXmlString(asset.model_xml, asset.model_path);
  if (!loaded.model) {
    *error = loaded.error;
    return false;
  }
  // The controller runs once per physics step (2 kHz for the shipped robots); a step far
  // outside this range makes every duration in steps meaningless or the physics unstable.
  const double timestep = loaded.model->opt.timestep;
  if (!(timestep >= kMinTimestep && timestep <= kMaxTimestep)) {
    *error = asset.model_path + ": option timestep must be in [" + Num(kMinTimestep) + ", " + Num(kMaxTimestep) +
             "] s (got " + Num(timestep) + ")";
    return false;
  }
  RobotIndex index;
  if (!ResolveIndex(asset.description, loaded.model.get(), asset.description_path, &index, error) ||
      !CheckDroppedGeoms(asset, loaded.model.get(), error)) {
    return false;
  }
  *out = std::move(asset);
  return true;
}

std::vector<std::string> ModelAssetFiles(const std::string& xml) {
  // Elements and their attributes by pattern: enough for the attributes that name files.
  static const std::regex element(R"re(<([A-Za-z_][\w.-]*)\b([^>]*)>)re");
  static const std::regex attribute(R"re(([A-Za-z_][\w.-]*)\s*=\s*"([^"]*)")re");
  std::string meshdir, texturedir;
  std::vector<std::pair<std::string, std::string>> named;  // (element, file)
  for (auto e = std::sregex_iterator(xml.begin(), xml.end(), element); e != std::sregex_iterator(); ++e) {
    const std::string tag = (*e)[1].str(), attributes = (*e)[2].str();
    for (auto a = std::sregex_iterator(attributes.begin(), attributes.end(), attribute); a != std::sregex_iterator();
         ++a) {
      const std::string key = (*a)[1].str(), value = (*a)[2].str();
      if (tag == "compiler" && key == "meshdir") meshdir = value;
      if (tag == "compiler" && key == "texturedir") texturedir = value;
      // file, and a cube texture's fileright, fileleft, fileup, filedown, filefront, fileback.
      if (key.rfind("file", 0) == 0 && !value.empty()) named.emplace_back(tag, value);
    }
  }
  std::vector<std::string> files;
  for (const auto& [tag, file] : named) {
    const std::string& dir = tag == "texture" ? texturedir : tag == "include" ? std::string() : meshdir;
    if (std::filesystem::path(file).is_absolute() || std::filesystem::path(dir).is_absolute()) continue;
    const std::string path = (std::filesystem::path(dir) / file).lexically_normal().string();
    if (std::find(files.begin(), files.end(), path) == files.end()) files.push_back(path);
  }
  return files;
}

}  // namespace cascade::robot
