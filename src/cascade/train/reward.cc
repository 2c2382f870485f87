#include "cascade/train/reward.h"

#include <algorithm>
#include <cmath>

namespace cascade::train {
namespace {

double VelocityTerm(double error, double bound, const robot::RewardSpec& s) {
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

RewardVector RewardTerms(const robot::RewardSpec& s, const RewardInputs& in) {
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

double WeightedReward(const robot::RewardSpec& s, const RewardVector& r) {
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

Termination TerminationCause(const robot::TerminationSpec& t, bool planar, const RewardInputs& in) {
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

Termination FallCause(const robot::TerminationSpec& t, bool planar, const RewardInputs& in) {
  if (!(in.height > t.min_height && in.height < t.max_height)) return Termination::kHeight;
  if (!(std::abs(in.pitch) < t.max_pitch)) return Termination::kPitch;
  if (!planar && !(std::abs(in.roll) < t.max_roll)) return Termination::kRoll;
  return Termination::kNone;
}

}  // namespace cascade::train
