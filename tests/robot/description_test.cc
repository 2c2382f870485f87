// Tests for robot descriptions: parsing, validation against the model (each bad file gets
// a one-line "<file>: <key>: <problem>" message) and the write/parse round trip.
#include "cascade/robot/description.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "cascade/control/balance.h"
#include "cascade/control/regulator.h"
#include "cascade/robot/robot_model.h"
#include "cascade/train/episode.h"
#include "support/test_support.h"

namespace cascade::robot {
namespace {

using Edits = std::vector<std::pair<std::string, std::string>>;

// Replaces `from` (which must occur exactly once) by `to`.
void ReplaceOnce(std::string* text, const std::string& from, const std::string& to) {
  const size_t at = text->find(from);
  ASSERT_NE(at, std::string::npos) << "not in robot.toml: " << from;
  ASSERT_EQ(text->find(from, at + 1), std::string::npos) << "ambiguous edit: " << from;
  text->replace(at, from.size(), to);
}

// A copy of the real Cassie (robot.toml edited, robot.xml as shipped) in a temp folder.
class BadCassieTest : public ::testing::Test {
 protected:
  void SetUp() override {
    toml_ = test::ReadText(test::RobotDir("cassie") + "/robot.toml");
    std::filesystem::copy_file(test::RobotDir("cassie") + "/robot.xml", dir_ / "robot.xml");
  }

  // Applies the edits, writes robot.toml and loads the folder; returns LoadRobot's error.
  std::string Load(const Edits& edits) {
    std::string text = toml_;
    for (const auto& [from, to] : edits) ReplaceOnce(&text, from, to);
    test::WriteText(path(), text);
    RobotAsset asset;
    std::string error;
    const bool ok = train::LoadCheckedRobot(dir_.path().string(), &asset, &error);
    EXPECT_FALSE(ok) << "the edited description loaded";
    EXPECT_FALSE(error.empty());
    EXPECT_EQ(error.find('\n'), std::string::npos) << "not one line: " << error;
    return error;
  }

  std::string path() const { return dir_ / "robot.toml"; }

  // Asserts the message is "<file>: <key>: <problem...>".
  void ExpectMessage(const std::string& error, const std::string& key, const std::string& problem) {
    EXPECT_EQ(error.rfind(path() + ": " + key + ": ", 0), 0u) << error;
    EXPECT_NE(error.find(problem), std::string::npos) << error;
  }

