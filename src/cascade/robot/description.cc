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
  v("robot.fall_height", d.fall_height);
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
  void CopySections(const toml::table& from, std::initializer_list<const char*> sections) {
    for (const char* section : sections) {
      if (const toml::node* n = from.get(section)) root_.insert_or_assign(section, *n);
    }
  }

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

namespace {

// The robot's own sections read from a parsed document (which the result keeps).
bool ReadDocument(const io::TomlDocument& file, RobotDescription* out, std::string* error) {
  RobotDescription d;
  d.file = file;
  io::TomlFieldReader reader(d.file.contents().root, d.file.name());
  VisitDescription(reader, d);
  if (reader.error().empty()) reader.CheckUnknown(kLayerSections);
  if (!reader.error().empty()) {
    *error = reader.error();
    return false;
  }
  *out = std::move(d);
  return true;
}

}  // namespace

bool ParseDescription(const std::string& text, const std::string& name, RobotDescription* out, std::string* error) {
  io::TomlDocument file;
  return io::TomlDocument::Parse(text, name, &file, error) && ReadDocument(file, out, error);
}

bool SetDescriptionValues(const std::map<std::string, double>& values, RobotDescription* description,
                          std::string* error) {
  if (values.empty()) return true;
  io::TomlDocument file = description->file;
  for (const auto& [key, value] : values) file.Set(key, value);
  RobotDescription updated;
  if (!ReadDocument(file, &updated, error)) return false;
  updated.folder = description->folder;
  *description = std::move(updated);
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
  // The upper layers' sections as the file had them (with any Set on top).
  writer.CopySections(description.file.contents().root, kLayerSections);
  std::ostringstream out;
  out << writer.root() << "\n";
  return out.str();
}

}  // namespace cascade::robot
