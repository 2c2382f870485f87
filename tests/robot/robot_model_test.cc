// Tests for the robot models as shipped: each loads warning-free on every terrain, matches
// the paper's counts and masses, resolves its roles, and stands a second with no MuJoCo
// warnings.
#include "cascade/robot/robot_model.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "cascade/mj/handles.h"
#include "cascade/sim/simulation.h"
#include "support/robots.h"
#include "support/stand.h"
#include "support/test_support.h"

namespace cascade::robot {
namespace {

struct Expected {
  const char* robot;
  int actuators;
  int independent_dofs;
  double total_mass;  // kg, from the paper.
};

class ModelTest : public ::testing::TestWithParam<Expected> {};

TEST_P(ModelTest, LoadsWithThePapersCounts) {
  const Expected& e = GetParam();
  RobotAsset asset;
  std::string error;
  ASSERT_TRUE(LoadRobot(test::RobotDir(e.robot), &asset, &error)) << error;
  EXPECT_EQ(asset.description.name, e.robot);
  mj::LoadResult loaded = mj::LoadXmlString(asset.model_xml, asset.model_path);
  ASSERT_NE(loaded.model, nullptr) << loaded.error;
  const mjModel* m = loaded.model.get();
  EXPECT_EQ(m->nu, e.actuators);
  EXPECT_EQ(IndependentDofs(asset.description, m), e.independent_dofs);
  EXPECT_NEAR(mj_getTotalmass(m), e.total_mass, 0.02 * e.total_mass);
  EXPECT_EQ(m->opt.timestep, 0.0005);
}

TEST_P(ModelTest, CompilesOnEveryTerrain) {
  const Expected& e = GetParam();
  const RobotAsset asset = test::LoadAsset(e.robot);
  for (const char* terrain : {"flat", "slope:5", "slope:-8:1.0", "rough:0.05:0.8:3"}) {
    SCOPED_TRACE(terrain);
    std::unique_ptr<sim::World> world = test::MakeWorld(asset, terrain);
    ASSERT_NE(world, nullptr);
    const mjModel* m = world->model();
    const int terrain_geom = mj_name2id(m, mjOBJ_GEOM, "terrain");
    ASSERT_GE(terrain_geom, 0);
    EXPECT_EQ(m->geom_bodyid[terrain_geom], 0);
    EXPECT_EQ(m->nu, e.actuators);
    EXPECT_EQ(IndependentDofs(world->description(), m), e.independent_dofs);
    EXPECT_NEAR(world->index().total_mass, e.total_mass, 0.02 * e.total_mass);
  }
}

TEST_P(ModelTest, StandsOneSecondWithoutMuJoCoWarnings) {
  const Expected& e = GetParam();
  const RobotAsset asset = test::LoadAsset(e.robot);
  std::unique_ptr<sim::World> world = test::MakeWorld(asset, "flat");
  ASSERT_NE(world, nullptr);
  sim::Simulation sim(*world);
  const test::StandStats stats = test::RunStanding(sim, 1.0);
  EXPECT_FALSE(stats.unstable);
  EXPECT_NEAR(sim.time(), 1.0, 1e-9);
  EXPECT_EQ(mj::WarningCount(sim.data()), 0);
  EXPECT_LT(stats.max_height_error, 0.03);
}

TEST_P(ModelTest, ResolvesRolesAndActuators) {
  const Expected& e = GetParam();
  const RobotAsset asset = test::LoadAsset(e.robot);
  mj::LoadResult loaded = mj::LoadXmlString(asset.model_xml, asset.model_path);
  ASSERT_NE(loaded.model, nullptr) << loaded.error;
  const mjModel* m = loaded.model.get();
  RobotIndex index;
  std::string error;
  ASSERT_TRUE(ResolveIndex(asset.description, m, asset.description_path, &index, &error)) << error;
  EXPECT_EQ(index.base_body, mj_name2id(m, mjOBJ_BODY, asset.description.base_body.c_str()));
  EXPECT_GE(index.imu_site, 0);
  EXPECT_GE(index.stand_key, 0);
  ASSERT_EQ(index.actuators.size(), static_cast<size_t>(e.actuators));
  for (int a = 0; a < m->nu; ++a) {
    const ActuatorIndex& ai = index.actuators[a];
    EXPECT_EQ(ai.name, mj_id2name(m, mjOBJ_ACTUATOR, a));
    EXPECT_EQ(ai.joint, m->actuator_trnid[2 * a]);
    EXPECT_EQ(ai.gear, m->actuator_gear[6 * a]);
    EXPECT_EQ(ai.torque_limit, asset.description.actuators.at(ai.name).torque_limit);
    EXPECT_GT(ai.torque_limit, 0);
  }
  for (int side = 0; side < 2; ++side) {
    const SideIndex& s = index.side[side];
    EXPECT_TRUE(s.hip_pitch.present());
    EXPECT_TRUE(s.knee.present());
    EXPECT_GE(s.knee.actuator, 0);
    EXPECT_GE(s.foot_body, 0);
    EXPECT_GE(s.foot_site, 0);
    EXPECT_FALSE(s.foot_geoms.empty());
    // The knee's dof lies on the leg between the base and the foot.
    EXPECT_NE(std::find(s.leg_dofs.begin(), s.leg_dofs.end(), s.knee.dof), s.leg_dofs.end());
  }
  EXPECT_EQ(index.couplings.size(), asset.description.couplings.size());
  EXPECT_EQ(index.locked_actuators.size(), asset.description.locked_joints.size());
  EXPECT_DOUBLE_EQ(index.total_mass, mj_getTotalmass(m));
}

INSTANTIATE_TEST_SUITE_P(Robots, ModelTest,
                         ::testing::Values(Expected{"rabbit", 4, 7, 32.0}, Expected{"cassie", 10, 20, 33.312},
                                           Expected{"digit", 20, 30, 47.925}),
                         [](const ::testing::TestParamInfo<Expected>& p) { return std::string(p.param.robot); });

TEST(LoadRobotTest, FindsRobotsByNameFolderOrToml) {
  RobotAsset by_folder, by_toml, by_name;
  std::string error;
  ASSERT_TRUE(LoadRobot(test::RobotDir("digit"), &by_folder, &error)) << error;
  ASSERT_TRUE(LoadRobot(test::RobotDir("digit") + "/robot.toml", &by_toml, &error)) << error;
  // By name, through $CASCADE_MODELS (the first folder searched).
  const char* saved = std::getenv("CASCADE_MODELS");
  const std::string saved_value = saved ? saved : "";
  setenv("CASCADE_MODELS", test::ModelsDir().c_str(), 1);
  EXPECT_EQ(ModelSearchPath().front(), test::ModelsDir());
  ASSERT_TRUE(LoadRobot("digit", &by_name, &error)) << error;
  if (saved) {
    setenv("CASCADE_MODELS", saved_value.c_str(), 1);
  } else {
    unsetenv("CASCADE_MODELS");
  }
  for (const RobotAsset* a : {&by_folder, &by_toml, &by_name}) {
    EXPECT_EQ(a->description.name, "digit");
    EXPECT_EQ(a->model_xml, by_folder.model_xml);
    EXPECT_NE(a->model_path.find("robot.xml"), std::string::npos);
  }
}

// A robot found by name must carry its folder's name: a copied robot.toml that kept
// "cassie" would let Cassie's policies drive another robot.
TEST(LoadRobotTest, ARobotFoundByNameMustCarryItsFoldersName) {
  test::TempDir models;
  std::filesystem::create_directories(models / "mybot");
  std::filesystem::copy_file(test::RobotDir("rabbit") + "/robot.xml", models / "mybot/robot.xml");
  std::string toml = test::ReadText(test::RobotDir("rabbit") + "/robot.toml");
  toml.replace(toml.find("name = \"rabbit\""), 15, "name = \"cassie\"");
  test::WriteText(models / "mybot/robot.toml", toml);
  const char* saved = std::getenv("CASCADE_MODELS");
  const std::string saved_value = saved ? saved : "";
  setenv("CASCADE_MODELS", models.path().c_str(), 1);
  RobotAsset asset;
  std::string error;
  EXPECT_FALSE(LoadRobot("mybot", &asset, &error));
  if (saved) {
    setenv("CASCADE_MODELS", saved_value.c_str(), 1);
  } else {
    unsetenv("CASCADE_MODELS");
  }
  EXPECT_EQ(error, (models / "mybot/robot.toml") +
                       ": robot.name is 'cassie', but this folder is robot 'mybot' (a robot found by name must carry "
                       "its folder's name)");
  // Given as a folder, the name is the file's own business.
  EXPECT_TRUE(LoadRobot(models / "mybot", &asset, &error)) << error;
  EXPECT_EQ(asset.description.name, "cassie");
}

TEST(RobotIndexTest, DigitLocksItsArmJoints) {
  const RobotAsset asset = test::LoadAsset("digit");
  std::unique_ptr<sim::World> world = test::MakeWorld(asset, "flat");
  ASSERT_NE(world, nullptr);
  const RobotIndex& index = world->index();
  ASSERT_EQ(index.locked_actuators.size(), 6u);
  const mjModel* m = world->model();
  for (size_t i = 0; i < index.locked_actuators.size(); ++i) {
    const std::string joint = mj_id2name(m, mjOBJ_JOINT, index.actuators[index.locked_actuators[i]].joint);
    EXPECT_EQ(asset.description.locked_joints.at(joint), index.locked_angles[i]) << joint;
  }
  ASSERT_EQ(index.couplings.size(), 2u);
  EXPECT_EQ(index.couplings[0].ratio, -1);
}

TEST(IndependentDofsTest, SubtractsOnlyLoopJointsPresentInTheModel) {
  const RobotAsset asset = test::LoadAsset("cassie");
  mj::LoadResult loaded = mj::LoadXmlString(asset.model_xml, asset.model_path);
  ASSERT_NE(loaded.model, nullptr) << loaded.error;
  RobotDescription d = asset.description;
  EXPECT_EQ(IndependentDofs(d, loaded.model.get()), 20);
  d.loop_joints.push_back("not_a_joint");
  EXPECT_EQ(IndependentDofs(d, loaded.model.get()), 20);
  d.loop_joints.clear();
  EXPECT_EQ(IndependentDofs(d, loaded.model.get()), loaded.model->nv);
}

// A description that names no foot geoms takes the foot body's collision geoms; a foot
// body without one is refused, naming the key.
TEST(LoadRobotTest, UnnamedFootGeomsAreTheFootBodysCollisionGeoms) {
  test::TempDir dir;
  std::filesystem::copy(test::RobotDir("cassie"), dir / "bot");
  std::string toml = test::ReadText(dir / "bot/robot.toml");
  for (const char* line : {"foot_geoms = [\"left_foot\"]\n", "foot_geoms = [\"right_foot\"]\n"}) {
    const size_t at = toml.find(line);
    ASSERT_NE(at, std::string::npos) << line;
    toml.erase(at, std::string(line).size());
  }
  test::WriteText(dir / "bot/robot.toml", toml);
  RobotAsset asset;
  std::string error;
  ASSERT_TRUE(LoadRobot(dir / "bot", &asset, &error)) << error;
  const mj::LoadResult loaded = mj::LoadXmlString(asset.model_xml, asset.model_path);
  ASSERT_NE(loaded.model, nullptr) << loaded.error;
  RobotIndex index;
  ASSERT_TRUE(ResolveIndex(asset.description, loaded.model.get(), asset.description_path, &index, &error)) << error;
  EXPECT_EQ(index.side[kLeft].foot_geoms, (std::vector<int>{mj::Id(loaded.model.get(), mjOBJ_GEOM, "left_foot")}));
  EXPECT_EQ(index.side[kRight].foot_geoms, (std::vector<int>{mj::Id(loaded.model.get(), mjOBJ_GEOM, "right_foot")}));

  // The left foot's capsule made decorative: nothing left to stand on.
  std::string xml = test::ReadText(dir / "bot/robot.xml");
  const std::string foot = "<geom name=\"left_foot\" class=\"collision\" type=\"capsule\"";
  const size_t at = xml.find(foot);
  ASSERT_NE(at, std::string::npos);
  xml.insert(at + foot.size(), " contype=\"0\" conaffinity=\"0\"");
  test::WriteText(dir / "bot/robot.xml", xml);
  EXPECT_FALSE(LoadRobot(dir / "bot", &asset, &error));
  EXPECT_NE(error.find("joints.left.foot_geoms: not given, and body '"), std::string::npos) << error;
  EXPECT_NE(error.find("' has no collision geom (contype or conaffinity not 0) to use"), std::string::npos) << error;
}

// What a run folder must copy for a model to compile elsewhere: meshes under meshdir,
// textures under texturedir, includes beside the model, each once; absolute names resolve
// anywhere and are left out.
TEST(ModelAssetFilesTest, ListsTheFilesAModelNames) {
  const std::string xml = R"(<mujoco>
  <compiler angle="radian" meshdir="meshes/" texturedir="textures"/>
  <include file="parts/arm.xml"/>
  <asset>
    <mesh name="pelvis" file="pelvis.stl"/>
    <mesh name="again" file="pelvis.stl"/>
    <mesh name="far" file="/opt/robot/hip.stl"/>
    <texture name="sky" type="skybox" fileup="up.png" filedown="down.png"/>
    <hfield name="ground" file="../shared/ground.png"/>
  </asset>
  <worldbody><geom name="g" type="sphere" size="0.1"/></worldbody>
</mujoco>)";
  EXPECT_EQ(ModelAssetFiles(xml), (std::vector<std::string>{"parts/arm.xml", "meshes/pelvis.stl", "textures/up.png",
                                                          "textures/down.png", "shared/ground.png"}));
  EXPECT_TRUE(ModelAssetFiles(test::LoadAsset("cassie").model_xml).empty()) << "the shipped models name no files";
}

}  // namespace
}  // namespace cascade::robot

