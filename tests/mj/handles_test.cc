// Tests for cascade::mj: loading that turns every MuJoCo problem (error or warning) into a
// one-line message naming the file, and the small state helpers.
#include "cascade/mj/handles.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <string>

#include "support/test_support.h"

namespace cascade::mj {
namespace {

constexpr const char* kBall =
    "<mujoco><worldbody><geom name='floor' type='plane' size='1 1 1'/>"
    "<body name='ball' pos='0 0 0.5'><freejoint name='root'/><geom name='ball' size='0.1'/></body>"
    "</worldbody><actuator><motor name='push' joint='root' gear='1 0 0 0 0 0'/></actuator></mujoco>";

TEST(LoadXmlStringTest, CompilesValidModel) {
  LoadResult r = LoadXmlString(kBall, "ball.xml");
  ASSERT_NE(r.model, nullptr) << r.error;
  EXPECT_EQ(r.error, "");
  EXPECT_EQ(r.model->nbody, 2);
  EXPECT_EQ(r.model->nq, 7);
  EXPECT_EQ(r.model->nu, 1);
}

TEST(LoadXmlStringTest, MalformedXmlFailsNamingTheFile) {
  LoadResult r = LoadXmlString("<mujoco><worldbody><body><geom size='0.1'/></worldbody></mujoco>",
                               "/some/dir/broken.xml");
  EXPECT_EQ(r.model, nullptr);
  EXPECT_EQ(r.error.rfind("/some/dir/broken.xml: ", 0), 0u) << r.error;
  EXPECT_NE(r.error.find("XML"), std::string::npos) << r.error;
  EXPECT_EQ(r.error.find('\n'), std::string::npos) << "not one line: " << r.error;
}

TEST(LoadXmlStringTest, EmptyFileFailsNamingTheFile) {
  LoadResult r = LoadXmlString("", "/some/dir/robot.xml");
  EXPECT_EQ(r.model, nullptr);
  EXPECT_EQ(r.error, "/some/dir/robot.xml: the model file is empty (expected MJCF XML)");
}

TEST(LoadXmlStringTest, CompilerErrorFailsNamingTheFile) {
  // A joint on a massless body does not compile.
  LoadResult r = LoadXmlString(
      "<mujoco><compiler inertiafromgeom='false'/><worldbody><body><joint type='hinge'/>"
      "<geom size='0.1'/></body></worldbody></mujoco>",
      "massless.xml");
  EXPECT_EQ(r.model, nullptr);
  EXPECT_EQ(r.error.rfind("massless.xml: ", 0), 0u) << r.error;
  EXPECT_NE(r.error.find("mass"), std::string::npos) << r.error;
}

TEST(LoadXmlStringTest, MuJoCoWarningIsAnError) {
  // Compiles, but MuJoCo's test step warns that the contact buffer is full.
  LoadResult r = LoadXmlString(
      "<mujoco><size nconmax='1'/><worldbody><geom type='plane' size='1 1 1'/>"
      "<body pos='0 0 0.05'><freejoint/><geom type='box' size='0.1 0.1 0.1'/></body>"
      "</worldbody></mujoco>",
      "warns.xml");
  EXPECT_EQ(r.model, nullptr);
  EXPECT_EQ(r.error.rfind("warns.xml: MuJoCo warning: ", 0), 0u) << r.error;
  EXPECT_NE(r.error.find("nconmax"), std::string::npos) << r.error;
}

TEST(LoadXmlStringTest, HugeQposWarningIsAnError) {
  LoadResult r = LoadXmlString(
      "<mujoco><worldbody><body pos='1e11 0 0'><freejoint/><geom size='0.1'/></body></worldbody></mujoco>",
      "far.xml");
  EXPECT_EQ(r.model, nullptr);
  EXPECT_NE(r.error.find("far.xml: MuJoCo warning"), std::string::npos) << r.error;
}

// Meshes resolve against the model's own folder, as MuJoCo's file loader does, wherever
// the process runs (a vendor's MJCF names its meshes relative to itself).
TEST(LoadXmlStringTest, MeshesResolveAgainstTheModelsFolder) {
  test::TempDir dir;
  std::filesystem::create_directories(dir / "meshes");
  // A binary STL tetrahedron: 80-byte header, the triangle count, then per triangle a
  // normal, three vertices and a 2-byte attribute.
  std::string stl(80, '\0');
  auto put = [&](const void* p, size_t n) { stl.append(static_cast<const char*>(p), n); };
  const uint32_t count = 4;
  put(&count, 4);
  const float v[4][3] = {{0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}, {0, 0, 0.1f}};
  const int faces[4][3] = {{0, 1, 2}, {0, 2, 3}, {0, 3, 1}, {1, 3, 2}};
  for (const auto& f : faces) {
    const float normal[3] = {0, 0, 0};
    put(normal, sizeof(normal));
    for (int k : f) put(v[k], sizeof(v[k]));
    const uint16_t attribute = 0;
    put(&attribute, 2);
  }
  test::WriteText(dir / "meshes/tet.stl", stl);
  const std::string xml =
      "<mujoco><asset><mesh name=\"tet\" file=\"meshes/tet.stl\"/></asset><worldbody><body pos=\"0 0 1\">"
      "<freejoint/><geom type=\"mesh\" mesh=\"tet\"/></body></worldbody></mujoco>";
  const std::filesystem::path cwd = std::filesystem::current_path();
  std::filesystem::current_path("/");  // Anywhere but the model's folder.
  const LoadResult next_to_it = LoadXmlString(xml, dir / "robot.xml");
  const LoadResult nowhere = LoadXmlString(xml, "robot.xml");
  std::filesystem::current_path(cwd);
  EXPECT_NE(next_to_it.model, nullptr) << next_to_it.error;
  EXPECT_EQ(nowhere.model, nullptr);
  EXPECT_NE(nowhere.error.find("could not open STL file 'meshes/tet.stl'"), std::string::npos) << nowhere.error;
}

TEST(LoadXmlFileTest, LoadsShippedModel) {
  const std::string path = test::RobotDir("rabbit") + "/robot.xml";
  LoadResult r = LoadXmlFile(path);
  ASSERT_NE(r.model, nullptr) << r.error;
  EXPECT_EQ(r.model->nu, 4);
}

TEST(LoadXmlFileTest, MissingFileFailsNamingIt) {
  LoadResult r = LoadXmlFile("/nonexistent/dir/model.xml");
  EXPECT_EQ(r.model, nullptr);
  EXPECT_NE(r.error.find("/nonexistent/dir/model.xml"), std::string::npos) << r.error;
}

TEST(HandlesTest, IdFindsNamedObjects) {
  LoadResult r = LoadXmlString(kBall, "ball.xml");
  ASSERT_NE(r.model, nullptr) << r.error;
  EXPECT_EQ(Id(r.model.get(), mjOBJ_BODY, "ball"), 1);
  EXPECT_EQ(Id(r.model.get(), mjOBJ_GEOM, "floor"), 0);
  EXPECT_EQ(Id(r.model.get(), mjOBJ_ACTUATOR, "push"), 0);
  EXPECT_EQ(Id(r.model.get(), mjOBJ_BODY, "nope"), -1);
}

TEST(HandlesTest, CopyStateMakesIdenticalContinuation) {
  LoadResult r = LoadXmlString(kBall, "ball.xml");
  ASSERT_NE(r.model, nullptr) << r.error;
  const mjModel* m = r.model.get();
  DataPtr a = MakeData(m);
  DataPtr b = MakeData(m);
  ASSERT_NE(a, nullptr);
  a->qvel[0] = 0.3;
  a->qvel[4] = 1.5;
  a->ctrl[0] = 2.0;
  for (int i = 0; i < 700; ++i) mj_step(m, a.get());  // Lands, rolls.
  CopyState(m, a.get(), b.get());
  EXPECT_EQ(b->time, a->time);
  for (int i = 0; i < 200; ++i) {
    mj_step(m, a.get());
    mj_step(m, b.get());
  }
  for (int i = 0; i < m->nq; ++i) EXPECT_EQ(a->qpos[i], b->qpos[i]) << i;
  for (int i = 0; i < m->nv; ++i) EXPECT_EQ(a->qvel[i], b->qvel[i]) << i;
}

TEST(HandlesTest, WarningCountSumsMuJoCoWarnings) {
  LoadResult r = LoadXmlString(kBall, "ball.xml");
  ASSERT_NE(r.model, nullptr) << r.error;
  DataPtr d = MakeData(r.model.get());
  mj_step(r.model.get(), d.get());
  EXPECT_EQ(WarningCount(d.get()), 0);
  d->qpos[0] = 1e12;  // Huge: MuJoCo flags BADQPOS and resets.
  mj_step(r.model.get(), d.get());
  EXPECT_EQ(WarningCount(d.get()), 1);
  EXPECT_EQ(d->warning[mjWARN_BADQPOS].number, 1);
}

}  // namespace
}  // namespace cascade::mj
