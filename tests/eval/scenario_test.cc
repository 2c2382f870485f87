// Tests for scenario files: every key read into the struct, defaults, the command
// profile's interpolation, every kind of bad file rejected with one line naming the key,
// the built-in registry (the shipped scenarios/*.toml), and the simulation options and
// terrain a scenario asks for.
#include "cascade/eval/scenario.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "support/test_support.h"

namespace cascade::eval {
namespace {

Scenario Parse(const std::string& text) {
  Scenario s;
  std::string error;
  EXPECT_TRUE(ParseScenario(text, "test.toml", "test", &s, &error)) << error;
  return s;
}

TEST(ScenarioTest, EmptyFileIsTenSecondsStandingOnFlatGround) {
  const Scenario s = Parse("");
  EXPECT_EQ(s.name, "test");
  EXPECT_EQ(s.source, "test.toml");
  EXPECT_EQ(s.duration, 10);
  EXPECT_TRUE(s.command.empty());
  EXPECT_TRUE(s.pushes.empty());
  EXPECT_EQ(s.terrain.kind, sim::TerrainSpec::Kind::kFlat);
  EXPECT_EQ(s.terrain.half_size, 0);  // Automatic.
  EXPECT_EQ(s.terrain.friction, 1);
  EXPECT_EQ(s.mismatch.mass_scale, 1);
  EXPECT_EQ(s.mismatch.com_scale, 1);
  EXPECT_EQ(s.mismatch.friction_scale, 1);
  EXPECT_EQ(s.noise.joint_pos + s.noise.joint_vel + s.noise.orientation + s.noise.gyro + s.noise.velocity, 0);
  EXPECT_EQ(s.actuator_delay, 0);
  EXPECT_EQ(s.seed, 0u);
  for (double t : {0.0, 3.0, 100.0}) {
    const control::VelocityCommand c = CommandAt(s, t);
    EXPECT_EQ(c.vx, 0);
    EXPECT_EQ(c.vy, 0);
    EXPECT_EQ(c.heading, 0);
  }
}

TEST(ScenarioTest, EveryKeyIsRead) {
  const Scenario s = Parse(R"(
name = "everything"
description = "all keys"
duration = 12.5
seed = 42
actuator_delay = 3
[[command]]
t = 0.5
vx = 0.1
vy = -0.05
heading = 0.25
[[command]]
t = 4
vx = 0.4
[[push]]
start = 2.0
duration = 0.3
force = [10, -20, 30]
frame = "heading"
body = "left_foot"
[[push]]
start = 5
force = [1, 2, 3]
[terrain]
kind = "slope"
degrees = -6.5
heading = 1.5
friction = 0.8
half_size = 12
[mismatch]
mass_scale = 1.1
com_scale = 0.95
friction_scale = 0.6
randomize = true
randomize_seed = 9
[noise]
joint_pos = 0.001
joint_vel = 0.002
orientation = 0.003
gyro = 0.004
velocity = 0.005
)");
  EXPECT_EQ(s.name, "everything");
  EXPECT_EQ(s.description, "all keys");
  EXPECT_EQ(s.duration, 12.5);
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.actuator_delay, 3);
  ASSERT_EQ(s.command.size(), 2u);
  EXPECT_EQ(s.command[0].t, 0.5);
  EXPECT_EQ(s.command[0].vx, 0.1);
  EXPECT_EQ(s.command[0].vy, -0.05);
  EXPECT_EQ(s.command[0].heading, 0.25);
  EXPECT_EQ(s.command[1].t, 4);
  EXPECT_EQ(s.command[1].vx, 0.4);
  EXPECT_EQ(s.command[1].vy, 0);  // A key missing from a keyframe is 0.
  ASSERT_EQ(s.pushes.size(), 2u);
  EXPECT_EQ(s.pushes[0].start, 2);
  EXPECT_EQ(s.pushes[0].duration, 0.3);
  EXPECT_EQ(s.pushes[0].force, (sim::Vec3{10, -20, 30}));
  EXPECT_EQ(s.pushes[0].frame, PushFrame::kHeading);
  EXPECT_EQ(s.pushes[0].body, "left_foot");
  EXPECT_EQ(s.pushes[1].duration, 0.1);  // Defaults.
  EXPECT_EQ(s.pushes[1].frame, PushFrame::kWorld);
  EXPECT_EQ(s.pushes[1].body, "");
  EXPECT_EQ(s.terrain.kind, sim::TerrainSpec::Kind::kSlope);
  EXPECT_EQ(s.terrain.slope_deg, -6.5);
  EXPECT_EQ(s.terrain.slope_heading, 1.5);
  EXPECT_EQ(s.terrain.friction, 0.8);
  EXPECT_EQ(s.terrain.half_size, 12);
  EXPECT_EQ(s.mismatch.mass_scale, 1.1);
  EXPECT_EQ(s.mismatch.com_scale, 0.95);
  EXPECT_EQ(s.mismatch.friction_scale, 0.6);
  EXPECT_TRUE(s.mismatch.randomize);
  EXPECT_EQ(s.mismatch.randomize_seed, 9u);
  EXPECT_EQ(s.noise.joint_pos, 0.001);
  EXPECT_EQ(s.noise.joint_vel, 0.002);
  EXPECT_EQ(s.noise.orientation, 0.003);
  EXPECT_EQ(s.noise.gyro, 0.004);
  EXPECT_EQ(s.noise.velocity, 0.005);

