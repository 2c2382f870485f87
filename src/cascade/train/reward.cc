#include "cascade/train/reward.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "cascade/control/features.h"
#include "cascade/io/toml_fields.h"

namespace cascade::train {
namespace {

template <class V>
void VisitRewardSpec(V& v, RewardSpec& r) {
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
  v("reward.guard_hold", r.guard_hold);
  v("reward.short_step", r.short_step);
  v("reward.short_step_phase", r.short_step_phase);
  v("reward.long_step", r.long_step);
  v("reward.velocity_steps", r.velocity_steps);
  v("reward.weights", r.weights);
}

template <class V>
void VisitTerminationSpec(V& v, TerminationSpec& t) {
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
}

std::string Num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// The first problem of a section, as "<file>: <key>: <problem>".
double VelocityTerm(double error, double bound, const RewardSpec& s) {
  const double e = std::abs(error);
  if (e <= bound) return std::max(s.rho_v / (e + s.epsilon), 1.0);
  if (s.velocity_outside_slope > 0) return -s.rho_v / (bound * bound) - s.velocity_outside_slope * (e - bound);
  return -s.rho_v / (e * e);
}

}  // namespace

const char* RewardTermName(int term) {
  static const char* const kNames[kRewardTerms] = {"r_vx", "r_vy", "r_h", "r_u", "r_com",
                                                   "r_ang", "r_angvel", "r_fd", "r_stf"};
  return term >= 0 && term < kRewardTerms ? kNames[term] : "?";
}

RewardVector RewardTerms(const RewardSpec& s, const RewardInputs& in) {
  RewardVector r{};
  r[kRewardVx] = VelocityTerm(in.vbar_x - in.vx_cmd, s.e_vx, s);
  r[kRewardVy] = VelocityTerm(in.vbar_y - in.vy_cmd, s.e_vy, s);
  const double dz = in.height - s.height;
  if (std::abs(dz) <= s.e_qz) {
    const double ratio = in.height <= s.height ? in.height / s.height : s.height / in.height;
    r[kRewardHeight] = ratio * ratio;
  } else {
    r[kRewardHeight] = -dz * dz;
  }
  r[kRewardTorque] = -in.control_squared;
  if (in.com_to_feet <= s.com_radius) {
    r[kRewardCom] = s.rho_d / std::max(in.com_to_feet, s.rho_d);
  } else {
    const double out = in.com_to_feet - s.com_radius;
    r[kRewardCom] = -out * out / s.rho_d;
  }
  r[kRewardAngle] = -(in.roll * in.roll + in.pitch * in.pitch + in.yaw_error * in.yaw_error);
  r[kRewardAngularVelocity] = -(in.roll_rate * in.roll_rate + in.pitch_rate * in.pitch_rate + in.yaw_rate * in.yaw_rate);
  if (in.feet_distance < s.feet_min) {
    r[kRewardFeetDistance] = -std::pow(in.feet_distance - s.feet_min, 2);
  } else if (in.feet_distance > s.feet_max) {
    r[kRewardFeetDistance] = -std::pow(in.feet_distance - s.feet_max, 2);
  }
  r[kRewardStanceFoot] = -in.stance_foot_speed2;
  return r;
}

double WeightedReward(const RewardSpec& s, const RewardVector& r) {
  double total = 0;
  for (int i = 0; i < kRewardTerms; ++i) total += s.weights[i] * r[i];
  return total;
}

const char* TerminationName(Termination cause) {
  switch (cause) {
    case Termination::kNone: return "none";
    case Termination::kHeight: return "height";
    case Termination::kPitch: return "pitch";
    case Termination::kPitchRate: return "pitch_rate";
    case Termination::kFeetDistance: return "feet_distance";
    case Termination::kRoll: return "roll";
    case Termination::kYaw: return "yaw";
    case Termination::kRollRate: return "roll_rate";
    case Termination::kYawRate: return "yaw_rate";
    case Termination::kUnstable: return "unstable";
  }
  return "unknown";
}

Termination TerminationCause(const TerminationSpec& t, bool planar, const RewardInputs& in) {
  if (!(in.height > t.min_height && in.height < t.max_height)) return Termination::kHeight;
  if (!(std::abs(in.pitch) < t.max_pitch)) return Termination::kPitch;
  if (!(std::abs(in.pitch_rate) < t.max_pitch_rate)) return Termination::kPitchRate;
  if (!(in.feet_distance > t.feet_min && in.feet_distance < t.feet_max)) return Termination::kFeetDistance;
  if (planar) return Termination::kNone;  // A planar robot cannot roll or yaw.
  if (!(std::abs(in.roll) < t.max_roll)) return Termination::kRoll;
  if (!(std::abs(in.yaw_error) < t.max_yaw)) return Termination::kYaw;
  if (!(std::abs(in.roll_rate) < t.max_roll_rate)) return Termination::kRollRate;
  if (!(std::abs(in.yaw_rate) < t.max_yaw_rate)) return Termination::kYawRate;
  return Termination::kNone;
}

Termination FallCause(const TerminationSpec& t, bool planar, const RewardInputs& in) {
  if (!(in.height > t.min_height && in.height < t.max_height)) return Termination::kHeight;
  if (!(std::abs(in.pitch) < t.max_pitch)) return Termination::kPitch;
  if (!planar && !(std::abs(in.roll) < t.max_roll)) return Termination::kRoll;
  return Termination::kNone;
}

bool ReadRewardSpec(const robot::RobotDescription& d, RewardSpec* out, std::string* error) {
  RewardSpec r;
  if (!io::ReadSection(
          d.file, "reward", [](auto& v, RewardSpec& x) { VisitRewardSpec(v, x); }, &r, error))
    return false;
  io::FileProblems check(d.file.name());
  if (!(r.feet_min < r.feet_max)) check.Fail("reward.feet_min", "must be below reward.feet_max");
  if (check.ok() && !(r.height > 0)) check.Fail("reward.height", "must be positive");
  if (check.ok() && !(r.e_vx > 0 && r.e_vy > 0 && r.e_qz > 0))
    check.Fail("reward", "e_vx, e_vy and e_qz must be positive");
  if (check.ok() && !(r.velocity_outside_slope >= 0)) {
    check.Fail("reward.velocity_outside_slope", "must be 0 (the paper's -rho_v / e^2) or a positive slope");
  }
  if (check.ok() && !(r.guard_hold >= 0)) check.Fail("reward.guard_hold", "must be 0 (off) or a positive penalty");
  if (check.ok() && !(r.short_step >= 0)) check.Fail("reward.short_step", "must be 0 (off) or a positive penalty");
  if (check.ok() && !(r.long_step >= 0)) check.Fail("reward.long_step", "must be 0 (off) or a positive bonus");
  if (check.ok() && !control::StepsAverage::IsStepCount(r.velocity_steps)) {
    check.Fail("reward.velocity_steps", "must be a whole number from 0 (the regulations' average) to 16 steps");
  }
  // Checked only when a term is on, so that a robot with a short max_phase that never
  // sets them still loads; at or below min_phase no step could be short (and long_step
  // would pay every step in full).
  if (check.ok() && (r.short_step > 0 || r.long_step > 0) &&
      !(r.short_step_phase > d.gait.min_phase && r.short_step_phase <= d.gait.max_phase)) {
    check.Fail("reward.short_step_phase",
               "must be in (gait.min_phase, gait.max_phase] when reward.short_step or reward.long_step is on");
  }
  if (!check.ok()) {
    *error = check.error();
    return false;
  }
  *out = r;
  return true;
}

bool ReadTerminationSpec(const robot::RobotDescription& d, TerminationSpec* out, std::string* error) {
  TerminationSpec t;
  if (!io::ReadSection(
          d.file, "termination", [](auto& v, TerminationSpec& x) { VisitTerminationSpec(v, x); }, &t, error)) {
    return false;
  }
  io::FileProblems check(d.file.name());
  if (!(t.min_height < t.max_height)) {
    check.Fail("termination.min_height",
               Num(t.min_height) + " must be below termination.max_height " + Num(t.max_height));
  }
  if (check.ok() && !(t.min_height < d.nominal_height && d.nominal_height < t.max_height)) {
    check.Fail("robot.nominal_height", Num(d.nominal_height) + " lies outside the termination height bounds");
  }
  if (check.ok() && !(t.feet_min < t.feet_max))
    check.Fail("termination.feet_min", "must be below termination.feet_max");
  if (check.ok() && !(t.max_roll > 0 && t.max_pitch > 0 && t.max_yaw > 0 && t.max_roll_rate > 0 &&
                      t.max_pitch_rate > 0 && t.max_yaw_rate > 0)) {
    check.Fail("termination", "angle and rate bounds must be positive");
  }
  if (!check.ok()) {
    *error = check.error();
    return false;
  }
  *out = t;
  return true;
}

RewardSpec RewardSpecOf(const robot::RobotDescription& d) { return io::ReadCheckedSection(&ReadRewardSpec, d); }
TerminationSpec TerminationSpecOf(const robot::RobotDescription& d) {
  return io::ReadCheckedSection(&ReadTerminationSpec, d);
}

}  // namespace cascade::train
