// Tests for the reward (13) and the early termination (27): every term of the reward and
// every bound of the termination checked against numbers worked out by hand with Cassie's
// values (rho_v 1e-3, epsilon 1e-5, e_vx 0.1, e_vy 0.2, q_z^d 0.91, e_qz 0.05, rho_d 0.01,
// COM radius 0.1, feet 0.2 .. 0.4; termination angles 0.5 rad, rates 2 rad/s, height
// 0.8 .. 1.2 m), plus DescribeEndings, the one-line summary of why episodes ended.
#include "cascade/train/reward.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <set>
#include <string>
#include <utility>

#include "cascade/train/trainer.h"
#include "support/robots.h"

namespace cascade::train {
namespace {

// Loose enough for the rounding of a few operations, tight against any wrong formula.
constexpr double kTolerance = 1e-12;

// Loaded once: every test reads the same shipped Cassie description.
const robot::RobotDescription& Cassie() {
  static const robot::RobotDescription description = test::LoadAsset("cassie").description;
  return description;
}

const RewardSpec& CassieReward() {
  static const RewardSpec reward = RewardSpecOf(Cassie());
  return reward;
}
const TerminationSpec& CassieTermination() {
  static const TerminationSpec termination = TerminationSpecOf(Cassie());
  return termination;
}

double Term(const RewardInputs& in, RewardTerm term) {
  return RewardTerms(CassieReward(), in)[static_cast<size_t>(term)];
}

// The hand computations below rely on these values; if robot.toml changes they must be
// redone, so say so here rather than through a dozen puzzling failures.
TEST(RewardTest, CassieSpecHasTheValuesTheHandComputationsUse) {
  const RewardSpec& s = CassieReward();
  EXPECT_EQ(s.rho_v, 1e-3);
  EXPECT_EQ(s.epsilon, 1e-5);
  EXPECT_EQ(s.e_vx, 0.1);
  EXPECT_EQ(s.e_vy, 0.2);
  EXPECT_EQ(s.height, 0.91);
  EXPECT_EQ(s.e_qz, 0.05);
  EXPECT_EQ(s.rho_d, 0.01);
  EXPECT_EQ(s.com_radius, 0.1);
  EXPECT_EQ(s.feet_min, 0.2);
  EXPECT_EQ(s.feet_max, 0.4);
  const std::array<double, 9> weights{0.8, 0.2, 0.1, 0.01, 0.1, 0.5, 0.5, 5, 0};
  EXPECT_EQ(s.weights, weights);

  const TerminationSpec& t = CassieTermination();
  EXPECT_EQ(t.max_roll, 0.5);
  EXPECT_EQ(t.max_pitch, 0.5);
  EXPECT_EQ(t.max_yaw, 0.5);
  EXPECT_EQ(t.max_roll_rate, 2);
  EXPECT_EQ(t.max_pitch_rate, 2);
  EXPECT_EQ(t.max_yaw_rate, 2);
  EXPECT_EQ(t.min_height, 0.8);
  EXPECT_EQ(t.max_height, 1.2);
  EXPECT_EQ(t.feet_min, 0.2);
  EXPECT_EQ(t.feet_max, 0.4);
  EXPECT_FALSE(Cassie().planar);
}

// r_vx with the error e = vbar_x - vx_cmd; the command is nonzero so that a term using
// vbar alone (or the command alone) would fail.
double VelocityX(double error) {
  RewardInputs in;
  in.vx_cmd = 0.5;
  in.vbar_x = 0.5 + error;
  return Term(in, kRewardVx);
}

double VelocityY(double error) {
  RewardInputs in;
  in.vy_cmd = -0.25;
  in.vbar_y = -0.25 + error;
  return Term(in, kRewardVy);
}

TEST(RewardTest, VelocityXInsideTheBandIsSharpAndAtLeastOne) {
  EXPECT_NEAR(VelocityX(0), 100, 1e-9);          // rho_v / epsilon = 1e-3 / 1e-5.
  EXPECT_NEAR(VelocityX(1e-4), 1e-3 / 1.1e-4, 1e-9);  // 9.0909..., still above the floor of 1.
  EXPECT_EQ(VelocityX(0.05), 1);                  // 1e-3 / 0.05001 = 0.02, raised to 1.
  EXPECT_EQ(VelocityX(0.0999), 1);                // Just inside e_vx = 0.1.
}

TEST(RewardTest, VelocityBandEdgeIsInside) {
  // With a zero command the error is exactly the band's own number.
  RewardInputs in;
  in.vbar_x = 0.1;
  in.vbar_y = -0.2;
  const RewardVector r = RewardTerms(CassieReward(), in);
  EXPECT_EQ(r[kRewardVx], 1);
  EXPECT_EQ(r[kRewardVy], 1);
}

TEST(RewardTest, VelocityXOutsideTheBandIsMinusRhoOverErrorSquared) {
  EXPECT_NEAR(VelocityX(0.3), -1e-3 / 0.09, 1e-12);  // -0.01111...
  EXPECT_NEAR(VelocityX(1.0), -1e-3, 1e-12);
  EXPECT_NEAR(VelocityX(0.1001), -1e-3 / (0.1001 * 0.1001), 1e-9);  // Just outside: about -0.0998.
}

TEST(RewardTest, VelocityOutsideSlopeGrowsThePenaltyWithTheError) {
  RewardSpec spec = CassieReward();
  spec.velocity_outside_slope = 2;
  RewardInputs in;
  in.vbar_x = 0.3;   // 0.2 m/s beyond e_vx = 0.1.
  in.vbar_y = -0.5;  // 0.3 m/s beyond e_vy = 0.2.
  const RewardVector r = RewardTerms(spec, in);
  EXPECT_NEAR(r[kRewardVx], -1e-3 / 0.01 - 2 * 0.2, 1e-12);
  EXPECT_NEAR(r[kRewardVy], -1e-3 / 0.04 - 2 * 0.3, 1e-12);
  in.vbar_x = 0.1;  // The band edge is still inside.
  EXPECT_EQ(RewardTerms(spec, in)[kRewardVx], 1);
  in.vbar_x = 0.2;  // Closer to the band scores higher, unlike (14)'s -rho_v / e^2.
  EXPECT_GT(RewardTerms(spec, in)[kRewardVx], r[kRewardVx]);
}

TEST(RewardTest, VelocityXIsSymmetricInTheSignOfTheError) {
  for (double error : {0.0, 1e-4, 0.05, 0.3, 1.0}) {
    EXPECT_NEAR(VelocityX(-error), VelocityX(error), 1e-9) << "error " << error;
  }
  // The concrete values too: a signed error in the sharp branch would give -100 here.
  EXPECT_EQ(VelocityX(-0.05), 1);
  EXPECT_NEAR(VelocityX(-0.3), -1e-3 / 0.09, 1e-12);
}

TEST(RewardTest, VelocityYUsesItsOwnWiderBand) {
  EXPECT_NEAR(VelocityY(0), 100, 1e-9);
  EXPECT_EQ(VelocityY(0.15), 1);     // Inside e_vy = 0.2 though outside e_vx = 0.1.
  EXPECT_EQ(VelocityY(-0.15), 1);
  EXPECT_NEAR(VelocityY(0.3), -1e-3 / 0.09, 1e-12);
  EXPECT_NEAR(VelocityY(-0.3), -1e-3 / 0.09, 1e-12);
}

TEST(RewardTest, VelocityTermsReadOnlyTheirOwnAxis) {
  RewardInputs in;
  in.vbar_x = 0.3;  // e_x = 0.3: outside its band.
  in.vbar_y = 0;    // e_y = 0: the sharp peak.
  const RewardVector r = RewardTerms(CassieReward(), in);
  EXPECT_NEAR(r[kRewardVx], -1e-3 / 0.09, 1e-12);
  EXPECT_NEAR(r[kRewardVy], 100, 1e-9);
}

double Height(double height) {
  RewardInputs in;
  in.height = height;
  return Term(in, kRewardHeight);
}

TEST(RewardTest, HeightInsideTheBandIsTheRatioSquaredPeakingAtTheNominalHeight) {
  EXPECT_EQ(Height(0.91), 1);
  EXPECT_NEAR(Height(0.93), (0.91 / 0.93) * (0.91 / 0.93), kTolerance);  // 0.95745...
  EXPECT_NEAR(Height(0.89), (0.89 / 0.91) * (0.89 / 0.91), kTolerance);  // 0.95653...
  EXPECT_NEAR(Height(0.95), 0.8281 / 0.9025, kTolerance);               // 0.91756..., near the edge.
  // Below 1 on both sides: the nominal height is the unique maximum.
  EXPECT_LT(Height(0.92), 1);
  EXPECT_LT(Height(0.90), 1);
}

TEST(RewardTest, HeightOutsideTheBandIsMinusTheErrorSquared) {
  EXPECT_NEAR(Height(1.0), -0.0081, kTolerance);   // dz = 0.09.
  EXPECT_NEAR(Height(0.8), -0.0121, kTolerance);   // dz = -0.11.
  EXPECT_NEAR(Height(0.0), -0.8281, kTolerance);   // Fallen: dz = -0.91.
}

TEST(RewardTest, TorqueIsMinusTheNormalizedControlSquared) {
  RewardInputs in;
  EXPECT_EQ(Term(in, kRewardTorque), 0);
  in.control_squared = 2.5;
  EXPECT_EQ(Term(in, kRewardTorque), -2.5);
}

double Com(double distance) {
  RewardInputs in;
  in.com_to_feet = distance;
  return Term(in, kRewardCom);
}

TEST(RewardTest, ComInsideTheRadiusIsRhoOverDistanceCappedAtOne) {
  EXPECT_EQ(Com(0), 1);           // rho_d / max(0, rho_d): capped, not infinite.
  EXPECT_EQ(Com(0.005), 1);       // Closer than rho_d = 0.01 still gives 1.
  EXPECT_EQ(Com(0.01), 1);
  EXPECT_NEAR(Com(0.05), 0.2, kTolerance);  // 0.01 / 0.05.
  EXPECT_NEAR(Com(0.1), 0.1, kTolerance);   // On the radius: still inside.
}

TEST(RewardTest, ComOutsideTheRadiusIsMinusTheExcessSquaredOverRho) {
  EXPECT_NEAR(Com(0.15), -0.25, kTolerance);  // -(0.05)^2 / 0.01.
  EXPECT_NEAR(Com(0.3), -4, kTolerance);      // -(0.2)^2 / 0.01.
}

TEST(RewardTest, AngleIsMinusTheSumOfSquaredRollPitchAndYawError) {
  RewardInputs in;
  EXPECT_EQ(Term(in, kRewardAngle), 0);
  in.roll = 0.1;
  in.pitch = -0.2;
  in.yaw_error = 0.3;
  EXPECT_NEAR(Term(in, kRewardAngle), -0.14, kTolerance);  // -(0.01 + 0.04 + 0.09).
  in.yaw_error = -0.3;  // Signs do not matter.
  EXPECT_NEAR(Term(in, kRewardAngle), -0.14, kTolerance);
}

TEST(RewardTest, AngularVelocityIsMinusTheSumOfSquaredRates) {
  RewardInputs in;
  EXPECT_EQ(Term(in, kRewardAngularVelocity), 0);
  in.roll_rate = 1;
  in.pitch_rate = -2;
  in.yaw_rate = 0.5;
  EXPECT_NEAR(Term(in, kRewardAngularVelocity), -5.25, kTolerance);  // -(1 + 4 + 0.25).
  // Angles are not rates: they leave this term alone.
  in.roll = 0.4;
  EXPECT_NEAR(Term(in, kRewardAngularVelocity), -5.25, kTolerance);
}

double FeetDistance(double distance) {
  RewardInputs in;
  in.feet_distance = distance;
  return Term(in, kRewardFeetDistance);
}

TEST(RewardTest, FeetDistanceIsZeroInsideItsRange) {
  EXPECT_EQ(FeetDistance(0.2), 0);
  EXPECT_EQ(FeetDistance(0.3), 0);
  EXPECT_EQ(FeetDistance(0.4), 0);
}

TEST(RewardTest, FeetDistanceOutsideIsMinusTheExcessOverTheNearerBoundSquared) {
  EXPECT_NEAR(FeetDistance(0.1), -0.01, kTolerance);     // Too close: -(0.1 - 0.2)^2.
  EXPECT_NEAR(FeetDistance(0.0), -0.04, kTolerance);     // Feet together: -(0.2)^2.
  EXPECT_NEAR(FeetDistance(0.55), -0.0225, kTolerance);  // Too wide: -(0.55 - 0.4)^2.
}

TEST(RewardTest, StanceFootIsMinusItsSquaredSpeed) {
  RewardInputs in;
  EXPECT_EQ(Term(in, kRewardStanceFoot), 0);
  in.stance_foot_speed2 = 0.7;
  EXPECT_EQ(Term(in, kRewardStanceFoot), -0.7);
}

// A walking step's worth of inputs that gives every term a distinct, known value, so
// a term written into the wrong slot shows.
TEST(RewardTest, AllNineTermsAtOnce) {
  RewardInputs in;
  in.vx_cmd = 0.5;
  in.vbar_x = 0.8;  // e = 0.3: -1e-3 / 0.09.
  in.vbar_y = 0;    // e = 0: 100.
  in.height = 1.0;  // -0.0081.
  in.control_squared = 2.5;
  in.com_to_feet = 0.05;  // 0.2.
  in.roll = 0.1;
  in.pitch = -0.2;
  in.yaw_error = 0.3;  // -0.14.
  in.roll_rate = 1;
  in.pitch_rate = -2;
  in.yaw_rate = 0.5;  // -5.25.
  in.feet_distance = 0.55;  // -0.0225.
  in.stance_foot_speed2 = 0.7;
  const RewardVector expected{-1e-3 / 0.09, 100, -0.0081, -2.5, 0.2, -0.14, -5.25, -0.0225, -0.7};
  const RewardVector r = RewardTerms(CassieReward(), in);
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR(r[i], expected[i], 1e-9) << RewardTermName(static_cast<int>(i));
  }
}

TEST(RewardTest, WeightedRewardIsTheDotProductWithTheWeights) {
  const RewardVector terms{1, 2, 3, 4, 5, 6, 7, 8, 9};
  // 0.8 + 0.4 + 0.3 + 0.04 + 0.5 + 3 + 3.5 + 40 + 0.
  EXPECT_NEAR(WeightedReward(CassieReward(), terms), 48.54, kTolerance);
  EXPECT_EQ(WeightedReward(CassieReward(), RewardVector{}), 0);
}

TEST(RewardTest, WeightedRewardPicksEachWeightWithItsOwnTerm) {
  // Distinct weights, the last one nonzero (Cassie's r_stf weight is 0, which would hide a
  // sum that stops one term short).
  RewardSpec spec;
  spec.weights = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  for (int k = 0; k < kRewardTerms; ++k) {
    RewardVector unit{};
    unit[static_cast<size_t>(k)] = 1;
    EXPECT_EQ(WeightedReward(spec, unit), static_cast<double>(k + 1)) << RewardTermName(k);
  }
  RewardVector halves{};
  halves.fill(-0.5);
  EXPECT_EQ(WeightedReward(spec, halves), -22.5);  // -0.5 * 45.
}

TEST(RewardTest, TermNamesFollowTheOrderOfEquation13) {
  const char* const expected[] = {"r_vx", "r_vy", "r_h", "r_u", "r_com", "r_ang", "r_angvel", "r_fd", "r_stf"};
  ASSERT_EQ(std::size(expected), static_cast<size_t>(kRewardTerms));
  for (int k = 0; k < kRewardTerms; ++k) EXPECT_STREQ(RewardTermName(k), expected[k]) << k;
  EXPECT_STREQ(RewardTermName(kRewardVx), "r_vx");
  EXPECT_STREQ(RewardTermName(kRewardStanceFoot), "r_stf");
  EXPECT_STREQ(RewardTermName(-1), "?");
  EXPECT_STREQ(RewardTermName(kRewardTerms), "?");
  EXPECT_STREQ(RewardTermName(100), "?");
}

// Standing tall with the feet apart, everything else still: inside every bound of (27).
RewardInputs Nominal() {
  RewardInputs in;
  in.height = 0.95;
  in.feet_distance = 0.3;
  return in;
}

Termination CassieCause(const RewardInputs& in, bool planar = false) {
  return TerminationCause(CassieTermination(), planar, in);
}

TEST(TerminationTest, NominalInputRunsOn) {
  EXPECT_EQ(CassieCause(Nominal()), Termination::kNone);
  EXPECT_FALSE(Terminated(CassieTermination(), false, Nominal()));
  EXPECT_EQ(CassieCause(Nominal(), /*planar=*/true), Termination::kNone);
}

TEST(TerminationTest, JustInsideEveryBoundRunsOn) {
  RewardInputs in = Nominal();
  in.height = 0.81;
  EXPECT_EQ(CassieCause(in), Termination::kNone);
  in.height = 1.19;
  EXPECT_EQ(CassieCause(in), Termination::kNone);
  in.feet_distance = 0.21;
  EXPECT_EQ(CassieCause(in), Termination::kNone);
  in.feet_distance = 0.39;
  in.roll = -0.49;
  in.pitch = 0.49;
  in.yaw_error = -0.49;
  in.roll_rate = 1.9;
  in.pitch_rate = -1.9;
  in.yaw_rate = 1.9;
  EXPECT_EQ(CassieCause(in), Termination::kNone);
}

struct Violation {
  const char* name;
  void (*apply)(RewardInputs*);
  Termination cause;
};

// Each bound of (27) broken on its own; angles and rates on both sides.
const Violation kViolations[] = {
    {"height_low", [](RewardInputs* in) { in->height = 0.79; }, Termination::kHeight},
    {"height_high", [](RewardInputs* in) { in->height = 1.21; }, Termination::kHeight},
    {"height_fallen", [](RewardInputs* in) { in->height = 0.2; }, Termination::kHeight},
    {"pitch_forward", [](RewardInputs* in) { in->pitch = 0.6; }, Termination::kPitch},
    {"pitch_back", [](RewardInputs* in) { in->pitch = -0.6; }, Termination::kPitch},
    {"pitch_rate_up", [](RewardInputs* in) { in->pitch_rate = 2.5; }, Termination::kPitchRate},
    {"pitch_rate_down", [](RewardInputs* in) { in->pitch_rate = -2.5; }, Termination::kPitchRate},
    {"feet_too_close", [](RewardInputs* in) { in->feet_distance = 0.15; }, Termination::kFeetDistance},
    {"feet_too_wide", [](RewardInputs* in) { in->feet_distance = 0.45; }, Termination::kFeetDistance},
    {"roll_left", [](RewardInputs* in) { in->roll = 0.6; }, Termination::kRoll},
    {"roll_right", [](RewardInputs* in) { in->roll = -0.6; }, Termination::kRoll},
    {"yaw_left", [](RewardInputs* in) { in->yaw_error = 0.6; }, Termination::kYaw},
    {"yaw_right", [](RewardInputs* in) { in->yaw_error = -0.6; }, Termination::kYaw},
    {"roll_rate_up", [](RewardInputs* in) { in->roll_rate = 2.5; }, Termination::kRollRate},
    {"roll_rate_down", [](RewardInputs* in) { in->roll_rate = -2.5; }, Termination::kRollRate},
    {"yaw_rate_up", [](RewardInputs* in) { in->yaw_rate = 2.5; }, Termination::kYawRate},
    {"yaw_rate_down", [](RewardInputs* in) { in->yaw_rate = -2.5; }, Termination::kYawRate},
};

bool OutOfPlane(Termination cause) {
  return cause == Termination::kRoll || cause == Termination::kYaw || cause == Termination::kRollRate ||
         cause == Termination::kYawRate;
}

TEST(TerminationTest, EachBoundAloneGivesItsOwnCause) {
  for (const Violation& v : kViolations) {
    RewardInputs in = Nominal();
    v.apply(&in);
    EXPECT_EQ(CassieCause(in), v.cause) << v.name << " gave " << TerminationName(CassieCause(in));
    EXPECT_TRUE(Terminated(CassieTermination(), false, in)) << v.name;
  }
}

TEST(TerminationTest, PlanarRobotIgnoresRollAndYawButNotTheRest) {
  robot::RobotDescription planar = Cassie();
  planar.planar = true;
  for (const Violation& v : kViolations) {
    RewardInputs in = Nominal();
    in.pitch = 0.1;  // Walking pitches a little: the out-of-plane bounds must stay off regardless.
    v.apply(&in);
    const Termination expected = OutOfPlane(v.cause) ? Termination::kNone : v.cause;
    EXPECT_EQ(TerminationCause(CassieTermination(), planar.planar, in), expected) << v.name;
    EXPECT_EQ(Terminated(CassieTermination(), planar.planar, in), expected != Termination::kNone) << v.name;
  }
}

// Cassie's bounds repeat (0.5 for every angle, 2 for every rate), which would hide a check
// reading its neighbour's limit; here every limit differs.
TEST(TerminationTest, EachBoundReadsItsOwnLimit) {
  TerminationSpec spec;
  spec.max_roll = 0.1;
  spec.max_pitch = 0.2;
  spec.max_yaw = 0.3;
  spec.max_roll_rate = 1;
  spec.max_pitch_rate = 2;
  spec.max_yaw_rate = 3;
  spec.min_height = 0.5;
  spec.max_height = 1.5;
  spec.feet_min = 0.1;
  spec.feet_max = 0.6;
  RewardInputs base;
  base.height = 1.0;
  base.feet_distance = 0.35;
  struct Bound {
    const char* name;
    double RewardInputs::*field;
    double inside, outside;
    Termination cause;
  };
  const Bound bounds[] = {
      {"height_low", &RewardInputs::height, 0.51, 0.49, Termination::kHeight},
      {"height_high", &RewardInputs::height, 1.49, 1.51, Termination::kHeight},
      {"pitch", &RewardInputs::pitch, -0.19, -0.21, Termination::kPitch},
      {"pitch_rate", &RewardInputs::pitch_rate, 1.9, 2.1, Termination::kPitchRate},
      {"feet_low", &RewardInputs::feet_distance, 0.11, 0.09, Termination::kFeetDistance},
      {"feet_high", &RewardInputs::feet_distance, 0.59, 0.61, Termination::kFeetDistance},
      {"roll", &RewardInputs::roll, 0.09, 0.11, Termination::kRoll},
      {"yaw", &RewardInputs::yaw_error, -0.29, -0.31, Termination::kYaw},
      {"roll_rate", &RewardInputs::roll_rate, -0.9, -1.1, Termination::kRollRate},
      {"yaw_rate", &RewardInputs::yaw_rate, 2.9, 3.1, Termination::kYawRate},
  };
  for (const Bound& b : bounds) {
    RewardInputs in = base;
    in.*b.field = b.inside;
    EXPECT_EQ(TerminationCause(spec, false, in), Termination::kNone) << b.name << " " << b.inside;
    in.*b.field = b.outside;
    EXPECT_EQ(TerminationCause(spec, false, in), b.cause) << b.name << " " << b.outside;
  }
}

TEST(TerminationTest, FirstViolatedBoundInCheckOrderWins) {
  RewardInputs in = Nominal();
  in.yaw_rate = 3;
  EXPECT_EQ(CassieCause(in), Termination::kYawRate);
  in.roll = 0.7;
  EXPECT_EQ(CassieCause(in), Termination::kRoll);
  in.feet_distance = 0.1;
  EXPECT_EQ(CassieCause(in), Termination::kFeetDistance);
  in.pitch = 0.7;
  EXPECT_EQ(CassieCause(in), Termination::kPitch);
  in.height = 0.5;
  EXPECT_EQ(CassieCause(in), Termination::kHeight);
}

TEST(TerminationTest, NotANumberTerminates) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  RewardInputs in = Nominal();
  in.height = nan;
  EXPECT_EQ(CassieCause(in), Termination::kHeight);
  EXPECT_EQ(CassieCause(in, /*planar=*/true), Termination::kHeight);
  // A diverged state elsewhere must not pass the bounds either.
  in = Nominal();
  in.pitch = nan;
  EXPECT_EQ(CassieCause(in), Termination::kPitch);
  in = Nominal();
  in.roll_rate = nan;
  EXPECT_EQ(CassieCause(in), Termination::kRollRate);
}