  const Scenario rough = Parse("[terrain]\nkind = \"rough\"\namplitude = 0.03\nwavelength = 0.7\nseed = 9\n");
  EXPECT_EQ(rough.terrain.kind, sim::TerrainSpec::Kind::kRough);
  EXPECT_EQ(rough.terrain.amplitude, 0.03);
  EXPECT_EQ(rough.terrain.wavelength, 0.7);
  EXPECT_EQ(rough.terrain.seed, 9u);
}

TEST(ScenarioTest, CommandIsInterpolatedLinearlyAndHeldOutside) {
  const Scenario s = Parse(R"(
[[command]]
t = 1
vx = 0.2
[[command]]
t = 3
vx = 0.6
vy = -0.2
heading = 1.0
[[command]]
t = 3.5
vx = -0.3
)");
  auto expect = [&](double t, double vx, double vy, double heading) {
    const control::VelocityCommand c = CommandAt(s, t);
    EXPECT_NEAR(c.vx, vx, 1e-12) << "t " << t;
    EXPECT_NEAR(c.vy, vy, 1e-12) << "t " << t;
    EXPECT_NEAR(c.heading, heading, 1e-12) << "t " << t;
  };
  expect(0, 0.2, 0, 0);  // Before the first keyframe: held.
  expect(1, 0.2, 0, 0);
  expect(1.5, 0.3, -0.05, 0.25);
  expect(2, 0.4, -0.1, 0.5);
  expect(3, 0.6, -0.2, 1.0);
  expect(3.25, 0.15, -0.1, 0.5);
  expect(3.5, -0.3, 0, 0);
  expect(9, -0.3, 0, 0);  // After the last: held.
}

TEST(ScenarioTest, SlopeRisesAlongTheInitialHeadingUnlessGiven) {
  const Scenario a = Parse("[[command]]\nheading = 0.7\n[terrain]\nkind = \"slope\"\ndegrees = 5\n");
  EXPECT_EQ(a.terrain.slope_heading, 0.7);
  const Scenario b = Parse("[[command]]\nheading = 0.7\n[terrain]\nkind = \"slope\"\ndegrees = 5\nheading = -1\n");
  EXPECT_EQ(b.terrain.slope_heading, -1);
}

struct BadCase {
  const char* label;
  const char* toml;
  const char* message;  // What follows "bad.toml: ".
};

class BadScenarioTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadScenarioTest, IsRejectedWithOneLineNamingTheKey) {
  const BadCase& c = GetParam();
  Scenario s;
  s.name = "kept";
  std::string error;
  EXPECT_FALSE(ParseScenario(c.toml, "bad.toml", "bad", &s, &error));
  EXPECT_EQ(s.name, "kept") << "a rejected file must not change the output";
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  const std::string expected = std::string("bad.toml") + (c.message[0] == ':' ? "" : ": ") + c.message;
  EXPECT_EQ(error.substr(0, expected.size()), expected) << error;
}

