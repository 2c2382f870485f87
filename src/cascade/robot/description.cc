#include "cascade/robot/description.h"
#include "cascade/robot/robot_model.h"

#include "cascade/io/toml_fields.h"

#include <toml++/toml.h>

#include <fstream>
#include <filesystem>
#include <functional>
#include <set>
#include <sstream>

namespace cascade::robot {
namespace {

// Calls `visitor(key, field)` for every field of a description, in file order. Nested
// collections go through visitor.Map / visitor.Array with a per-element callback.
template <class V>
void VisitSide(V& v, const std::string& p, SideJoints& s) {
  for (const JointRoleInfo& r : kJointRoles) v(p + r.name, s.*r.joint_name);
  v(p + "foot_body", s.foot_body);
  v(p + "foot_site", s.foot_site);
  v(p + "foot_geoms", s.foot_geoms);
}

template <class V>
void VisitDescription(V& v, RobotDescription& d) {
  v("robot.name", d.name);
  v("robot.model", d.model_file);
  v("robot.planar", d.planar);
  v("robot.base_body", d.base_body);
  v("robot.stand_keyframe", d.stand_keyframe);
  v("robot.drop_world_geoms", d.drop_world_geoms);
  v("robot.nominal_height", d.nominal_height);
  v("robot.step_duration", d.step_duration);
  v("robot.imu_site", d.imu_site);
  v("robot.loop_joints", d.loop_joints);
  VisitSide(v, "joints.left.", d.left);
  VisitSide(v, "joints.right.", d.right);
  v.Map("locked_joints", d.locked_joints);
  v.Map("stand_pose", d.stand_pose);
  v.Map("actuators", d.actuators, [](auto& e, const std::string& p, ActuatorSpec& a) {
    e(p + "torque_limit", a.torque_limit);
    e(p + "kp", a.kp);
    e(p + "kd", a.kd);
  });
  v.Array("symmetry", d.symmetry, [](auto& e, const std::string& p, MirrorPair& m) {
    e(p + "left", m.left);
    e(p + "right", m.right);
    e(p + "sign", m.sign);
  });
  v.Array("coupling", d.couplings, [](auto& e, const std::string& p, Coupling& c) {
    e(p + "joint", c.joint);
    e(p + "driver", c.driver);
    e(p + "ratio", c.ratio);
  });
  v.Array("policy.joints", d.policy.joints, [](auto& e, const std::string& p, PolicyJointSpec& j) {
    e(p + "role", j.role);
    e(p + "lo", j.lo);
    e(p + "hi", j.hi);
  });
  v("policy.hidden", d.policy.hidden);
  v("gait.grf_threshold", d.gait.grf_threshold);
  v("gait.min_phase", d.gait.min_phase);
  v("gait.max_phase", d.gait.max_phase);
  v("gait.smoothing_phase", d.gait.smoothing_phase);
  v("gait.command_acceleration", d.gait.command_acceleration);
  v("commands.vx", d.commands.vx);
  v("commands.vy", d.commands.vy);
  RewardSpec& r = d.reward;
  v("reward.rho_v", r.rho_v);
  v("reward.epsilon", r.epsilon);
  v("reward.e_vx", r.e_vx);
  v("reward.e_vy", r.e_vy);
  v("reward.height", r.height);
  v("reward.e_qz", r.e_qz);
  v("reward.rho_d", r.rho_d);
  v("reward.com_radius", r.com_radius);
  v("reward.feet_min", r.feet_min);
  v("reward.feet_max", r.feet_max);
  v("reward.velocity_outside_slope", r.velocity_outside_slope);
  v("reward.weights", r.weights);
  RegulatorSpec& g = d.regulator;
  v("regulator.kp_hip_roll_swing", g.kp_hip_roll_swing);
  v("regulator.kd_hip_roll_swing", g.kd_hip_roll_swing);
  v("regulator.kp_hip_pitch_swing", g.kp_hip_pitch_swing);
  v("regulator.kd_hip_pitch_swing", g.kd_hip_pitch_swing);
  v("regulator.kp_toe_pitch_stance", g.kp_toe_pitch_stance);
  v("regulator.kp_toe_roll_stance", g.kp_toe_roll_stance);
  v("regulator.kp_torso_roll", g.kp_torso_roll);
  v("regulator.kd_torso_roll", g.kd_torso_roll);
  v("regulator.kp_torso_pitch", g.kp_torso_pitch);
  v("regulator.kd_torso_pitch", g.kd_torso_pitch);
  v("regulator.lambda_roll", g.lambda_roll);
  v("regulator.lambda_pitch", g.lambda_pitch);
  v("regulator.ki_hip_pitch_swing", g.ki_hip_pitch_swing);
  v("regulator.ki_hip_roll_swing", g.ki_hip_roll_swing);
  v("regulator.beta_limit", g.beta_limit);
  v("regulator.torso_pitch", g.torso_pitch);
  v("regulator.velocity_window", g.velocity_window);
  for (const RegulationSwitch& s : kRegulationSwitches) v(std::string("regulator.") + s.name, g.*s.enabled);
  TerminationSpec& t = d.termination;
  v("termination.max_roll", t.max_roll);
  v("termination.max_pitch", t.max_pitch);
  v("termination.max_yaw", t.max_yaw);
  v("termination.max_roll_rate", t.max_roll_rate);
  v("termination.max_pitch_rate", t.max_pitch_rate);
  v("termination.max_yaw_rate", t.max_yaw_rate);
  v("termination.min_height", t.min_height);
  v("termination.max_height", t.max_height);
  v("termination.feet_min", t.feet_min);
  v("termination.feet_max", t.feet_max);
  StandSpec& s = d.stand;
  v("stand.kp_com", s.kp_com);
  v("stand.kd_com", s.kd_com);
  v("stand.kp_torso", s.kp_torso);
  v("stand.kd_torso", s.kd_torso);
  v("stand.kp_height", s.kp_height);
  v("stand.kd_height", s.kd_height);
  v("stand.foot_moment_weight", s.foot_moment_weight);
  v("stand.posture_scale", s.posture_scale);
}

// Builds a TOML table from the fields, creating sub-tables along dotted keys.
class Writer {
 public:
  void operator()(const std::string& key, const std::string& v) { Put(key, v); }
  void operator()(const std::string& key, double v) { Put(key, v); }
  void operator()(const std::string& key, bool v) { Put(key, v); }
  void operator()(const std::string& key, const std::vector<std::string>& v) {
    toml::array a;
    for (const auto& s : v) a.push_back(s);
    Put(key, std::move(a));
  }
  void operator()(const std::string& key, const std::vector<double>& v) {
    toml::array a;
    for (double x : v) a.push_back(x);
    Put(key, std::move(a));
  }
  template <size_t N>
  void operator()(const std::string& key, const std::array<double, N>& v) {
    toml::array a;
    for (double x : v) a.push_back(x);
    Put(key, std::move(a));
  }
  void Map(const std::string& key, std::map<std::string, double>& m) {
    for (auto& [name, value] : m) Put(key + "." + name, value);
  }
  template <class T, class F>
  void Map(const std::string& key, std::map<std::string, T>& m, F visit) {
    for (auto& [name, value] : m) visit(*this, key + "." + name + ".", value);
  }
  template <class T, class F>
  void Array(const std::string& key, std::vector<T>& items, F visit) {
    toml::array a;
    for (T& item : items) {
      Writer element;
      visit(element, "", item);
      a.push_back(std::move(element.root_));
    }
    if (!a.empty()) Put(key, std::move(a));
  }
  const toml::table& root() const { return root_; }