TEST(TerminationTest, NamesOfEveryCause) {
  EXPECT_STREQ(TerminationName(Termination::kNone), "none");
  EXPECT_STREQ(TerminationName(Termination::kHeight), "height");
  EXPECT_STREQ(TerminationName(Termination::kPitch), "pitch");
  EXPECT_STREQ(TerminationName(Termination::kPitchRate), "pitch_rate");
  EXPECT_STREQ(TerminationName(Termination::kFeetDistance), "feet_distance");
  EXPECT_STREQ(TerminationName(Termination::kRoll), "roll");
  EXPECT_STREQ(TerminationName(Termination::kYaw), "yaw");
  EXPECT_STREQ(TerminationName(Termination::kRollRate), "roll_rate");
  EXPECT_STREQ(TerminationName(Termination::kYawRate), "yaw_rate");
  EXPECT_STREQ(TerminationName(Termination::kUnstable), "unstable");
  // kTerminationKinds counts them all, each with its own name (logs are keyed by name).
  std::set<std::string> names;
  for (int k = 0; k < kTerminationKinds; ++k) names.insert(TerminationName(static_cast<Termination>(k)));
  EXPECT_EQ(names.size(), static_cast<size_t>(kTerminationKinds));
  EXPECT_EQ(names.count("unknown"), 0u);
}

std::array<int, kTerminationKinds> Endings(std::initializer_list<std::pair<Termination, int>> counts) {
  std::array<int, kTerminationKinds> endings{};
  for (const auto& [cause, n] : counts) endings[static_cast<size_t>(cause)] = n;
  return endings;
}

TEST(DescribeEndingsTest, AllRanToTheEnd) {
  EXPECT_EQ(DescribeEndings(Endings({{Termination::kNone, 24}})), "24 of 24 ran to the end");
}

TEST(DescribeEndingsTest, EarlyEndingsListedByCauseInOrder) {
  const auto endings =
      Endings({{Termination::kNone, 15}, {Termination::kFeetDistance, 6}, {Termination::kRollRate, 3}});
  EXPECT_EQ(DescribeEndings(endings), "9 of 24 ended early (feet_distance 6, roll_rate 3)");
}

TEST(DescribeEndingsTest, AllEndedEarly) {
  const auto endings = Endings({{Termination::kHeight, 2}, {Termination::kUnstable, 1}});
  EXPECT_EQ(DescribeEndings(endings), "3 of 3 ended early (height 2, unstable 1)");
}

}  // namespace
}  // namespace cascade::train