const BadCase kBadCases[] = {
    {"unknown_key", "durtion = 3\n", "durtion: unknown key"},
    {"unknown_table_key", "[terrain]\nkind = \"rough\"\nampltude = 0.01\n", "terrain.ampltude: unknown key"},
    {"unknown_table", "[noize]\ngyro = 0.1\n", "noize.gyro: unknown key"},
    {"unknown_push_key", "[[push]]\nstart = 1\nforse = [1, 2, 3]\n", "push[0].forse: unknown key"},
    {"unknown_command_key", "[[command]]\nt = 0\nvz = 1\n", "command[0].vz: unknown key"},
    {"syntax", "duration = 3\nduration = = 4\n", ":2: "},
    {"duration_type", "duration = \"ten\"\n", "duration: expected a number"},
    {"delay_type", "actuator_delay = 1.5\n", "actuator_delay: expected an integer"},
    {"seed_negative", "seed = -1\n", "seed: expected an integer >= 0"},
    {"name_type", "name = 3\n", "name: expected a string"},
    {"force_size", "[[push]]\nforce = [1, 2]\n", "push[0].force: expected an array of 3 finite numbers"},
    {"force_type", "[[push]]\nforce = \"big\"\n", "push[0].force: expected an array of 3 finite numbers"},
    {"command_not_array", "[command]\nvx = 1\n", "command: expected an array of tables ([[command]])"},
    {"negative_duration", "duration = -1\n", "duration: must be in (0, 3600] s (got -1)"},
    {"zero_duration", "duration = 0\n", "duration: must be in (0, 3600] s"},
    {"nan_duration", "duration = nan\n", "duration: expected a finite number (got nan)"},
    {"negative_delay", "actuator_delay = -2\n", "actuator_delay: must be in [0, 1000] steps"},
    {"keyframes_not_increasing", "[[command]]\nt = 2\n[[command]]\nt = 1\n",
     "command[1].t: keyframe times must increase (1 s does not come after 2 s)"},
    {"keyframes_equal", "[[command]]\nt = 2\n[[command]]\nt = 2\n", "command[1].t: keyframe times must increase"},
    {"keyframe_negative", "[[command]]\nt = -1\n", "command[0].t: must be >= 0 s"},
    {"keyframe_after_end", "duration = 5\n[[command]]\nt = 6\n", "command[0].t: 6 s is after the end"},
    {"push_after_end", "duration = 10\n[[push]]\nstart = 9.95\nduration = 0.1\n",
     "push[0].start: the push (9.95 s to 10.05 s) ends after the scenario (duration 10 s)"},
    {"push_negative_start", "[[push]]\nstart = -0.5\n", "push[0].start: must be >= 0 s"},
    {"push_zero_duration", "[[push]]\nstart = 1\nduration = 0\n", "push[0].duration: must be > 0 s"},
    {"pushes_overlap", "[[push]]\nstart = 1\nduration = 0.5\n[[push]]\nstart = 1.2\n",
     "push[1].start: 1.2 s overlaps push[0] (1 s to 1.5 s)"},
    {"pushes_out_of_order", "[[push]]\nstart = 3\n[[push]]\nstart = 1\n", "push[1].start: 1 s overlaps push[0]"},
    {"unknown_frame", "[[push]]\nframe = \"body\"\n", "push[0].frame: expected \"world\" or \"heading\""},
    {"body_type", "[[push]]\nbody = 1\n", "push[0].body: expected a string"},
    {"huge_speed", "[[command]]\nt = 0\nvx = 1e308\n", "command[0].vx: must be within +-10 m/s (got 1e+308)"},
    {"nan_speed", "[[command]]\nt = 0\nvy = nan\n", "command[0].vy: expected a finite number (got nan)"},
    {"huge_force", "[[push]]\nforce = [1e300, 0, 0]\n", "push[0].force: each component must be within +-100000 N"},
    {"nan_force", "[[push]]\nforce = [0, nan, 0]\n", "push[0].force: expected an array of 3 finite numbers"},
    {"inf_heading", "[[command]]\nt = 0\nheading = inf\n", "command[0].heading: expected a finite number (got inf)"},
    {"unknown_kind", "[terrain]\nkind = \"stairs\"\n", "terrain.kind: expected \"flat\", \"slope\" or \"rough\""},
    {"degrees_without_slope", "[terrain]\ndegrees = 5\n", "terrain.degrees: only used with kind = \"slope\""},
    {"amplitude_on_slope", "[terrain]\nkind = \"slope\"\namplitude = 0.1\n",
     "terrain.amplitude: only used with kind = \"rough\""},
    {"steep_slope", "[terrain]\nkind = \"slope\"\ndegrees = 50\n", "terrain.degrees: must be within (-45, 45)"},
    {"high_amplitude", "[terrain]\nkind = \"rough\"\namplitude = 1\n", "terrain.amplitude: must be in [0, 0.5] m"},
    {"short_wavelength", "[terrain]\nkind = \"rough\"\nwavelength = 0.01\n",
     "terrain.wavelength: must be in [0.1, 20] m"},
    {"zero_friction", "[terrain]\nfriction = 0\n", "terrain.friction: must be in (0, 10]"},
    {"small_terrain", "[terrain]\nhalf_size = 1\n", "terrain.half_size: must be 0 (automatic) or in [2, 50] m"},
    {"zero_mass_scale", "[mismatch]\nmass_scale = 0\n", "mismatch.mass_scale: must be in [0.1, 10] (got 0)"},
    {"com_scale_type", "[mismatch]\ncom_scale = \"x\"\n", "mismatch.com_scale: expected a number"},
    {"huge_friction_scale", "[mismatch]\nfriction_scale = 20\n", "mismatch.friction_scale: must be in [0.1, 10]"},
    {"negative_noise", "[noise]\ngyro = -0.1\n", "noise.gyro: must be a standard deviation >= 0"},
    {"noise_type", "[noise]\njoint_pos = true\n", "noise.joint_pos: expected a number"},
};

