#include "cascade/control/regulator.h"

#include <algorithm>
#include <cmath>

#include "cascade/math/angle.h"
#include "cascade/mj/handles.h"

namespace cascade::control {
namespace {

using Mat3 = std::array<double, 9>;

Mat3 Transpose(const Mat3& a) { return {a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]}; }

Mat3 Multiply(const Mat3& a, const Mat3& b) {
  Mat3 c{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
  }
  return c;
}

Mat3 FromRollPitchYaw(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  return {cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
          sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
          -sp,     cp * sr,                cp * cr};
}

Mat3 BodyRotation(const mjData* d, int body) {
  Mat3 r;
  std::copy(d->xmat + 9 * body, d->xmat + 9 * body + 9, r.begin());
  return r;
}

// Small rotation vector of R (R near identity).
std::array<double, 3> RotationVector(const Mat3& r) {
  return {0.5 * (r[7] - r[5]), 0.5 * (r[2] - r[6]), 0.5 * (r[3] - r[1])};
}

double Sign(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }

using math::WrapAngle;

}  // namespace

FeedbackRegulator::FeedbackRegulator(const mjModel* m, const robot::RobotIndex& index,
                                     const robot::RobotDescription& d)
    : index_(index), gains_(d.regulator), gait_(d.gait) {
  mj::DataPtr data = mj::MakeData(m);
  mjData* dd = data.get();
  const int base = index.base_body;
  constexpr double kEps = 1e-4;
  for (int side = 0; side < 2; ++side) {
    const robot::SideIndex& s = index.side[side];
    // Foot site position in the base frame and the foot's rotation relative to the base.
    auto sample = [&](const robot::JointIndex& j, double dq, std::array<double, 3>* pos, Mat3* rel) {
      mj_resetDataKeyframe(m, dd, index.stand_key);
      if (j.present()) dd->qpos[j.qpos] += dq;
      mj_kinematics(m, dd);
      const Mat3 rb = BodyRotation(dd, base);
      const double* p = dd->site_xpos + 3 * s.foot_site;
      const double* o = dd->xpos + 3 * base;
      for (int i = 0; i < 3; ++i) {
        (*pos)[i] = rb[i] * (p[0] - o[0]) + rb[3 + i] * (p[1] - o[1]) + rb[6 + i] * (p[2] - o[2]);
      }
      *rel = Multiply(Transpose(rb), BodyRotation(dd, s.foot_body));
    };
    std::array<double, 3> p0, p1;
    Mat3 r0, r1;
    sample(robot::JointIndex{}, 0, &p0, &r0);
    foot_rel_nominal_[side] = r0;
    auto change = [&](const robot::JointIndex& j, std::array<double, 3>* dpos, std::array<double, 3>* drot) {
      *dpos = {0, 0, 0};
      *drot = {0, 0, 0};
      if (!j.present()) return;
      sample(j, kEps, &p1, &r1);
      for (int i = 0; i < 3; ++i) (*dpos)[i] = (p1[i] - p0[i]) / kEps;
      const std::array<double, 3> w = RotationVector(Multiply(r1, Transpose(r0)));
      for (int i = 0; i < 3; ++i) (*drot)[i] = w[i] / kEps;
    };
    std::array<double, 3> dp, dr;
    Directions& dir = dir_[side];
    change(s.hip_pitch, &dp, &dr);
    dir.hip_pitch_forward = Sign(dp[0]);
    dir.hip_pitch_tilt = dr[1];
    change(s.hip_roll, &dp, &dr);
    dir.hip_roll_left = Sign(dp[1]);
    dir.hip_roll_tilt = dr[0];
    change(s.hip_yaw, &dp, &dr);
    dir.hip_yaw_left = Sign(dr[2]);
    change(s.toe_pitch, &dp, &dr);
    dir.toe_pitch = dr[1];
    change(s.toe_roll, &dp, &dr);
    dir.toe_roll = dr[0];
  }
}

void FeedbackRegulator::Reset() {
  integral_x_ = 0;
  integral_y_ = 0;
}

void FeedbackRegulator::EndStep(const VelocityState& v, const VelocityCommand& c) {
  if (!gains_.integral) return;
  const double limit_x = gains_.ki_hip_pitch_swing > 0 ? gains_.beta_limit / gains_.ki_hip_pitch_swing : 0;
  const double limit_y = gains_.ki_hip_roll_swing > 0 ? gains_.beta_limit / gains_.ki_hip_roll_swing : 0;
  integral_x_ = std::clamp(integral_x_ + (v.vbar_x - c.vx), -limit_x, limit_x);
  integral_y_ = std::clamp(integral_y_ + (v.vbar_y - c.vy), -limit_y, limit_y);
}