 private:
  template <class T>
  void Put(const std::string& key, T&& value) {
    toml::table* t = &root_;
    size_t start = 0;
    for (size_t dot; (dot = key.find('.', start)) != std::string::npos; start = dot + 1) {
      std::string part = key.substr(start, dot - start);
      auto [it, inserted] = t->insert(part, toml::table{});
      t = it->second.as_table();
    }
    t->insert_or_assign(key.substr(start), std::forward<T>(value));
  }
  toml::table root_;
};

}  // namespace

bool ParseDescription(const std::string& text, const std::string& name, RobotDescription* out,
                      std::string* error) {
  toml::table parsed;
  try {
    parsed = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    *error = name + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description());
    return false;
  }
  RobotDescription d;
  io::TomlFieldReader reader(parsed, name);
  VisitDescription(reader, d);
  if (reader.error().empty()) reader.CheckUnknown();
  if (!reader.error().empty()) {
    *error = reader.error();
    return false;
  }
  *out = std::move(d);
  return true;
}

bool ReadDescription(const std::string& path, RobotDescription* out, std::string* error) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    *error = path + ": is a directory, not a robot description";
    return false;
  }
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open robot description";
    return false;
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (!ParseDescription(text.str(), path, out, error)) return false;
  const size_t slash = path.find_last_of('/');
  out->folder = slash == std::string::npos ? "." : path.substr(0, slash);
  return true;
}

std::string WriteDescription(const RobotDescription& description) {
  RobotDescription copy = description;
  Writer writer;
  VisitDescription(writer, copy);
  std::ostringstream out;
  out << writer.root() << "\n";
  return out.str();
}

}  // namespace cascade::robot