INSTANTIATE_TEST_SUITE_P(Files, BadScenarioTest, ::testing::ValuesIn(kBadCases),
                         [](const ::testing::TestParamInfo<BadCase>& p) { return std::string(p.param.label); });

TEST(ScenarioFileTest, LoadsAFileAndNamesItInErrors) {
  test::TempDir dir;
  const std::string good = dir / "my_walk.toml";
  test::WriteText(good, "[[command]]\nvx = 0.25\n");
  Scenario s;
  std::string error;
  ASSERT_TRUE(LoadScenarioFile(good, &s, &error)) << error;
  EXPECT_EQ(s.name, "my_walk");  // The file name without .toml.
  EXPECT_EQ(s.source, good);
  EXPECT_EQ(CommandAt(s, 1).vx, 0.25);

  const std::string bad = dir / "bad.toml";
  test::WriteText(bad, "[[push]]\nstart = 20\n");
  EXPECT_FALSE(LoadScenarioFile(bad, &s, &error));
  EXPECT_EQ(error.rfind(bad + ": push[0].start: ", 0), 0u) << error;

  EXPECT_FALSE(LoadScenarioFile(dir / "missing.toml", &s, &error));
  EXPECT_NE(error.find("missing.toml"), std::string::npos) << error;
}

TEST(FindScenarioTest, NamesAreBuiltinsAndPathsAreFiles) {
  Scenario s;
  std::string error;
  ASSERT_TRUE(FindScenario("forward", &s, &error)) << error;
  EXPECT_EQ(s.name, "forward");
  EXPECT_EQ(s.source, "builtin:forward");

  test::TempDir dir;
  const std::string file = dir / "forward.toml";  // Same name, but a path: the file wins.
  test::WriteText(file, "duration = 3\n");
  ASSERT_TRUE(FindScenario(file, &s, &error)) << error;
  EXPECT_EQ(s.duration, 3);
  EXPECT_EQ(s.source, file);

  EXPECT_FALSE(FindScenario("no_such_scenario", &s, &error));
  EXPECT_NE(error.find("no_such_scenario"), std::string::npos) << error;
  EXPECT_NE(error.find("forward"), std::string::npos) << "the error lists the built-ins: " << error;
  EXPECT_NE(error.find("speed_profile"), std::string::npos) << error;
  EXPECT_FALSE(FindScenario(dir / "none.toml", &s, &error));
}