void FeedbackRegulator::FootTilt(const Measurements& m, robot::Side side, double* pitch, double* roll) const {
  // Foot in the world = IMU orientation x (base -> foot by forward kinematics).
  const Mat3 imu = FromRollPitchYaw(m.rpy[0], m.rpy[1], m.rpy[2]);
  const Mat3 base_to_foot = Multiply(Transpose(m.base_rotation), m.foot[side].rotation);
  const Mat3 foot = Multiply(imu, base_to_foot);
  // Tilt from the flat standing orientation (the nominal foot with a level, un-yawed base).
  const Mat3 tilt = Multiply(foot, Transpose(foot_rel_nominal_[side]));
  const Vec3 rpy = math::RollPitchYaw(tilt.data());
  *roll = rpy[0];
  *pitch = rpy[1];
}

void FeedbackRegulator::Compute(const Measurements& m, robot::Side stance, double tau, const VelocityState& v,
                                const VelocityCommand& c, Regulation* out) const {
  const robot::Side swing = stance == robot::kRight ? robot::kLeft : robot::kRight;
  const robot::SideIndex& sw = index_.side[swing];
  const robot::SideIndex& st = index_.side[stance];
  const Directions& dsw = dir_[swing];
  const Directions& dst = dir_[stance];
  Regulation& r = *out;
  r.delta.fill(0);
  // tau ramps the placement regulations in at the start of the step (smaller torque jumps).
  const double ramp = std::clamp(tau / gait_.smoothing_phase, 0.0, 1.0);
  const double ex = v.vbar_x - c.vx, ex_ls = v.vbar_x - v.last_x;
  const double ey = v.vbar_y - c.vy, ey_ls = v.vbar_y - v.last_y;
  r.beta_x = gains_.integral ? gains_.ki_hip_pitch_swing * integral_x_ : 0;
  r.beta_y = gains_.integral ? gains_.ki_hip_roll_swing * integral_y_ : 0;
  if (gains_.foot_placement || gains_.integral) {
    // Faster than commanded: place the swing foot further ahead / further to that side.
    double forward = r.beta_x, left = r.beta_y;
    if (gains_.foot_placement) {
      forward += gains_.kp_hip_pitch_swing * ex + gains_.kd_hip_pitch_swing * ex_ls;
      left += gains_.kp_hip_roll_swing * ey + gains_.kd_hip_roll_swing * ey_ls;
    }
    r.delta[kSwingHipPitch] = ramp * dsw.hip_pitch_forward * forward;
    r.delta[kSwingHipRoll] = ramp * dsw.hip_roll_left * left;
  }
  if (gains_.heading) {
    // Land the swing foot at the desired heading; the stance hip yaw then turns the torso.
    r.delta[kSwingHipYaw] = -ramp * dsw.hip_yaw_left * WrapAngle(m.rpy[2] - c.heading);
  }
  // Slope estimate: the stance foot is taken to lie flat on the ground.
  r.slope_pitch = 0;
  r.slope_roll = 0;
  if (gains_.slope_estimate) FootTilt(m, stance, &r.slope_pitch, &r.slope_roll);
  if (gains_.swing_foot) {
    // Decoupled IK: turn the swing toe so the swing foot matches the ground's inclination.
    double pitch = 0, roll = 0;
    FootTilt(m, swing, &pitch, &roll);
    if (sw.toe_pitch.present() && dsw.toe_pitch != 0) {
      r.delta[kSwingToePitch] = m.qpos[sw.toe_pitch.qpos] + (r.slope_pitch + gains_.lambda_pitch - pitch) / dsw.toe_pitch;
    }
    if (sw.toe_roll.present() && dsw.toe_roll != 0) {
      r.delta[kSwingToeRoll] = m.qpos[sw.toe_roll.qpos] + (r.slope_roll + gains_.lambda_roll - roll) / dsw.toe_roll;
    }
  }
  if (gains_.stance_foot) {
    // Tilting the stance foot toe-down moves the centre of pressure ahead and slows the
    // robot; rolling it moves the centre of pressure sideways.
    if (st.toe_pitch.present() && dst.toe_pitch != 0) {
      r.delta[kStanceToePitch] = gains_.kp_toe_pitch_stance * ex / dst.toe_pitch;
    }
    if (st.toe_roll.present() && dst.toe_roll != 0) {
      r.delta[kStanceToeRoll] = -gains_.kp_toe_roll_stance * ey / dst.toe_roll;
    }
  }
  r.torso_roll_torque = 0;
  r.torso_pitch_torque = 0;
  if (gains_.torso) {
    // A positive hip torque turns the torso opposite to the foot's turn relative to it.
    const double e_roll = m.rpy[0], e_pitch = m.rpy[1] - gains_.torso_pitch;
    r.torso_roll_torque = Sign(dst.hip_roll_tilt) *
                          (gains_.kp_torso_roll * e_roll + gains_.kd_torso_roll * m.angular_velocity_heading[0]);
    r.torso_pitch_torque = Sign(dst.hip_pitch_tilt) *
                           (gains_.kp_torso_pitch * e_pitch + gains_.kd_torso_pitch * m.angular_velocity_heading[1]);
  }
}

}  // namespace cascade::control
