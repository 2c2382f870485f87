#include "cascade/control/regulator.h"

#include <algorithm>
#include <cmath>

#include "cascade/io/toml_fields.h"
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

// The one field list of [regulator]; the switches come from the regulation table.
template <class V>
void VisitRegulatorSpec(V& v, RegulatorSpec& g) {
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
  v("regulator.velocity_steps", g.velocity_steps);
  for (const RegulationEntry& e : Regulations()) v(std::string("regulator.") + e.name, g.*e.enabled);
}

const RegulationEntry kRegulations[] = {
    {"integral", &RegulatorSpec::integral, "the PI terms beta_x, beta_y", &FeedbackRegulator::ApplyIntegral},
    {"foot_placement", &RegulatorSpec::foot_placement, "swing hip roll and pitch from the velocity errors",
     &FeedbackRegulator::ApplyFootPlacement},
    {"heading", &RegulatorSpec::heading, "swing hip yaw toward the commanded heading",
     &FeedbackRegulator::ApplyHeading},
    {"slope_estimate", &RegulatorSpec::slope_estimate, "the ground slope estimated from the stance foot",
     &FeedbackRegulator::ApplySlopeEstimate},
    {"swing_foot", &RegulatorSpec::swing_foot, "swing toe pitch and roll to the ground slope",
     &FeedbackRegulator::ApplySwingFoot},
    {"stance_foot", &RegulatorSpec::stance_foot, "stance toe pitch and roll offsets",
     &FeedbackRegulator::ApplyStanceFoot},
    {"torso", &RegulatorSpec::torso, "stance hip roll and pitch torques that hold the torso",
     &FeedbackRegulator::ApplyTorso},
};

}  // namespace

std::span<const RegulationEntry> Regulations() { return kRegulations; }

bool ReadRegulatorSpec(const robot::RobotDescription& description, RegulatorSpec* out, std::string* error) {
  RegulatorSpec g;
  if (!io::ReadSection(
          description.file, "regulator", [](auto& v, RegulatorSpec& s) { VisitRegulatorSpec(v, s); }, &g, error)) {
    return false;
  }
  const std::string& file = description.file.name();
  if (!(g.velocity_window >= 0)) {
    *error = file + ": regulator.velocity_window: must be >= 0 s (0: one T_step)";
    return false;
  }
  if (!StepsAverage::IsStepCount(g.velocity_steps)) {
    *error = file + ": regulator.velocity_steps: must be a whole number from 0 (the sliding window) to 16 steps";
    return false;
  }
  if (!(g.beta_limit >= 0)) {
    *error = file + ": regulator.beta_limit: must be >= 0 rad";
    return false;
  }
  *out = g;
  return true;
}

RegulatorSpec RegulatorSpecOf(const robot::RobotDescription& description) {
  return io::ReadCheckedSection(&ReadRegulatorSpec, description);
}

FeedbackRegulator::FeedbackRegulator(const mjModel* m, const robot::RobotIndex& index, const robot::RobotDescription& d,
                                     const RegulatorSpec& gains)
    : index_(index), gains_(gains), gait_(d.gait) {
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
  // tau ramps the placement regulations in at the start of the step (smaller torque jumps).
  const Tick t{m,
               c,
               stance,
               swing,
               std::clamp(tau / gait_.smoothing_phase, 0.0, 1.0),
               v.vbar_x - c.vx,
               v.vbar_x - v.last_x,
               v.vbar_y - c.vy,
               v.vbar_y - v.last_y};
  Regulation& r = *out;
  r.delta.fill(0);
  r.beta_x = 0;
  r.beta_y = 0;
  r.slope_pitch = 0;
  r.slope_roll = 0;
  r.torso_roll_torque = 0;
  r.torso_pitch_torque = 0;
  for (const RegulationEntry& e : kRegulations) {
    if (gains_.*e.enabled) (this->*e.apply)(t, &r);
  }
}

void FeedbackRegulator::ApplyIntegral(const Tick& t, Regulation* r) const {
  const Directions& dsw = dir_[t.swing];
  r->beta_x = gains_.ki_hip_pitch_swing * integral_x_;
  r->beta_y = gains_.ki_hip_roll_swing * integral_y_;
  r->delta[kSwingHipPitch] = t.ramp * dsw.hip_pitch_forward * r->beta_x;
  r->delta[kSwingHipRoll] = t.ramp * dsw.hip_roll_left * r->beta_y;
}