// The built-ins are exactly the shipped scenarios/*.toml files, and every one is valid.
TEST(BuiltinScenarioTest, AreTheShippedFilesAndAllParse) {
  std::set<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(CASCADE_TEST_SCENARIOS_DIR)) {
    if (entry.path().extension() == ".toml") files.insert(entry.path().stem().string());
  }
  std::set<std::string> names;
  for (const BuiltinScenario& b : BuiltinScenarios()) {
    SCOPED_TRACE(b.name);
    names.insert(b.name);
    EXPECT_EQ(b.toml, test::ReadText(std::string(CASCADE_TEST_SCENARIOS_DIR) + "/" + b.name + ".toml"))
        << "rebuild (CMake regenerates the built-ins from the files)";
    Scenario s;
    std::string error;
    ASSERT_TRUE(ParseScenario(b.toml, "builtin:" + b.name, b.name, &s, &error)) << error;
    EXPECT_EQ(s.name, b.name) << "a shipped file's name key matches its file name";
    EXPECT_FALSE(s.description.empty());
  }
  EXPECT_EQ(names, files);
  for (const char* required : {"forward", "speed_profile", "step_in_place"}) EXPECT_TRUE(names.count(required));
  EXPECT_TRUE(std::is_sorted(BuiltinScenarios().begin(), BuiltinScenarios().end(),
                             [](const BuiltinScenario& x, const BuiltinScenario& y) { return x.name < y.name; }));
}

TEST(BuiltinScenarioTest, ForwardIsAConstantThreeTenthsForTwentySeconds) {
  Scenario s;
  std::string error;
  ASSERT_TRUE(FindScenario("forward", &s, &error)) << error;
  EXPECT_EQ(s.duration, 20);
  for (double t = 0; t <= 20; t += 0.5) {
    EXPECT_EQ(CommandAt(s, t).vx, 0.3) << t;
    EXPECT_EQ(CommandAt(s, t).vy, 0) << t;
  }
  EXPECT_EQ(s.terrain.kind, sim::TerrainSpec::Kind::kFlat);
}