namespace cascade::robot {
namespace {

std::string ExampleDir() { return test::ModelsDir() + "/../examples/simple-biped"; }

// A vendor-style model without a standing keyframe: robot.toml's [stand_pose] becomes one,
// with the soles on the ground, in the compiled text only (a run folder copies the file).
TEST(StandPoseTest, BecomesTheKeyframeWithTheSolesOnTheGround) {
  RobotAsset asset;
  std::string error;
  ASSERT_TRUE(LoadRobot(ExampleDir(), &asset, &error)) << error;
  EXPECT_EQ(asset.model_source.find("<keyframe"), std::string::npos);
  EXPECT_NE(asset.model_xml.find("<keyframe><key name=\"stand\""), std::string::npos);
  const mj::LoadResult loaded = mj::LoadXmlString(asset.model_xml, asset.model_path);
  ASSERT_NE(loaded.model, nullptr) << loaded.error;
  const mjModel* m = loaded.model.get();
  const int key = mj_name2id(m, mjOBJ_KEY, "stand");
  ASSERT_GE(key, 0);
  mj::DataPtr data = mj::MakeData(m);
  mj_resetDataKeyframe(m, data.get(), key);
  mj_kinematics(m, data.get());
  for (const char* joint : {"left_knee", "right_knee"}) {
    EXPECT_EQ(data->qpos[m->jnt_qposadr[mj::Id(m, mjOBJ_JOINT, joint)]], 0.6) << joint;
  }
  for (const char* site : {"left_sole", "right_sole"}) {
    EXPECT_NEAR(data->site_xpos[3 * mj::Id(m, mjOBJ_SITE, site) + 2], 0, 1e-9) << site;
  }
  EXPECT_NEAR(data->qpos[2], asset.description.nominal_height, 5e-4);
}

TEST(StandPoseTest, BadPosesAreRefusedInOneLine) {
  test::TempDir dir;
  std::filesystem::copy(ExampleDir(), dir / "bot");
  const std::string toml = test::ReadText(dir / "bot/robot.toml");
  RobotAsset asset;
  std::string error;
  test::WriteText(dir / "bot/robot.toml", toml + "\n[stand_pose.extra]\n");
  EXPECT_FALSE(LoadRobot(dir / "bot", &asset, &error));
  std::string bad = toml;
  bad.replace(bad.find("left_knee = 0.6"), 15, "left_kne = 0.6");
  test::WriteText(dir / "bot/robot.toml", bad);
  EXPECT_FALSE(LoadRobot(dir / "bot", &asset, &error));
  EXPECT_EQ(error, dir / "bot/robot.toml" + ": stand_pose.left_kne: no joint of that name in the model");
  std::string far = toml;
  far.replace(far.find("left_knee = 0.6"), 15, "left_knee = 3.0");
  test::WriteText(dir / "bot/robot.toml", far);
  EXPECT_FALSE(LoadRobot(dir / "bot", &asset, &error));
  EXPECT_EQ(error, dir / "bot/robot.toml" + ": stand_pose.left_knee: 3 rad lies outside the joint's range [0, 2.4]");
  // A keyframe in the model and a [stand_pose]: which one stands?
  test::WriteText(dir / "bot/robot.toml", toml);
  std::string xml = test::ReadText(dir / "bot/robot.xml");
  xml.insert(xml.rfind("</mujoco>"), "<keyframe><key name=\"stand\"/></keyframe>");
  test::WriteText(dir / "bot/robot.xml", xml);
  EXPECT_FALSE(LoadRobot(dir / "bot", &asset, &error));
  EXPECT_NE(error.find("stand_pose: the model already has the keyframe 'stand'"), std::string::npos) << error;
}

TEST(DropWorldGeomsTest, NamesMustBeWorldGeomsOfTheModel) {
  test::TempDir dir;
  std::filesystem::copy(ExampleDir(), dir / "bot");
  const std::string toml = test::ReadText(dir / "bot/robot.toml");
  RobotAsset asset;
  std::string error;
  for (const auto& [names, message] : std::vector<std::pair<std::string, std::string>>{
           {"[\"flor\"]", "robot.drop_world_geoms: no geom named 'flor' in "},
           {"[\"floor\", \"left_foot\"]", "robot.drop_world_geoms: no geom named 'left_foot'"}}) {
    std::string t = toml;
    t.replace(t.find("drop_world_geoms = [\"floor\"]"), 28, "drop_world_geoms = " + names);
    test::WriteText(dir / "bot/robot.toml", t);
    EXPECT_FALSE(LoadRobot(dir / "bot", &asset, &error));
    EXPECT_NE(error.find(message), std::string::npos) << error;
  }
  // Without the key, the vendor's floor is an error that names the fix.
  std::string t = toml;
  t.replace(t.find("drop_world_geoms = [\"floor\"]"), 28, "");
  test::WriteText(dir / "bot/robot.toml", t);
  ASSERT_TRUE(LoadRobot(dir / "bot", &asset, &error)) << error;
  EXPECT_EQ(sim::World::Create(asset, sim::TerrainSpec{}, &error), nullptr);
  EXPECT_NE(error.find("or leave it out with robot.drop_world_geoms = [\"floor\"] in "), std::string::npos) << error;
}

}  // namespace
}  // namespace cascade::robot
