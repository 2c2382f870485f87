// Tests for terrain: the text forms, and that TerrainHeight matches what the compiled model
// collides with (rays cast straight down onto the "terrain" geom).
#include "cascade/math/angle.h"
#include "cascade/sim/terrain.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "cascade/mj/handles.h"
#include "cascade/sim/simulation.h"
#include "support/robots.h"

namespace cascade::sim {
namespace {

using math::kPi;

TerrainSpec Parse(const std::string& text) {
  TerrainSpec t;
  std::string error;
  EXPECT_TRUE(ParseTerrain(text, &t, &error)) << text << ": " << error;
  return t;
}

TEST(ParseTerrainTest, AcceptsDocumentedForms) {
  EXPECT_EQ(Parse("flat").kind, TerrainSpec::Kind::kFlat);

  TerrainSpec s = Parse("slope:5");
  EXPECT_EQ(s.kind, TerrainSpec::Kind::kSlope);
  EXPECT_EQ(s.slope_deg, 5);
  EXPECT_EQ(s.slope_heading, 0);

  s = Parse("slope:-8.5:1.25");
  EXPECT_EQ(s.kind, TerrainSpec::Kind::kSlope);
  EXPECT_EQ(s.slope_deg, -8.5);
  EXPECT_EQ(s.slope_heading, 1.25);

  TerrainSpec r = Parse("rough:0.05:0.8");
  EXPECT_EQ(r.kind, TerrainSpec::Kind::kRough);
  EXPECT_EQ(r.amplitude, 0.05);
  EXPECT_EQ(r.wavelength, 0.8);
  EXPECT_EQ(r.seed, 1u);

  r = Parse("rough:0.02:1.5:42");
  EXPECT_EQ(r.amplitude, 0.02);
  EXPECT_EQ(r.wavelength, 1.5);
  EXPECT_EQ(r.seed, 42u);
}

TEST(ParseTerrainTest, RejectsBadForms) {
  for (const char* text : {"", "hill", "flat:1", "slope", "slope:", "slope:abc", "slope:5:x", "slope:5:1:2",
                           "slope:45", "slope:-60", "slope:nan", "rough", "rough:0.05", "rough:0.05:0.8:3:4",
                           "rough:-0.01:0.8", "rough:0.6:0.8", "rough:0.05:0.01", "rough:0.05:50",
                           "rough:0.05:0.8:-1", "rough:a:b", "Flat"}) {
    TerrainSpec t;
    t.amplitude = 123;  // Unchanged on failure.
    std::string error;
    EXPECT_FALSE(ParseTerrain(text, &t, &error)) << "accepted '" << text << "'";
    EXPECT_NE(error.find(std::string("terrain '") + text + "'"), std::string::npos) << error;
    EXPECT_EQ(t.amplitude, 123);
  }
}

TEST(DescribeTerrainTest, NamesKindAndParameters) {
  EXPECT_EQ(DescribeTerrain(Parse("flat")), "flat");
  EXPECT_EQ(DescribeTerrain(Parse("slope:5")), "slope 5 deg heading 0 rad");
  EXPECT_EQ(DescribeTerrain(Parse("rough:0.05:0.8:3")), "rough amplitude 0.05 m wavelength 0.8 m seed 3");
}

TEST(AddTerrainToXmlTest, InsertsTerrainGeomAndRejectsDocumentWithoutWorldbody) {
  std::string scene, error;
  ASSERT_TRUE(AddTerrainToXml("<mujoco><worldbody></worldbody></mujoco>", Parse("rough:0.05:0.8"), &scene, &error))
      << error;
  EXPECT_NE(scene.find("name=\"terrain\""), std::string::npos);
  EXPECT_NE(scene.find("<hfield name=\"cascade_terrain\""), std::string::npos);
  mj::LoadResult loaded = mj::LoadXmlString(scene, "scene.xml");
  EXPECT_NE(loaded.model, nullptr) << loaded.error;

  EXPECT_FALSE(AddTerrainToXml("<mujoco><compiler/></mujoco>", Parse("flat"), &scene, &error));
  EXPECT_NE(error.find("worldbody"), std::string::npos) << error;
}

TEST(TerrainHeightTest, FlatAndSlopeFormulas) {
  const TerrainHeight flat(Parse("flat"));
  EXPECT_EQ(flat(3, -2), 0);
  double n[3];
  flat.Normal(1, 1, n);
  EXPECT_NEAR(n[2], 1, 1e-12);

  const TerrainHeight slope(Parse("slope:5"));
  EXPECT_NEAR(slope(2, 7), 2 * std::tan(5 * kPi / 180), 1e-12);  // Rises along +x only.
  EXPECT_NEAR(slope(-1, 0), -std::tan(5 * kPi / 180), 1e-12);
  slope.Normal(0, 0, n);
  EXPECT_NEAR(n[0], -std::sin(5 * kPi / 180), 1e-9);
  EXPECT_NEAR(n[1], 0, 1e-12);
  EXPECT_NEAR(n[2], std::cos(5 * kPi / 180), 1e-9);

  const TerrainHeight turned(Parse("slope:10:1.5707963267948966"));  // Rises along +y.
  EXPECT_NEAR(turned(5, 0), 0, 1e-12);
  EXPECT_NEAR(turned(0, 1), std::tan(10 * kPi / 180), 1e-12);
}

// Casts a ray straight down from 5 m above (x, y) at the terrain geom only (group 0; the
// robots' geoms are in groups 1 and 3). Returns the hit height, or NaN.
double RayHeight(const mjModel* m, const mjData* d, double x, double y, int terrain_geom) {
  const mjtNum start[3] = {x, y, 5};
  const mjtNum down[3] = {0, 0, -1};
  const mjtByte groups[mjNGROUP] = {1, 0, 0, 0, 0, 0};
  int geom = -1;
  const mjtNum distance = mj_ray(m, d, start, down, groups, 1, -1, &geom);
  if (distance < 0 || geom != terrain_geom) return NAN;
  return 5 - distance;
}

struct Compiled {
  std::unique_ptr<World> world;
  mj::DataPtr data;
  int terrain_geom = -1;
};

Compiled Compile(const std::string& terrain) {
  Compiled c;
  c.world = test::MakeWorld(test::LoadAsset("cassie"), terrain);
  if (!c.world) return c;
  c.data = mj::MakeData(c.world->model());
  mj_forward(c.world->model(), c.data.get());
  c.terrain_geom = mj_name2id(c.world->model(), mjOBJ_GEOM, "terrain");
  return c;
}

std::vector<std::array<double, 2>> SamplePoints(double extent, double step) {
  std::vector<std::array<double, 2>> points;
  for (double x = -extent; x <= extent + 1e-9; x += step) {
    for (double y = -extent; y <= extent + 1e-9; y += step) points.push_back({x, y});
  }
  return points;
}

class SlopeTest : public ::testing::TestWithParam<const char*> {};

TEST_P(SlopeTest, PlaneLiesWhereTerrainHeightSays) {
  Compiled c = Compile(GetParam());
  ASSERT_NE(c.world, nullptr);
  ASSERT_GE(c.terrain_geom, 0);
  const mjModel* m = c.world->model();
  ASSERT_EQ(m->geom_type[c.terrain_geom], mjGEOM_PLANE);
  const TerrainHeight& height = c.world->height();
  int hits = 0;
  for (const auto& [x, y] : SamplePoints(8, 0.8)) {
    const double z = RayHeight(m, c.data.get(), x, y, c.terrain_geom);
    ASSERT_FALSE(std::isnan(z)) << "ray at " << x << ", " << y << " missed the terrain";
    EXPECT_NEAR(z, height(x, y), 1e-3) << x << ", " << y;
    ++hits;
  }
  EXPECT_EQ(hits, 21 * 21);
  // The plane's normal is the geom frame's z axis.
  const double* R = c.data->geom_xmat + 9 * c.terrain_geom;
  for (const auto& [x, y] : {std::array<double, 2>{0, 0}, {3, -2}, {-5, 4}}) {
    double n[3];
    height.Normal(x, y, n);
    EXPECT_NEAR(R[2], n[0], 1e-6);
    EXPECT_NEAR(R[5], n[1], 1e-6);
    EXPECT_NEAR(R[8], n[2], 1e-6);
  }
  // The heading is the direction of ascent.
  const TerrainSpec& t = c.world->terrain();
  const double up = height(std::cos(t.slope_heading), std::sin(t.slope_heading));
  EXPECT_NEAR(up, std::tan(t.slope_deg * kPi / 180), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Slopes, SlopeTest, ::testing::Values("slope:5", "slope:8:1.0", "slope:-12:-2.5"),
                         test::StringParamName());

TEST(RoughTest, HeightFieldMatchesTerrainHeight) {
  Compiled c = Compile("rough:0.05:0.8:3");
  ASSERT_NE(c.world, nullptr);
  const mjModel* m = c.world->model();
  ASSERT_EQ(m->geom_type[c.terrain_geom], mjGEOM_HFIELD);
  const TerrainHeight& height = c.world->height();
  double max_error = 0, lo = INFINITY, hi = -INFINITY;
  int points = 0;
  // Off-grid points (the grid step is 4 cm), over most of the field.
  for (const auto& [gx, gy] : SamplePoints(9, 0.37)) {
    const double x = gx + 0.013, y = gy - 0.007;
    const double z = RayHeight(m, c.data.get(), x, y, c.terrain_geom);
    ASSERT_FALSE(std::isnan(z)) << "ray at " << x << ", " << y << " missed the terrain";
    const double expected = height(x, y);
    max_error = std::max(max_error, std::abs(z - expected));
    lo = std::min(lo, expected);
    hi = std::max(hi, expected);
    ++points;
  }
  EXPECT_GT(points, 2000);
  EXPECT_LT(max_error, 2e-3) << "over " << points << " points";
  // It is rough: the heights span most of +-amplitude, and stay within it.
  EXPECT_GT(hi - lo, 0.05);
  EXPECT_LE(hi, 0.05 + 1e-9);
  EXPECT_GE(lo, -0.05 - 1e-9);
}

TEST(RoughTest, SameSeedIsIdenticalAndSeedsDiffer) {
  const TerrainHeight a(Parse("rough:0.05:0.8:3"));
  const TerrainHeight b(Parse("rough:0.05:0.8:3"));
  const TerrainHeight other(Parse("rough:0.05:0.8:4"));
  double max_diff = 0;
  for (const auto& [x, y] : SamplePoints(9, 0.5)) {
    EXPECT_EQ(a(x, y), b(x, y));
    max_diff = std::max(max_diff, std::abs(a(x, y) - other(x, y)));
  }
  EXPECT_GT(max_diff, 0.02);

  // And the compiled height fields agree bit for bit.
  Compiled c1 = Compile("rough:0.05:0.8:3");
  Compiled c2 = Compile("rough:0.05:0.8:3");
  Compiled c3 = Compile("rough:0.05:0.8:4");
  ASSERT_TRUE(c1.world && c2.world && c3.world);
  const mjModel* m1 = c1.world->model();
  const mjModel* m2 = c2.world->model();
  const mjModel* m3 = c3.world->model();
  ASSERT_EQ(m1->nhfielddata, m2->nhfielddata);
  ASSERT_EQ(m1->nhfielddata, m3->nhfielddata);
  const size_t bytes = sizeof(float) * m1->nhfielddata;
  EXPECT_EQ(std::memcmp(m1->hfield_data, m2->hfield_data, bytes), 0);
  EXPECT_NE(std::memcmp(m1->hfield_data, m3->hfield_data, bytes), 0);
}

TEST(RoughTest, ZeroAmplitudeIsFlat) {
  const TerrainHeight h(Parse("rough:0:0.8"));
  for (const auto& [x, y] : SamplePoints(5, 1)) EXPECT_EQ(h(x, y), 0);
  Compiled c = Compile("rough:0:0.8");
  ASSERT_NE(c.world, nullptr);
  // MuJoCo needs a non-zero elevation; the field sits mid-range, within 0.1 mm of 0.
  EXPECT_NEAR(RayHeight(c.world->model(), c.data.get(), 2.3, -4.1, c.terrain_geom), 0, 1e-4);
}

}  // namespace
}  // namespace cascade::sim