// Fig. 7-like: 30-40 s, within the training ranges, reaching both ends, with fast (0.5 s)
// changes of v_x up and down and of v_y left and right.
TEST(BuiltinScenarioTest, SpeedProfileChangesFastInBothDirections) {
  Scenario s;
  std::string error;
  ASSERT_TRUE(FindScenario("speed_profile", &s, &error)) << error;
  EXPECT_GE(s.duration, 30);
  EXPECT_LE(s.duration, 40);
  double vx_min = 0, vx_max = 0, vy_min = 0, vy_max = 0;
  double fastest_vx_up = 0, fastest_vx_down = 0, fastest_vy_up = 0, fastest_vy_down = 0;
  const double dt = 0.05;
  for (double t = 0; t <= s.duration; t += dt) {
    const control::VelocityCommand c = CommandAt(s, t), n = CommandAt(s, t + dt);
    vx_min = std::min(vx_min, c.vx);
    vx_max = std::max(vx_max, c.vx);
    vy_min = std::min(vy_min, c.vy);
    vy_max = std::max(vy_max, c.vy);
    fastest_vx_up = std::max(fastest_vx_up, (n.vx - c.vx) / dt);
    fastest_vx_down = std::min(fastest_vx_down, (n.vx - c.vx) / dt);
    fastest_vy_up = std::max(fastest_vy_up, (n.vy - c.vy) / dt);
    fastest_vy_down = std::min(fastest_vy_down, (n.vy - c.vy) / dt);
  }
  EXPECT_NEAR(vx_min, -0.3, 1e-9);
  EXPECT_NEAR(vx_max, 0.6, 1e-9);
  EXPECT_NEAR(vy_min, -0.2, 1e-9);
  EXPECT_NEAR(vy_max, 0.2, 1e-9);
  // At least 0.5 m/s per second: each change done within about a second.
  EXPECT_GE(fastest_vx_up, 0.5);
  EXPECT_LE(fastest_vx_down, -0.5);
  EXPECT_GE(fastest_vy_up, 0.5);
  EXPECT_LE(fastest_vy_down, -0.5);
  // Starts and ends at rest.
  EXPECT_EQ(CommandAt(s, 0).vx, 0);
  EXPECT_EQ(CommandAt(s, s.duration).vx, 0);
  EXPECT_EQ(CommandAt(s, s.duration).vy, 0);
}

TEST(SimOptionsForTest, CarriesNoiseDelayMismatchAndSeed) {
  const Scenario s = Parse(R"(
seed = 5
actuator_delay = 4
[mismatch]
mass_scale = 1.15
com_scale = 1.05
friction_scale = 0.5
[noise]
joint_pos = 0.01
joint_vel = 0.02
orientation = 0.03
gyro = 0.04
velocity = 0.05
)");
  const sim::SimOptions o = SimOptionsFor(s);
  EXPECT_EQ(o.noise_seed, 5u);
  EXPECT_EQ(o.torque_delay_steps, 4);
  EXPECT_EQ(o.mass_scale, 1.15);
  EXPECT_EQ(o.com_scale, 1.05);
  EXPECT_EQ(o.friction_scale, 0.5);
  EXPECT_EQ(o.noise_joint_pos, 0.01);
  EXPECT_EQ(o.noise_joint_vel, 0.02);
  EXPECT_EQ(o.noise_orientation, 0.03);
  EXPECT_EQ(o.noise_gyro, 0.04);
  EXPECT_EQ(o.noise_velocity, 0.05);
  // No randomization ranges: the mismatch is fixed.
  EXPECT_EQ(o.mass_scale_min, 1);
  EXPECT_EQ(o.mass_scale_max, 1);
}

TEST(TerrainForTest, SizesTheTerrainToTheCommandedPath) {
  EXPECT_EQ(TerrainFor(Parse("")).half_size, 10);  // At least 10 m.
  // 0.6 m/s for 30 s: an 18 m path -> 1.5 x 18 + 5 = 32 m.
  EXPECT_EQ(TerrainFor(Parse("duration = 30\n[[command]]\nvx = 0.6\n")).half_size, 32);
  EXPECT_EQ(TerrainFor(Parse("duration = 600\n[[command]]\nvx = 1\n")).half_size, 50);  // Capped.
  EXPECT_EQ(TerrainFor(Parse("[terrain]\nhalf_size = 4\n")).half_size, 4);  // Given: kept.
}

}  // namespace
}  // namespace cascade::eval