void FeedbackRegulator::ApplyFootPlacement(const Tick& t, Regulation* r) const {
  // Faster than commanded: place the swing foot further ahead / further to that side. The
  // PI terms (0 when the integral is off) are part of the same offset.
  const Directions& dsw = dir_[t.swing];
  const double forward = r->beta_x + (gains_.kp_hip_pitch_swing * t.ex + gains_.kd_hip_pitch_swing * t.ex_ls);
  const double left = r->beta_y + (gains_.kp_hip_roll_swing * t.ey + gains_.kd_hip_roll_swing * t.ey_ls);
  r->delta[kSwingHipPitch] = t.ramp * dsw.hip_pitch_forward * forward;
  r->delta[kSwingHipRoll] = t.ramp * dsw.hip_roll_left * left;
}

void FeedbackRegulator::ApplyHeading(const Tick& t, Regulation* r) const {
  // Land the swing foot at the desired heading; the stance hip yaw then turns the torso.
  r->delta[kSwingHipYaw] = -t.ramp * dir_[t.swing].hip_yaw_left * WrapAngle(t.m.rpy[2] - t.command.heading);
}

void FeedbackRegulator::ApplySlopeEstimate(const Tick& t, Regulation* r) const {
  // The stance foot is taken to lie flat on the ground.
  FootTilt(t.m, t.stance, &r->slope_pitch, &r->slope_roll);
}

void FeedbackRegulator::ApplySwingFoot(const Tick& t, Regulation* r) const {
  // Decoupled IK: turn the swing toe so the swing foot matches the ground's inclination.
  const robot::SideIndex& sw = index_.side[t.swing];
  const Directions& dsw = dir_[t.swing];
  double pitch = 0, roll = 0;
  FootTilt(t.m, t.swing, &pitch, &roll);
  if (sw.toe_pitch.present() && dsw.toe_pitch != 0) {
    r->delta[kSwingToePitch] =
        t.m.qpos[sw.toe_pitch.qpos] + (r->slope_pitch + gains_.lambda_pitch - pitch) / dsw.toe_pitch;
  }
  if (sw.toe_roll.present() && dsw.toe_roll != 0) {
    r->delta[kSwingToeRoll] = t.m.qpos[sw.toe_roll.qpos] + (r->slope_roll + gains_.lambda_roll - roll) / dsw.toe_roll;
  }
}

void FeedbackRegulator::ApplyStanceFoot(const Tick& t, Regulation* r) const {
  // Tilting the stance foot toe-down moves the centre of pressure ahead and slows the
  // robot; rolling it moves the centre of pressure sideways.
  const robot::SideIndex& st = index_.side[t.stance];
  const Directions& dst = dir_[t.stance];
  if (st.toe_pitch.present() && dst.toe_pitch != 0) {
    r->delta[kStanceToePitch] = gains_.kp_toe_pitch_stance * t.ex / dst.toe_pitch;
  }
  if (st.toe_roll.present() && dst.toe_roll != 0) {
    r->delta[kStanceToeRoll] = -gains_.kp_toe_roll_stance * t.ey / dst.toe_roll;
  }
}

void FeedbackRegulator::ApplyTorso(const Tick& t, Regulation* r) const {
  // A positive hip torque turns the torso opposite to the foot's turn relative to it.
  const Directions& dst = dir_[t.stance];
  const double e_roll = t.m.rpy[0], e_pitch = t.m.rpy[1] - gains_.torso_pitch;
  r->torso_roll_torque = Sign(dst.hip_roll_tilt) *
                         (gains_.kp_torso_roll * e_roll + gains_.kd_torso_roll * t.m.angular_velocity_heading[0]);
  r->torso_pitch_torque = Sign(dst.hip_pitch_tilt) *
                          (gains_.kp_torso_pitch * e_pitch + gains_.kd_torso_pitch * t.m.angular_velocity_heading[1]);
}

}  // namespace cascade::control
