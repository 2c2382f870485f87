#include "cascade/control/balance.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "cascade/io/toml_fields.h"
#include "cascade/math/angle.h"
#include "cascade/mj/handles.h"

namespace cascade::control {
namespace {

constexpr double kGravity = 9.81;

using math::WrapAngle;

void Skew(const Eigen::Vector3d& r, Eigen::Ref<Eigen::Matrix3d> out) {
  out << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
}

}  // namespace

template <class V>
void VisitStandSpec(V& v, StandSpec& s) {
  v("stand.kp_com", s.kp_com);
  v("stand.kd_com", s.kd_com);
  v("stand.kp_torso", s.kp_torso);
  v("stand.kd_torso", s.kd_torso);
  v("stand.kp_height", s.kp_height);
  v("stand.kd_height", s.kd_height);
  v("stand.foot_moment_weight", s.foot_moment_weight);
  v("stand.posture_scale", s.posture_scale);
}

bool ReadStandSpec(const robot::RobotDescription& description, StandSpec* out, std::string* error) {
  StandSpec s;
  if (!io::ReadSection(
          description.file, "stand", [](auto& v, StandSpec& x) { VisitStandSpec(v, x); }, &s, error)) {
    return false;
  }
  if (!(s.foot_moment_weight > 0)) {
    *error = description.file.name() + ": stand.foot_moment_weight: must be positive";
    return false;
  }
  *out = s;
  return true;
}

StandSpec StandSpecOf(const robot::RobotDescription& description) {
  return io::ReadCheckedSection(&ReadStandSpec, description);
}

StandingController::StandingController(const mjModel* model, const robot::RobotIndex& index,
                                       const robot::RobotDescription& description, const StandSpec& gains)
    : model_(model), index_(index), desc_(description), gains_(gains) {
  const mjModel* m = model;
  posture_.resize(m->nu);
  const double* key = m->key_qpos + static_cast<size_t>(index_.stand_key) * m->nq;
  for (int a = 0; a < m->nu; ++a) posture_[a] = key[index_.actuators[a].qpos];
  for (size_t i = 0; i < index_.locked_actuators.size(); ++i) {
    posture_[index_.locked_actuators[i]] = index_.locked_angles[i];
  }
  jacp_.assign(3 * static_cast<size_t>(m->nv), 0);
  jacr_.assign(3 * static_cast<size_t>(m->nv), 0);
  point_feet_ = true;
  for (const robot::SideIndex& s : index_.side) {
    for (int g : s.foot_geoms) point_feet_ = point_feet_ && m->geom_type[g] == mjGEOM_SPHERE;
  }
  planar_ = desc_.planar;
  // Height of the base above the feet in the nominal stance.
  mj::DataPtr d = mj::MakeData(m);
  mj_resetDataKeyframe(m, d.get(), index_.stand_key);
  mj_kinematics(m, d.get());
  const double feet_z = 0.5 * (d->site_xpos[3 * index_.side[0].foot_site + 2] +
                               d->site_xpos[3 * index_.side[1].foot_site + 2]);
  ground_offset_ = d->xpos[3 * index_.base_body + 2] - feet_z;
}

void StandingController::Compute(const mjModel* m, const mjData* d, const Measurements& s,
                                 double* torques) {
  const StandSpec& g = gains_;
  // 1. Posture: joint PD toward the stand keyframe.
  for (int a = 0; a < m->nu; ++a) {
    const robot::ActuatorIndex& ai = index_.actuators[a];
    torques[a] = g.posture_scale * (ai.kp * (posture_[a] - s.qpos[ai.qpos]) - ai.kd * s.qvel[ai.dof]);
  }

  // 2. Desired wrench on the robot about its COM, in the world frame.
  const Eigen::Vector3d com(s.com.data());
  const Eigen::Vector3d com_vel(s.com_velocity.data());
  const Eigen::Vector3d foot_l(s.foot[0].position.data()), foot_r(s.foot[1].position.data());
  const Eigen::Vector3d mid = 0.5 * (foot_l + foot_r);
  const double cy = std::cos(target_.yaw), sy = std::sin(target_.yaw);
  const Eigen::Vector3d com_goal(mid.x() + cy * target_.com_forward - sy * target_.com_left,
                                 mid.y() + sy * target_.com_forward + cy * target_.com_left, 0);
  const double height_goal = mid.z() + ground_offset_ + target_.height_offset;
  const double mass = index_.total_mass;
  Eigen::Matrix<double, 6, 1> wrench;
  wrench(0) = mass * (g.kp_com * (com_goal.x() - com.x()) - g.kd_com * com_vel.x());
  wrench(1) = mass * (g.kp_com * (com_goal.y() - com.y()) - g.kd_com * com_vel.y());
  wrench(2) = mass * (kGravity + g.kp_height * (height_goal - s.base_position[2]) -
                      g.kd_height * s.base_velocity_world[2]);
  // Orientation error: roll/pitch about the heading axes, yaw about world z.
  const double yaw = s.rpy[2];
  const double e_roll = s.rpy[0] - target_.roll, e_pitch = s.rpy[1] - target_.pitch;
  const double e_yaw = WrapAngle(yaw - target_.yaw);
  const Eigen::Vector3d err(std::cos(yaw) * e_roll - std::sin(yaw) * e_pitch,
                            std::sin(yaw) * e_roll + std::cos(yaw) * e_pitch, e_yaw);
  const Eigen::Vector3d w_heading(s.angular_velocity_heading.data());
  const Eigen::Vector3d w_world(std::cos(yaw) * w_heading.x() - std::sin(yaw) * w_heading.y(),
                                std::sin(yaw) * w_heading.x() + std::cos(yaw) * w_heading.y(), w_heading.z());
  wrench.tail<3>() = -g.kp_torso * err - g.kd_torso * w_world;
  if (planar_) {
    wrench(1) = 0;
    wrench(3) = 0;
    wrench(5) = 0;
  }

  // 3. Share it between the feet: x = [f_l, m_l, f_r, m_r], G x = wrench, min x' D x.
  // A foot can only take moments its sole supports: none for a point foot, none about
  // the long axis of a line (capsule) foot, any for a flat foot.
  Eigen::Matrix<double, 6, 12> G = Eigen::Matrix<double, 6, 12>::Zero();
  Eigen::Matrix<double, 12, 12> inv_cost = Eigen::Matrix<double, 12, 12>::Zero();
  constexpr double kUnsupported = 1e-8;
  for (int side = 0; side < 2; ++side) {
    const Eigen::Vector3d r = (side == 0 ? foot_l : foot_r) - com;
    G.block<3, 3>(0, 6 * side).setIdentity();
    Skew(r, G.block<3, 3>(3, 6 * side));
    G.block<3, 3>(3, 6 * side + 3).setIdentity();
    inv_cost.block<3, 3>(6 * side, 6 * side).setIdentity();
    Eigen::Matrix3d moment = Eigen::Matrix3d::Identity() / g.foot_moment_weight;
    const int geom = index_.side[side].foot_geoms.front();
    if (point_feet_) {
      moment = Eigen::Matrix3d::Identity() * kUnsupported;
    } else if (m->geom_type[geom] == mjGEOM_CAPSULE) {
      const Eigen::Vector3d axis(d->geom_xmat[9 * geom + 2], d->geom_xmat[9 * geom + 5], d->geom_xmat[9 * geom + 8]);
      moment -= (1 / g.foot_moment_weight - kUnsupported) * axis * axis.transpose();
    }
    inv_cost.block<3, 3>(6 * side + 3, 6 * side + 3) = moment;
  }
  const Eigen::Matrix<double, 12, 6> DinvGt = inv_cost * G.transpose();
  Eigen::Matrix<double, 6, 6> A = G * DinvGt;
  A.diagonal().array() += 1e-9 * A.diagonal().maxCoeff();
  const Eigen::Matrix<double, 12, 1> x = DinvGt * A.ldlt().solve(wrench);

  // 4. Map each foot's share to joint torques: tau = -J^T [f; m].
  const int nv = m->nv;
  for (int side = 0; side < 2; ++side) {
    const robot::SideIndex& si = index_.side[side];
    mj_jacSite(m, d, jacp_.data(), jacr_.data(), si.foot_site);
    for (int a = 0; a < m->nu; ++a) {
      const int dof = index_.actuators[a].dof;
      if (std::find(si.leg_dofs.begin(), si.leg_dofs.end(), dof) == si.leg_dofs.end()) continue;
      double column_force = 0;
      auto add_column = [&](int k, double scale) {
        for (int r = 0; r < 3; ++r) {
          column_force += scale * (jacp_[r * nv + k] * x(6 * side + r) + jacr_[r * nv + k] * x(6 * side + 3 + r));
        }
      };
      add_column(dof, 1);
      for (const robot::CouplingIndex& c : index_.couplings) {
        if (c.driver_dof == dof) add_column(c.dof, c.ratio);
      }
      torques[a] -= column_force;
    }
  }
}

}  // namespace cascade::control