  std::string toml_;
  test::TempDir dir_;
};

TEST_F(BadCassieTest, UneditedCopyLoads) {
  test::WriteText(path(), toml_);
  RobotAsset asset;
  std::string error;
  ASSERT_TRUE(LoadRobot(dir_.path().string(), &asset, &error)) << error;
  EXPECT_EQ(asset.description.name, "cassie");
  EXPECT_EQ(asset.description_path, path());
}

TEST_F(BadCassieTest, MalformedTomlGivesLineNumber) {
  const std::string error = Load({{"name = \"cassie\"", "name = \"cassie"}});
  // The name line is line 5 of the shipped file.
  EXPECT_EQ(error.rfind(path() + ":5: ", 0), 0u) << error;
}

TEST_F(BadCassieTest, UnknownKeyIsRejected) {
  const std::string error = Load({{"rho_v = 1e-3", "rho_vv = 1"}});
  ExpectMessage(error, "reward.rho_vv", "unknown key");
}

TEST_F(BadCassieTest, UnknownTableIsRejected) {
  const std::string error = Load({{"foot_moment_weight = 10", "foot_moment_weight = 10\n[standing]\nkp = 1"}});
  ExpectMessage(error, "standing.kp", "unknown key");
}

TEST_F(BadCassieTest, WrongTypeIsRejected) {
  const std::string error = Load({{"nominal_height = 1.006", "nominal_height = \"tall\""}});
  ExpectMessage(error, "robot.nominal_height", "expected a number");
  const std::string error2 = Load({{"planar = false", "planar = 0"}});
  ExpectMessage(error2, "robot.planar", "expected true or false");
  const std::string error3 = Load({{"weights = [0.8, 0.2, 0.1, 0.01, 0.1, 0.5, 0.5, 5, 0]", "weights = [0.8, 0.2]"}});
  ExpectMessage(error3, "reward.weights", "expected an array of 9 finite numbers");
  // No number of a robot description may be nan or infinite, whichever layer reads it.
  ExpectMessage(Load({{"kp_torso_roll = 2500", "kp_torso_roll = nan"}}), "regulator.kp_torso_roll",
                "expected a finite number (got nan)");
  ExpectMessage(Load({{"rho_v = 1e-3", "rho_v = -inf"}}), "reward.rho_v", "expected a finite number (got -inf)");
  ExpectMessage(Load({{"kp_com = 40", "kp_com = inf"}}), "stand.kp_com", "expected a finite number (got inf)");
  ExpectMessage(Load({{"rho_v = 1e-3", "rho_v = 1e-3\nvelocity_outside_slope = -1"}}),
                "reward.velocity_outside_slope", "must be 0");
  ExpectMessage(Load({{"rho_v = 1e-3", "rho_v = 1e-3\nguard_hold = -0.5"}}), "reward.guard_hold", "must be 0");
  ExpectMessage(Load({{"rho_v = 1e-3", "rho_v = 1e-3\nshort_step = -1"}}), "reward.short_step", "must be 0");
  ExpectMessage(Load({{"rho_v = 1e-3", "rho_v = 1e-3\nshort_step = 0.5\nshort_step_phase = 2"}}),
                "reward.short_step_phase", "must be in (gait.min_phase, gait.max_phase]");
  ExpectMessage(Load({{"rho_v = 1e-3", "rho_v = 1e-3\nshort_step = 0.5\nshort_step_phase = 0.5"}}),
                "reward.short_step_phase", "must be in (gait.min_phase, gait.max_phase]");
  ExpectMessage(Load({{"rho_v = 1e-3", "rho_v = 1e-3\nlong_step = -1"}}), "reward.long_step", "must be 0");
  ExpectMessage(Load({{"rho_v = 1e-3", "rho_v = 1e-3\nlong_step = 1\nshort_step_phase = 0.5"}}),
                "reward.short_step_phase", "must be in (gait.min_phase, gait.max_phase]");
  ExpectMessage(Load({{"rho_v = 1e-3", "rho_v = 1e-3\nvelocity_steps = 1.5"}}), "reward.velocity_steps",
                "must be a whole number");
  ExpectMessage(Load({{"velocity_window = 0.2", "velocity_window = 0.2\nvelocity_steps = -1"}}),
                "regulator.velocity_steps", "must be a whole number");
  // Off, the phase is not checked: a max_phase below it still loads.
  std::string text = toml_;
  ReplaceOnce(&text, "max_phase = 1.5", "max_phase = 0.7");
  test::WriteText(path(), text);
  RobotAsset asset;
  std::string load_error;
  EXPECT_TRUE(train::LoadCheckedRobot(dir_.path().string(), &asset, &load_error)) << load_error;
}

TEST_F(BadCassieTest, JointNotInModelIsRejected) {
  const std::string error = Load({{"knee = \"left_knee\"", "knee = \"nope\""}});
  ExpectMessage(error, "joints.left.knee", "no joint named 'nope'");
}

TEST_F(BadCassieTest, MissingRequiredRoleIsRejected) {
  const std::string error = Load({{"hip_pitch = \"left_hip_pitch\"\n", ""}});
  ExpectMessage(error, "joints.left.hip_pitch", "required");
}

TEST_F(BadCassieTest, MissingFootSiteIsRejected) {
  const std::string error = Load({{"foot_site = \"right_foot_mid\"\n", ""}});
  ExpectMessage(error, "joints.right.foot_site", "required");
  const std::string error2 = Load({{"foot_site = \"left_foot_mid\"", "foot_site = \"left_sole\""}});
  ExpectMessage(error2, "joints.left.foot_site", "no site named 'left_sole'");
}

TEST_F(BadCassieTest, MissingFootGeomIsRejected) {
  const std::string error = Load({{"foot_geoms = [\"left_foot\"]", "foot_geoms = [\"left_sole\"]"}});
  ExpectMessage(error, "joints.left.foot_geoms", "no geom named 'left_sole'");
  // An empty list is no list: the foot body's collision geoms (robot_model_test). The
  // description is refused only when that body has none.
  std::string xml = test::ReadText(dir_ / "robot.xml");
  ReplaceOnce(&xml, "<geom name=\"right_foot\" class=\"collision\"",
              "<geom name=\"right_foot\" class=\"collision\" contype=\"0\" conaffinity=\"0\"");
  test::WriteText(dir_ / "robot.xml", xml);
  const std::string error2 = Load({{"foot_geoms = [\"right_foot\"]", "foot_geoms = []"}});
  ExpectMessage(error2, "joints.right.foot_geoms", "not given, and body 'right_foot' has no collision geom");
}

TEST_F(BadCassieTest, ActuatorMissingFromDescriptionIsRejected) {
  const std::string error = Load({{"left_toe = { torque_limit = 45.0, kp = 50, kd = 5 }\n", ""}});
  ExpectMessage(error, "actuators", "the model has 10 actuators, the description lists 9");
}

TEST_F(BadCassieTest, ActuatorExtraToDescriptionIsRejected) {
  const std::string error = Load({{"right_toe = { torque_limit = 45.0, kp = 50, kd = 5 }",
                                   "right_toe = { torque_limit = 45.0, kp = 50, kd = 5 }\n"
                                   "right_ankle = { torque_limit = 45.0, kp = 50, kd = 5 }"}});
  ExpectMessage(error, "actuators", "the model has 10 actuators, the description lists 11");
  // Same count, but one name the model does not have.
  const std::string error2 =
      Load({{"right_toe = { torque_limit", "right_ankle = { torque_limit"}});
  ExpectMessage(error2, "actuators.right_ankle", "no actuator named 'right_ankle'");
}

TEST_F(BadCassieTest, TorqueLimitAboveGearTimesCtrlrangeIsRejected) {
  // left_toe: gear 50 x ctrlrange 0.9 = 45 N m.
  const std::string error = Load({{"left_toe = { torque_limit = 45.0,", "left_toe = { torque_limit = 46.0,"}});
  ExpectMessage(error, "actuators.left_toe.torque_limit", "46 N m exceeds the model's gear x ctrlrange = 45 N m");
  const std::string error2 = Load({{"left_toe = { torque_limit = 45.0,", "left_toe = { torque_limit = 0,"}});
  ExpectMessage(error2, "actuators.left_toe.torque_limit", "must be positive");
}

TEST_F(BadCassieTest, NegativeGainIsRejected) {
  const std::string error = Load({{"left_knee = { torque_limit = 195.2, kp = 400, kd = 15 }",
                                   "left_knee = { torque_limit = 195.2, kp = -400, kd = 15 }"}});
  ExpectMessage(error, "actuators.left_knee", "kp and kd must be >= 0");
  const std::string error2 = Load({{"right_knee = { torque_limit = 195.2, kp = 400, kd = 15 }",
                                    "right_knee = { torque_limit = 195.2, kp = 400, kd = -1 }"}});
  ExpectMessage(error2, "actuators.right_knee", "kp and kd must be >= 0");
}

TEST_F(BadCassieTest, SymmetrySignNotPlusMinusOneIsRejected) {
  const std::string error = Load({{"right = \"right_hip_yaw\"\nsign = -1", "right = \"right_hip_yaw\"\nsign = 0.5"}});
  ExpectMessage(error, "symmetry[1].sign", "must be 1 or -1, got 0.5");
}

TEST_F(BadCassieTest, JointInTwoSymmetryPairsIsRejected) {
  const std::string error = Load({{"right = \"right_hip_yaw\"", "right = \"right_hip_roll\""}});
  ExpectMessage(error, "symmetry[1]", "joint 'right_hip_roll' appears in more than one pair");
}

TEST_F(BadCassieTest, SymmetryJointNotInModelIsRejected) {
  const std::string error = Load({{"left = \"left_toe\"", "left = \"left_ankle\""}});
  ExpectMessage(error, "symmetry[4]", "no joint named 'left_ankle'");
}

TEST_F(BadCassieTest, TerminationMinHeightNotBelowMaxIsRejected) {
  const std::string error = Load({{"min_height = 0.8", "min_height = 1.2"}});
  ExpectMessage(error, "termination.min_height", "1.2 must be below termination.max_height 1.2");
}

TEST_F(BadCassieTest, NegativeCommandAccelerationIsRejected) {
  const std::string error = Load({{"command_acceleration = 0.5", "command_acceleration = -1"}});
  ExpectMessage(error, "gait.command_acceleration", "must be finite and >= 0");
}

TEST_F(BadCassieTest, TimestepOutsideItsRangeIsRejected) {
  const std::string xml = test::ReadText(test::RobotDir("cassie") + "/robot.xml");
  for (const char* step : {"0", "1e-7", "0.05"}) {
    std::string edited = xml;
    ReplaceOnce(&edited, "timestep=\"0.0005\"", std::string("timestep=\"") + step + "\"");
    test::WriteText(dir_ / "robot.xml", edited);
    const std::string error = Load({});
    EXPECT_NE(error.find("robot.xml: option timestep must be in [1e-05, 0.01] s (got "), std::string::npos) << error;
  }
}

TEST_F(BadCassieTest, CommandRangeMustBeMinMax) {
  const std::string error = Load({{"[reward]", "[commands]\nvx = [0.5, 0.1]\n\n[reward]"}});
  ExpectMessage(error, "commands.vx", "must be [min, max] in m/s with min <= max");
  const std::string error2 = Load({{"[reward]", "[commands]\nvy = [0.2]\n\n[reward]"}});
  ExpectMessage(error2, "commands.vy", "must be [min, max]");
}

TEST_F(BadCassieTest, NominalHeightOutsideTerminationBoundsIsRejected) {
  const std::string error = Load({{"nominal_height = 1.006", "nominal_height = 1.25"}});
  ExpectMessage(error, "robot.nominal_height", "1.25 lies outside the termination height bounds");
  const std::string error2 = Load({{"nominal_height = 1.006", "nominal_height = 0.7"}});
  ExpectMessage(error2, "robot.nominal_height", "0.7 lies outside the termination height bounds");
}

TEST_F(BadCassieTest, BadCouplingRatioIsRejected) {
  const std::string error = Load({{"driver = \"right_knee\"\nratio = -1", "driver = \"right_knee\"\nratio = 0"}});
  ExpectMessage(error, "coupling[1].ratio", "must be non-zero with |ratio| < 10, got 0");
  const std::string error2 = Load({{"driver = \"left_knee\"\nratio = -1", "driver = \"left_knee\"\nratio = 12"}});
  ExpectMessage(error2, "coupling[0].ratio", "got 12");
}

TEST_F(BadCassieTest, CouplingDriverWithoutActuatorIsRejected) {
  const std::string error = Load({{"driver = \"left_knee\"", "driver = \"left_shin\""}});
  ExpectMessage(error, "coupling[0].driver", "'left_shin' has no actuator");
}

TEST_F(BadCassieTest, MissingModelFileIsRejected) {
  const std::string error = Load({{"model = \"robot.xml\"", "model = \"other.xml\""}});
  ExpectMessage(error, "robot.model", "other.xml");
}

TEST(LoadRobotTest, UnknownRobotListsTheAvailableOnes) {
  RobotAsset asset;
  std::string error;
  ASSERT_FALSE(LoadRobot("nope", &asset, &error));
  EXPECT_EQ(error.rfind("unknown robot 'nope'", 0), 0u) << error;
  for (const char* robot : {"cassie", "digit", "rabbit"}) {
    EXPECT_NE(error.find(robot), std::string::npos) << error;
  }
}

TEST(LoadRobotTest, MissingFolderIsRejected) {
  RobotAsset asset;
  std::string error;
  ASSERT_FALSE(LoadRobot("/nonexistent/robots/cassie", &asset, &error));
  EXPECT_EQ(error.rfind("/nonexistent/robots/cassie: ", 0), 0u) << error;
}

TEST(ParseDescriptionTest, DefaultsApplyToAbsentKeys) {
  RobotDescription d;
  std::string error;
  ASSERT_TRUE(ParseDescription("[robot]\nname = \"x\"\n", "x.toml", &d, &error)) << error;
  EXPECT_EQ(d.name, "x");
  EXPECT_EQ(d.model_file, "robot.xml");
  EXPECT_EQ(d.stand_keyframe, "stand");
  EXPECT_EQ(d.fall_height, 0);
  EXPECT_EQ(d.FallHeight(), 0.6 * d.nominal_height);
  // The upper layers' sections read as their defaults when absent.
  train::RewardSpec reward;
  train::TerminationSpec termination;
  control::RegulatorSpec regulation;
  control::StandSpec stand;
  ASSERT_TRUE(train::ReadRewardSpec(d, &reward, &error)) << error;
  ASSERT_TRUE(train::ReadTerminationSpec(d, &termination, &error)) << error;
  ASSERT_TRUE(control::ReadRegulatorSpec(d, &regulation, &error)) << error;
  ASSERT_TRUE(control::ReadStandSpec(d, &stand, &error)) << error;
  EXPECT_EQ(reward.weights[7], 5);
  EXPECT_EQ(termination.min_height, 0.8);
  EXPECT_EQ(regulation.kp_hip_pitch_swing, 0.6);
  EXPECT_TRUE(regulation.torso);
  EXPECT_EQ(stand.kp_com, 60);
}

// robot/ checks the sections it owns and the names of the others; a key inside another
// layer's section is that layer's to check.
TEST(ParseDescriptionTest, EachLayerChecksItsOwnSection) {
  RobotDescription d;
  std::string error;
  ASSERT_FALSE(ParseDescription("[robot]\nname = \"x\"\n[regualtor]\nkp_torso_roll = 1\n", "x.toml", &d, &error));
  EXPECT_EQ(error, "x.toml: regualtor.kp_torso_roll: unknown key");
  ASSERT_TRUE(
      ParseDescription("[robot]\nname = \"x\"\n[regulator]\nkp_torso_rol = 1\ntorso = false\n", "x.toml", &d, &error))
      << error;
  control::RegulatorSpec regulation;
  regulation.kp_torso_roll = 7;
  ASSERT_FALSE(control::ReadRegulatorSpec(d, &regulation, &error));
  EXPECT_EQ(error, "x.toml: regulator.kp_torso_rol: unknown key");
  EXPECT_EQ(regulation.kp_torso_roll, 7) << "a failed read leaves its output alone";
  ASSERT_TRUE(ParseDescription("[robot]\nname = \"x\"\n[termination]\nmin_height = \"low\"\n", "x.toml", &d, &error));
  train::TerminationSpec termination;
  ASSERT_FALSE(train::ReadTerminationSpec(d, &termination, &error));
  EXPECT_EQ(error, "x.toml: termination.min_height: expected a number");
}

// An override (`cascade run --disable torso`) reads as the file's own value, and leaves the
// copy it was made from alone.
TEST(ParseDescriptionTest, SetOnTheFileOverridesALayersKey) {
  RobotDescription d;
  std::string error;
  ASSERT_TRUE(ParseDescription("[robot]\nname = \"x\"\n[regulator]\nkp_torso_roll = 3\n", "x.toml", &d, &error));
  RobotDescription edited = d;
  edited.file.Set("regulator.torso", false);
  edited.file.Set("stand.kp_com", 12.5);
  EXPECT_FALSE(control::RegulatorSpecOf(edited).torso);
  EXPECT_EQ(control::RegulatorSpecOf(edited).kp_torso_roll, 3);
  EXPECT_EQ(control::StandSpecOf(edited).kp_com, 12.5);
  EXPECT_TRUE(control::RegulatorSpecOf(d).torso);
  EXPECT_EQ(control::StandSpecOf(d).kp_com, 60);
  // And it is what WriteDescription writes.
  RobotDescription reread;
  ASSERT_TRUE(ParseDescription(WriteDescription(edited), "w.toml", &reread, &error)) << error;
  EXPECT_FALSE(control::RegulatorSpecOf(reread).torso);
  EXPECT_EQ(control::RegulatorSpecOf(reread).kp_torso_roll, 3);
}

TEST(ParseDescriptionTest, ActuatorMustBeATable) {
  RobotDescription d;
  std::string error;
  EXPECT_FALSE(ParseDescription("[actuators]\nleft = 3\n", "a.toml", &d, &error));
  EXPECT_EQ(error, "a.toml: actuators.left: expected a table");
}

TEST(ReadDescriptionTest, SetsFolderAndFailsOnMissingFile) {
  RobotDescription d;
  std::string error;
  const std::string path = test::RobotDir("rabbit") + "/robot.toml";
  ASSERT_TRUE(ReadDescription(path, &d, &error)) << error;
  EXPECT_EQ(d.folder, test::RobotDir("rabbit"));
  EXPECT_TRUE(d.planar);
  EXPECT_FALSE(ReadDescription("/nonexistent/robot.toml", &d, &error));
  EXPECT_EQ(error.rfind("/nonexistent/robot.toml: ", 0), 0u) << error;
}

void ExpectSameSide(const SideJoints& a, const SideJoints& b) {
  EXPECT_EQ(a.hip_roll, b.hip_roll);
  EXPECT_EQ(a.hip_yaw, b.hip_yaw);
  EXPECT_EQ(a.hip_pitch, b.hip_pitch);
  EXPECT_EQ(a.knee, b.knee);
  EXPECT_EQ(a.toe_pitch, b.toe_pitch);
  EXPECT_EQ(a.toe_roll, b.toe_roll);
  EXPECT_EQ(a.shoulder_roll, b.shoulder_roll);
  EXPECT_EQ(a.shoulder_pitch, b.shoulder_pitch);
  EXPECT_EQ(a.shoulder_yaw, b.shoulder_yaw);
  EXPECT_EQ(a.elbow, b.elbow);
  EXPECT_EQ(a.foot_body, b.foot_body);
  EXPECT_EQ(a.foot_site, b.foot_site);
  EXPECT_EQ(a.foot_geoms, b.foot_geoms);
}

void ExpectSameDescription(const RobotDescription& a, const RobotDescription& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.model_file, b.model_file);
  EXPECT_EQ(a.planar, b.planar);
  EXPECT_EQ(a.base_body, b.base_body);
  EXPECT_EQ(a.stand_keyframe, b.stand_keyframe);
  EXPECT_EQ(a.nominal_height, b.nominal_height);
  EXPECT_EQ(a.step_duration, b.step_duration);
  EXPECT_EQ(a.imu_site, b.imu_site);
  ExpectSameSide(a.left, b.left);
  ExpectSameSide(a.right, b.right);
  EXPECT_EQ(a.loop_joints, b.loop_joints);
  EXPECT_EQ(a.locked_joints, b.locked_joints);
  ASSERT_EQ(a.actuators.size(), b.actuators.size());
  for (const auto& [name, spec] : a.actuators) {
    ASSERT_EQ(b.actuators.count(name), 1u) << name;
    EXPECT_EQ(spec.torque_limit, b.actuators.at(name).torque_limit) << name;
    EXPECT_EQ(spec.kp, b.actuators.at(name).kp) << name;
    EXPECT_EQ(spec.kd, b.actuators.at(name).kd) << name;
  }
  ASSERT_EQ(a.symmetry.size(), b.symmetry.size());
  for (size_t i = 0; i < a.symmetry.size(); ++i) {
    EXPECT_EQ(a.symmetry[i].left, b.symmetry[i].left);
    EXPECT_EQ(a.symmetry[i].right, b.symmetry[i].right);
    EXPECT_EQ(a.symmetry[i].sign, b.symmetry[i].sign);
  }
  ASSERT_EQ(a.couplings.size(), b.couplings.size());
  for (size_t i = 0; i < a.couplings.size(); ++i) {
    EXPECT_EQ(a.couplings[i].joint, b.couplings[i].joint);
    EXPECT_EQ(a.couplings[i].driver, b.couplings[i].driver);
    EXPECT_EQ(a.couplings[i].ratio, b.couplings[i].ratio);
  }
  EXPECT_EQ(a.commands.vx, b.commands.vx);
  EXPECT_EQ(a.commands.vy, b.commands.vy);
  EXPECT_EQ(a.fall_height, b.fall_height);
  // The upper layers' sections, as each layer reads them.
  const train::RewardSpec ra = train::RewardSpecOf(a), rb = train::RewardSpecOf(b);
  EXPECT_EQ(ra.weights, rb.weights);
  EXPECT_EQ(ra.rho_v, rb.rho_v);
  EXPECT_EQ(ra.epsilon, rb.epsilon);
  EXPECT_EQ(ra.height, rb.height);
  EXPECT_EQ(ra.feet_min, rb.feet_min);
  const control::RegulatorSpec ga = control::RegulatorSpecOf(a), gb = control::RegulatorSpecOf(b);
  EXPECT_EQ(ga.kp_torso_roll, gb.kp_torso_roll);
  EXPECT_EQ(ga.kd_hip_roll_swing, gb.kd_hip_roll_swing);
  EXPECT_EQ(ga.lambda_pitch, gb.lambda_pitch);
  for (const control::RegulationEntry& e : control::Regulations()) EXPECT_EQ(ga.*e.enabled, gb.*e.enabled) << e.name;
  const train::TerminationSpec ta = train::TerminationSpecOf(a), tb = train::TerminationSpecOf(b);
  EXPECT_EQ(ta.min_height, tb.min_height);
  EXPECT_EQ(ta.max_height, tb.max_height);
  EXPECT_EQ(ta.max_pitch_rate, tb.max_pitch_rate);
  EXPECT_EQ(ta.feet_min, tb.feet_min);
  const control::StandSpec sa = control::StandSpecOf(a), sb = control::StandSpecOf(b);
  EXPECT_EQ(sa.kp_com, sb.kp_com);
  EXPECT_EQ(sa.kd_torso, sb.kd_torso);
  EXPECT_EQ(sa.foot_moment_weight, sb.foot_moment_weight);
}

// A training config's robot_set: values at dotted keys read like the file's own, in the
// robot's sections and the upper layers' alike; a bad key changes nothing.
TEST(SetDescriptionValuesTest, ValuesReadLikeTheFilesOwnAndABadKeyChangesNothing) {
  RobotDescription d;
  std::string error;
  ASSERT_TRUE(ReadDescription(test::RobotDir("cassie") + "/robot.toml", &d, &error)) << error;
  const RobotDescription original = d;
  ASSERT_TRUE(SetDescriptionValues({{"gait.min_phase", 0.3}, {"reward.guard_hold", 0.5}, {"step_duration", 0}}, &d,
                                   &error) == false);
  EXPECT_EQ(error, test::RobotDir("cassie") + "/robot.toml: step_duration: unknown key") << error;
  ExpectSameDescription(original, d);
  ASSERT_TRUE(SetDescriptionValues({{"gait.min_phase", 0.3}, {"reward.guard_hold", 0.5}}, &d, &error)) << error;
  EXPECT_EQ(d.gait.min_phase, 0.3);
  EXPECT_EQ(d.gait.max_phase, original.gait.max_phase);
  EXPECT_EQ(d.folder, original.folder);
  train::RewardSpec reward;
  ASSERT_TRUE(train::ReadRewardSpec(d, &reward, &error)) << error;
  EXPECT_EQ(reward.guard_hold, 0.5);
  // What a run folder writes has them.
  RobotDescription written;
  ASSERT_TRUE(ParseDescription(WriteDescription(d), "written.toml", &written, &error)) << error;
  EXPECT_EQ(written.gait.min_phase, 0.3);
  EXPECT_EQ(train::RewardSpecOf(written).guard_hold, 0.5);
}

TEST(SetDescriptionValuesTest, ACheckedLoadSaysTheSetWasApplied) {
  robot::RobotAsset asset;
  std::string error;
  // Out of range only because of the set: the error must say the set is involved.
  EXPECT_FALSE(train::LoadCheckedRobot(test::RobotDir("cassie"), {{"reward.guard_hold", -1}}, &asset, &error));
  EXPECT_NE(error.find("/robot.toml: "), std::string::npos) << error;
  EXPECT_TRUE(error.ends_with(" (with the config's robot_set applied)")) << error;
  // Without a set the same file loads, and its errors carry no such suffix.
  ASSERT_TRUE(train::LoadCheckedRobot(test::RobotDir("cassie"), {}, &asset, &error)) << error;
  ASSERT_TRUE(train::LoadCheckedRobot(test::RobotDir("cassie"), {{"reward.guard_hold", 0.5}}, &asset, &error))
      << error;
  EXPECT_EQ(train::RewardSpecOf(asset.description).guard_hold, 0.5);
  // reward.short_step set on a run reaches the run folder's robot.toml.
  ASSERT_TRUE(train::LoadCheckedRobot(test::RobotDir("cassie"), {{"reward.short_step", 0.25}}, &asset, &error))
      << error;
  RobotDescription written;
  ASSERT_TRUE(ParseDescription(WriteDescription(asset.description), "written.toml", &written, &error)) << error;
  EXPECT_EQ(train::RewardSpecOf(written).short_step, 0.25);
}

class RoundTripTest : public ::testing::TestWithParam<const char*> {};

TEST_P(RoundTripTest, WriteThenParseGivesEqualDescription) {
  RobotDescription original;
  std::string error;
  ASSERT_TRUE(ReadDescription(test::RobotDir(GetParam()) + "/robot.toml", &original, &error)) << error;
  const std::string text = WriteDescription(original);
  RobotDescription parsed;
  ASSERT_TRUE(ParseDescription(text, "written.toml", &parsed, &error)) << error << "\n" << text;
  ExpectSameDescription(original, parsed);
  // And the written text is stable.
  EXPECT_EQ(WriteDescription(parsed), text);
}

TEST(RoundTripTest, NonDefaultValuesSurvive) {
  RobotDescription d;
  d.name = "synthetic";
  d.planar = true;
  d.nominal_height = 0.123456789012345;
  d.step_duration = 1.0 / 3.0;
  d.left.foot_geoms = {"a", "b"};
  d.loop_joints = {"x", "y", "z"};
  d.locked_joints = {{"elbow", -0.1}, {"wrist", 2.5e-7}};
  d.actuators["m1"] = {12.5, 0.1, 1e-3};
  d.actuators["m2"] = {3, 0, 7};
  d.symmetry = {{"l1", "r1", -1}, {"l2", "r2", 1}};
  d.couplings = {{"j", "k", -0.75}};
  d.fall_height = 0.0625;
  d.commands.vx = {-0.125, 0.75};
  d.file.Set("termination.min_height", 0.01);
  d.file.Set("stand.kp_com", 1e6);
  d.file.Set("regulator.heading", false);
  std::string error;
  RobotDescription parsed;
  ASSERT_TRUE(ParseDescription(WriteDescription(d), "written.toml", &parsed, &error)) << error;
  ExpectSameDescription(d, parsed);
}

INSTANTIATE_TEST_SUITE_P(Robots, RoundTripTest, ::testing::Values("rabbit", "cassie", "digit"),
                         test::StringParamName());

}  // namespace
}  // namespace cascade::robot
