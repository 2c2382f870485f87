// Tests for the simulation core: determinism, state save/restore, torque clipping and
// delay, dynamics randomization, measurement noise, pushes (against momentum) and the
// ground reaction force estimate (against MuJoCo's own contact forces).
#include "cascade/sim/simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cascade/control/balance.h"
#include "cascade/mj/handles.h"
#include "support/robots.h"
#include "support/stand.h"

namespace cascade::sim {
namespace {

// One compiled world per robot and terrain, shared by the tests of this program.
const World& SharedWorld(const std::string& robot, const std::string& terrain = "flat") {
  static std::map<std::string, std::unique_ptr<World>> worlds;
  std::unique_ptr<World>& w = worlds[robot + "|" + terrain];
  if (!w) w = test::MakeWorld(test::LoadAsset(robot), terrain);
  if (!w) throw std::runtime_error("cannot make the world for " + robot);
  return *w;
}

// A deterministic, varied torque pattern within (and, by `scale`, beyond) the limits.
void PatternTorques(const Simulation& sim, int tick, double scale, std::vector<double>* torques) {
  for (int a = 0; a < sim.model()->nu; ++a) {
    (*torques)[a] = scale * sim.index().actuators[a].torque_limit * std::sin(0.01 * tick + a);
  }
}

// Base z (free joint or vertical slide) in qpos.
double& BaseZ(const Simulation& sim, mjData* d) {
  const mjModel* m = sim.model();
  const int base = sim.index().base_body;
  for (int j = m->body_jntadr[base]; j < m->body_jntadr[base] + m->body_jntnum[base]; ++j) {
    if (m->jnt_type[j] == mjJNT_FREE) return d->qpos[m->jnt_qposadr[j] + 2];
    if (m->jnt_type[j] == mjJNT_SLIDE && m->jnt_axis[3 * j + 2] > 0.5) return d->qpos[m->jnt_qposadr[j]];
  }
  throw std::runtime_error("no vertical base joint");
}

// Which qpos entries are quaternion components (free and ball joints).
std::vector<bool> QuaternionEntries(const mjModel* m) {
  std::vector<bool> quat(m->nq, false);
  for (int j = 0; j < m->njnt; ++j) {
    const int adr = m->jnt_qposadr[j];
    if (m->jnt_type[j] == mjJNT_FREE) for (int k = 3; k < 7; ++k) quat[adr + k] = true;
    if (m->jnt_type[j] == mjJNT_BALL) for (int k = 0; k < 4; ++k) quat[adr + k] = true;
  }
  return quat;
}

TEST(SimulationTest, SameTorquesGiveBitIdenticalStates) {
  const World& world = SharedWorld("cassie");
  Simulation a(world), b(world);
  control::StandingController controller(a.model(), a.index(), a.description(), control::StandSpecOf(a.description()));
  std::vector<double> torques(a.model()->nu), extra(a.model()->nu);
  for (int i = 0; i < 2000; ++i) {
    controller.Compute(a.model(), a.data(), a.Measure(), torques.data());
    PatternTorques(a, i, 0.05, &extra);
    for (size_t k = 0; k < torques.size(); ++k) torques[k] += extra[k];
    b.Measure();
    a.SetTorques(torques.data());
    b.SetTorques(torques.data());
    a.Step();
    b.Step();
  }
  const int nq = a.model()->nq, nv = a.model()->nv;
  EXPECT_EQ(std::memcmp(a.data()->qpos, b.data()->qpos, sizeof(double) * nq), 0);
  EXPECT_EQ(std::memcmp(a.data()->qvel, b.data()->qvel, sizeof(double) * nv), 0);
  EXPECT_EQ(a.time(), b.time());
  EXPECT_NEAR(a.time(), 1.0, 1e-9);
}

TEST(SimulationTest, SaveAndResetRestoreTheExactState) {
  const World& world = SharedWorld("cassie");
  Simulation sim(world);
  std::vector<double> torques(sim.model()->nu);
  for (int i = 0; i < 300; ++i) {
    PatternTorques(sim, i, 0.3, &torques);
    sim.SetTorques(torques.data());
    sim.Step();
  }
  const State saved = sim.Save();
  EXPECT_EQ(saved.time, sim.time());
  ASSERT_EQ(saved.qpos.size(), static_cast<size_t>(sim.model()->nq));
  ASSERT_EQ(saved.qvel.size(), static_cast<size_t>(sim.model()->nv));
  EXPECT_EQ(std::memcmp(saved.qpos.data(), sim.data()->qpos, sizeof(double) * saved.qpos.size()), 0);

  auto run = [&](std::vector<double>* qpos) {
    for (int i = 0; i < 400; ++i) {
      PatternTorques(sim, 1000 + i, 0.3, &torques);
      sim.SetTorques(torques.data());
      sim.Step();
    }
    qpos->assign(sim.data()->qpos, sim.data()->qpos + sim.model()->nq);
  };
  std::vector<double> first, second;
  run(&first);
  sim.Reset(saved);
  EXPECT_EQ(sim.time(), saved.time);
  const State restored = sim.Save();
  EXPECT_EQ(restored.qvel, saved.qvel);
  // qpos is exact, except that mj_forward renormalizes quaternions in place (the base's
  // free joint and Cassie's ball joints), which may change their last bit.
  const std::vector<bool> quat = QuaternionEntries(sim.model());
  for (size_t i = 0; i < saved.qpos.size(); ++i) {
    if (quat[i]) {
      EXPECT_NEAR(restored.qpos[i], saved.qpos[i], 4e-16) << i;
    } else {
      EXPECT_EQ(restored.qpos[i], saved.qpos[i]) << i;
    }
  }

  run(&second);
  sim.Reset(saved);
  std::vector<double> third;
  run(&third);
  EXPECT_EQ(second, third);  // Reset is a deterministic restart point.
  // The continuation after Reset matches the original to solver tolerance.
  for (size_t i = 0; i < first.size(); ++i) EXPECT_NEAR(first[i], second[i], 1e-6) << i;
}

TEST(SimulationTest, SetTorquesClipsToTheLimits) {
  const World& world = SharedWorld("digit");
  Simulation sim(world);
  const mjModel* m = sim.model();
  std::vector<double> torques(m->nu);
  for (int a = 0; a < m->nu; ++a) {
    const double limit = sim.index().actuators[a].torque_limit;
    torques[a] = (a % 3 == 0 ? 10 : a % 3 == 1 ? -10 : 0.5) * limit;
  }
  sim.SetTorques(torques.data());
  for (int a = 0; a < m->nu; ++a) {
    const robot::ActuatorIndex& ai = sim.index().actuators[a];
    const double expected = std::clamp(torques[a], -ai.torque_limit, ai.torque_limit);
    EXPECT_NEAR(sim.data()->ctrl[a] * m->actuator_gear[6 * a], expected, 1e-12 * ai.torque_limit) << ai.name;
    if (m->actuator_ctrllimited[a]) {
      EXPECT_LE(sim.data()->ctrl[a], m->actuator_ctrlrange[2 * a + 1] * (1 + 1e-12)) << ai.name;
      EXPECT_GE(sim.data()->ctrl[a], m->actuator_ctrlrange[2 * a] * (1 + 1e-12)) << ai.name;
    }
  }
  // And the applied joint torque is what was set (gear x ctrl, motors).
  sim.Step();
  for (int a = 0; a < m->nu; ++a) {
    const robot::ActuatorIndex& ai = sim.index().actuators[a];
    const double expected = std::clamp(torques[a], -ai.torque_limit, ai.torque_limit);
    EXPECT_NEAR(sim.data()->qfrc_actuator[ai.dof], expected, 1e-9 * ai.torque_limit) << ai.name;
  }
}

TEST(SimulationTest, TorqueDelayDelaysByExactlyNSteps) {
  const World& world = SharedWorld("cassie");
  for (int delay : {0, 1, 3}) {
    SCOPED_TRACE("delay " + std::to_string(delay));
    SimOptions options;
    options.torque_delay_steps = delay;
    Simulation sim(world, options);
    const mjModel* m = sim.model();
    auto command = [&](int tick, int a) { return 0.001 * (tick + 1) * (a + 1) * sim.index().actuators[a].torque_limit; };
    std::vector<double> torques(m->nu);
    for (int round = 0; round < 2; ++round) {  // The second round checks that ResetToStand clears the line.
      for (int tick = 0; tick < 12; ++tick) {
        for (int a = 0; a < m->nu; ++a) torques[a] = command(tick, a);
        sim.SetTorques(torques.data());
        for (int a = 0; a < m->nu; ++a) {
          const double applied = sim.data()->ctrl[a] * m->actuator_gear[6 * a];
          const double expected = tick < delay ? 0 : command(tick - delay, a);
          ASSERT_NEAR(applied, expected, 1e-12) << "tick " << tick << " actuator " << a << " round " << round;
        }
        sim.Step();
      }
      sim.ResetToStand();
    }
  }
}

TEST(SimulationTest, RandomizeScalesMassesWithinTable5AndIsReproducible) {
  const World& world = SharedWorld("cassie");
  const mjModel* nominal = world.model();
  const std::vector<double> world_mass(nominal->body_mass, nominal->body_mass + nominal->nbody);
  Simulation a(world, SimOptions::Table5()), b(world, SimOptions::Table5()), c(world, SimOptions::Table5());
  ASSERT_NE(a.model(), world.model()) << "a randomized simulation needs its own model";
  a.Randomize(7);
  b.Randomize(7);
  c.Randomize(8);
  int changed = 0;
  for (int i = 1; i < nominal->nbody; ++i) {
    const double m0 = nominal->body_mass[i];
    ASSERT_GT(m0, 0) << i;
    const double k = a.model()->body_mass[i] / m0;
    EXPECT_GE(k, 0.85 - 1e-12) << i;
    EXPECT_LE(k, 1.15 + 1e-12) << i;
    if (std::abs(k - 1) > 1e-6) ++changed;
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(a.model()->body_inertia[3 * i + j], k * nominal->body_inertia[3 * i + j],
                  1e-12 * nominal->body_inertia[3 * i + j]);
      const double p0 = nominal->body_ipos[3 * i + j];
      const double p = a.model()->body_ipos[3 * i + j];
      EXPECT_GE(std::abs(p), 0.95 * std::abs(p0) - 1e-15) << i;
      EXPECT_LE(std::abs(p), 1.05 * std::abs(p0) + 1e-15) << i;
      EXPECT_EQ(p, b.model()->body_ipos[3 * i + j]);
    }
    EXPECT_EQ(a.model()->body_mass[i], b.model()->body_mass[i]) << "same seed, body " << i;
  }
  EXPECT_GT(changed, nominal->nbody / 2);
  EXPECT_NE(std::memcmp(a.model()->body_mass, c.model()->body_mass, sizeof(double) * nominal->nbody), 0);
  EXPECT_NE(mj_getTotalmass(a.model()), mj_getTotalmass(nominal));
  // The shared model is never touched.
  EXPECT_EQ(std::vector<double>(nominal->body_mass, nominal->body_mass + nominal->nbody), world_mass);

  a.RestoreNominal();
  const size_t nb = nominal->nbody;
  EXPECT_EQ(std::memcmp(a.model()->body_mass, nominal->body_mass, sizeof(double) * nb), 0);
  EXPECT_EQ(std::memcmp(a.model()->body_inertia, nominal->body_inertia, sizeof(double) * 3 * nb), 0);
  EXPECT_EQ(std::memcmp(a.model()->body_ipos, nominal->body_ipos, sizeof(double) * 3 * nb), 0);
}

TEST(SimulationTest, WithoutRandomizationTheSharedModelIsUsedAndRandomizeIsANoOp) {
  const World& world = SharedWorld("rabbit");
  Simulation sim(world);
  EXPECT_EQ(sim.model(), world.model());
  const std::vector<double> before(world.model()->body_mass, world.model()->body_mass + world.model()->nbody);
  sim.Randomize(3);
  EXPECT_EQ(std::vector<double>(sim.model()->body_mass, sim.model()->body_mass + sim.model()->nbody), before);
}

TEST(SimulationTest, NoiseChangesMeasurementsButNotTheState) {
  const World& world = SharedWorld("cassie");
  SimOptions noisy;
  noisy.noise_joint_pos = 0.01;
  noisy.noise_joint_vel = 0.1;
  noisy.noise_orientation = 0.01;
  noisy.noise_gyro = 0.05;
  noisy.noise_velocity = 0.05;
  noisy.noise_seed = 11;
  Simulation clean(world), a(world, noisy), b(world, noisy);
  control::StandingController controller(clean.model(), clean.index(), clean.description(),
                                         control::StandSpecOf(clean.description()));
  std::vector<double> torques(clean.model()->nu);
  const int nq = clean.model()->nq;
  for (int i = 0; i < 200; ++i) {
    const Measurements& mc = clean.Measure();
    const Measurements& ma = a.Measure();
    const Measurements& mb = b.Measure();
    // Clean measurements are the state; noisy ones are not, but repeat for the same seed.
    ASSERT_EQ(std::memcmp(mc.qpos.data(), clean.data()->qpos, sizeof(double) * nq), 0);
    ASSERT_EQ(ma.qpos, mb.qpos);
    ASSERT_EQ(ma.rpy, mb.rpy);
    if (i == 0) {
      for (const robot::ActuatorIndex& ai : clean.index().actuators) {
        EXPECT_NE(ma.qpos[ai.qpos], mc.qpos[ai.qpos]) << ai.name;
        EXPECT_NE(ma.qvel[ai.dof], mc.qvel[ai.dof]) << ai.name;
        EXPECT_LT(std::abs(ma.qpos[ai.qpos] - mc.qpos[ai.qpos]), 0.06) << ai.name;
      }
      for (int k = 0; k < 3; ++k) {
        EXPECT_NE(ma.rpy[k], mc.rpy[k]);
        EXPECT_NE(ma.angular_velocity_heading[k], mc.angular_velocity_heading[k]);
        EXPECT_NE(ma.base_velocity_world[k], mc.base_velocity_world[k]);
        EXPECT_EQ(ma.base_position[k], mc.base_position[k]);  // Not a noisy channel.
      }
    }
    controller.Compute(clean.model(), clean.data(), mc, torques.data());
    clean.SetTorques(torques.data());
    a.SetTorques(torques.data());
    b.SetTorques(torques.data());
    clean.Step();
    a.Step();
    b.Step();
  }
  // Noise never reached the physics.
  EXPECT_EQ(std::memcmp(clean.data()->qpos, a.data()->qpos, sizeof(double) * nq), 0);
  EXPECT_EQ(std::memcmp(clean.data()->qvel, a.data()->qvel, sizeof(double) * clean.model()->nv), 0);
}

TEST(SimulationTest, ResetToStandPlacesTheFeetOnTheTerrain) {
  for (const char* terrain : {"flat", "slope:5", "slope:8:1.0", "rough:0.05:0.8:3"}) {
    SCOPED_TRACE(terrain);
    const World& world = SharedWorld("cassie", terrain);
    Simulation sim(world);
    sim.ResetToStand(0.7, -0.4, 0.5);
    const Measurements& m = sim.Measure();
    EXPECT_NEAR(m.rpy[2], 0.5, 1e-6);
    const double* key = sim.model()->key_qpos + sim.index().stand_key * sim.model()->nq;
    EXPECT_NEAR(m.base_position[0], key[0] + 0.7, 1e-9);
    EXPECT_NEAR(m.base_position[1], key[1] - 0.4, 1e-9);
    // The lowest foot point touches the ground: the closest foot contact has zero distance.
    double closest = INFINITY;
    const mjData* d = sim.data();
    for (int c = 0; c < d->ncon; ++c) {
      for (const robot::SideIndex& s : sim.index().side) {
        for (int g : s.foot_geoms) {
          if (d->contact[c].geom1 == g || d->contact[c].geom2 == g) closest = std::min(closest, d->contact[c].dist);
        }
      }
    }
    // Flat: exact. Slope: a capsule's end placed with its lowest point on the plane sits
    // r (1 - cos slope) < 0.2 mm into it. Rough: MuJoCo collides with triangles,
    // TerrainHeight interpolates bilinearly.
    const std::string kind(terrain);
    const double tolerance = kind == "flat" ? 1e-6 : kind.rfind("slope", 0) == 0 ? 5e-4 : 2e-3;
    EXPECT_NEAR(closest, 0, tolerance);
  }
}

// A foot that MuJoCo's contype/conaffinity rule keeps off the terrain, or a floor of the
// model's that the feet would stand on instead, is refused at load with what to change.
TEST(WorldTest, RefusesFeetThatCannotTouchTheTerrainAndFloorsOfItsOwn) {
  robot::RobotAsset rabbit = test::LoadAsset("rabbit");
  std::string error;
  ASSERT_NE(World::Create(rabbit, TerrainSpec{}, &error), nullptr) << error;

  robot::RobotAsset off = rabbit;
  const std::string foot = "<geom name=\"left_foot\" type=\"sphere\"";
  const size_t at = off.model_xml.find(foot);
  ASSERT_NE(at, std::string::npos);
  off.model_xml.insert(at + foot.size(), " contype=\"2\" conaffinity=\"4\"");
  EXPECT_EQ(World::Create(off, TerrainSpec{}, &error), nullptr);
  EXPECT_EQ(error, rabbit.description_path +
                       ": joints.left.foot_geoms: geom 'left_foot' (contype 2, conaffinity 4) can never touch "
                       "cascade's terrain (contype 1, conaffinity 0): MuJoCo lets two geoms touch when one's contype "
                       "shares a bit with the other's conaffinity; give the foot an odd conaffinity (e.g. "
                       "conaffinity=\"1\") in " +
                       rabbit.model_path);

  robot::RobotAsset floor = rabbit;
  const size_t world = floor.model_xml.find("<worldbody>");
  ASSERT_NE(world, std::string::npos);
  floor.model_xml.insert(world + 11, "<geom type=\"plane\" size=\"5 5 0.1\" contype=\"1\" conaffinity=\"1\"/>");
  EXPECT_EQ(World::Create(floor, TerrainSpec{}, &error), nullptr);
  EXPECT_NE(error.find(rabbit.model_path + ": world geom #0 (unnamed) (contype 1, conaffinity 1) can touch the foot "
                                           "'left_foot': every experiment builds its own ground"),
            std::string::npos)
      << error;
  // robot.drop_world_geoms leaves the floor out: it neither collides nor shows.
  robot::RobotAsset dropped = floor;
  dropped.description.drop_world_geoms = {"*"};
  std::unique_ptr<World> without = World::Create(dropped, TerrainSpec{}, &error);
  ASSERT_NE(without, nullptr) << error;
  EXPECT_EQ(without->model()->geom_contype[0], 0);
  EXPECT_EQ(without->model()->geom_conaffinity[0], 0);
  EXPECT_EQ(without->model()->geom_rgba[3], 0);
  const int terrain = mj_name2id(without->model(), mjOBJ_GEOM, kTerrainGeom);
  ASSERT_GE(terrain, 0);
  EXPECT_EQ(without->model()->geom_contype[terrain], 1) << "cascade's own terrain stays";
  // A decorative world geom that touches nothing is fine.
  robot::RobotAsset decor = rabbit;
  decor.model_xml.insert(world + 11, "<geom name=\"decor\" type=\"box\" size=\"1 1 1\" pos=\"0 5 0\" "
                                     "contype=\"0\" conaffinity=\"0\"/>");
  EXPECT_NE(World::Create(decor, TerrainSpec{}, &error), nullptr) << error;
}

TEST(SimulationTest, RollPitchYawInvertsZyxRotation) {
  const double roll = 0.3, pitch = -0.2, yaw = 2.5;
  double q[4], qx[4] = {std::cos(roll / 2), std::sin(roll / 2), 0, 0};
  double qy[4] = {std::cos(pitch / 2), 0, std::sin(pitch / 2), 0};
  double qz[4] = {std::cos(yaw / 2), 0, 0, std::sin(yaw / 2)}, tmp[4];
  mju_mulQuat(tmp, qz, qy);
  mju_mulQuat(q, tmp, qx);
  double R[9];
  mju_quat2Mat(R, q);
  const Vec3 rpy = RollPitchYaw(R);
  EXPECT_NEAR(rpy[0], roll, 1e-12);
  EXPECT_NEAR(rpy[1], pitch, 1e-12);
  EXPECT_NEAR(rpy[2], yaw, 1e-12);
}

TEST(SimulationTest, UnstableDetectsNonFiniteState) {
  const World& world = SharedWorld("rabbit");
  Simulation sim(world);
  EXPECT_FALSE(sim.Unstable());
  sim.data()->qvel[2] = NAN;
  EXPECT_TRUE(sim.Unstable());
  sim.ResetToStand();
  EXPECT_FALSE(sim.Unstable());
}

TEST(PushTest, EndsAfterItsDuration) {
  const World& world = SharedWorld("cassie");
  Simulation sim(world);
  const int base = sim.index().base_body;
  const double dt = sim.model()->opt.timestep;
  for (int i = 0; i < 37; ++i) sim.Step();  // Start at an arbitrary time.
  sim.Push({30, -20, 10}, 0.05, {1, 2, 3});
  int pushed = 0;
  for (int i = 0; i < 200; ++i) {
    sim.Step();
    const double* f = sim.data()->xfrc_applied + 6 * base;
    if (i < 100) {
      EXPECT_EQ(f[0], 30) << i;
      EXPECT_EQ(f[1], -20) << i;
      EXPECT_EQ(f[2], 10) << i;
      EXPECT_EQ(f[5], 3) << i;
    } else {
      for (int k = 0; k < 6; ++k) EXPECT_EQ(f[k], 0) << "step " << i << " component " << k;
    }
    if (f[0] != 0) ++pushed;
  }
  EXPECT_EQ(pushed, static_cast<int>(std::lround(0.05 / dt)));
  // A new reset cancels a pending push.
  sim.Push({50, 0, 0}, 1.0);
  sim.ResetToStand();
  sim.Step();
  EXPECT_EQ(sim.data()->xfrc_applied[6 * base], 0);
}

// A push can act on any body: the force lands on that body only, and a push on another
// body afterwards leaves nothing behind on the first.
TEST(PushTest, ActsOnTheGivenBody) {
  const World& world = SharedWorld("cassie");
  Simulation sim(world);
  const int foot = mj_name2id(sim.model(), mjOBJ_BODY, "left_foot");
  const int base = sim.index().base_body;
  ASSERT_GE(foot, 0);
  EXPECT_EQ(sim.push_body(), base);
  sim.Push({0, 40, 0}, 0.01, {0, 0, 0}, foot);
  EXPECT_EQ(sim.push_body(), foot);
  EXPECT_EQ(sim.push_force()[1], 40);
  sim.Step();
  for (int b = 0; b < sim.model()->nbody; ++b) {
    EXPECT_EQ(sim.data()->xfrc_applied[6 * b + 1], b == foot ? 40 : 0) << "body " << b;
  }
  sim.Push({-25, 0, 0}, 0.01);  // Default: the base.
  sim.Step();
  EXPECT_EQ(sim.data()->xfrc_applied[6 * foot + 1], 0);
  EXPECT_EQ(sim.data()->xfrc_applied[6 * base], -25);
  for (int i = 0; i < 40; ++i) sim.Step();
  EXPECT_EQ(sim.push_force()[0], 0);
  EXPECT_EQ(sim.data()->xfrc_applied[6 * base], 0);
}

// A fixed model mismatch scales masses, inertias, COM offsets and friction exactly, on
// the simulation's own model; randomization then draws around the mismatched model.
TEST(SimulationTest, MismatchScalesTheModelDeterministically) {
  const World& world = SharedWorld("cassie");
  const mjModel* nominal = world.model();
  SimOptions options;
  options.mass_scale = 1.2;
  options.com_scale = 0.9;
  options.friction_scale = 0.5;
  Simulation sim(world, options);
  ASSERT_NE(sim.model(), nominal);
  EXPECT_EQ(sim.options().mass_scale, 1.2);
  for (int b = 1; b < nominal->nbody; ++b) {
    EXPECT_DOUBLE_EQ(sim.model()->body_mass[b], 1.2 * nominal->body_mass[b]) << b;
    for (int k = 0; k < 3; ++k) {
      EXPECT_DOUBLE_EQ(sim.model()->body_inertia[3 * b + k], 1.2 * nominal->body_inertia[3 * b + k]) << b;
      EXPECT_DOUBLE_EQ(sim.model()->body_ipos[3 * b + k], 0.9 * nominal->body_ipos[3 * b + k]) << b;
    }
  }
  for (int g = 0; g < nominal->ngeom; ++g) {
    EXPECT_DOUBLE_EQ(sim.model()->geom_friction[3 * g], 0.5 * nominal->geom_friction[3 * g]) << g;
    EXPECT_EQ(sim.model()->geom_friction[3 * g + 1], nominal->geom_friction[3 * g + 1]) << g;
  }
  EXPECT_NEAR(mj_getTotalmass(sim.model()), 1.2 * mj_getTotalmass(nominal), 1e-9);
  // The world's model is untouched, and RestoreNominal keeps the mismatch.
  EXPECT_EQ(world.model()->body_mass[1], nominal->body_mass[1]);
  sim.RestoreNominal();
  EXPECT_DOUBLE_EQ(sim.model()->body_mass[1], 1.2 * nominal->body_mass[1]);
  Simulation again(world, options);
  EXPECT_EQ(std::memcmp(again.model()->body_mass, sim.model()->body_mass, sizeof(double) * nominal->nbody), 0);
}

double Momentum(Simulation& sim, int axis) {
  return sim.index().total_mass * sim.Measure().com_velocity[axis];
}

// Cassie floating, gravity off: the push is the only external force, so the change in
// linear momentum equals the impulse (to integration round-off).
TEST(PushTest, FloatingRobotGainsExactlyTheImpulse) {
  robot::RobotAsset asset = test::LoadAsset("cassie");
  const std::string option = "<option timestep=\"0.0005\"";
  const size_t at = asset.model_xml.find(option);
  ASSERT_NE(at, std::string::npos);
  asset.model_xml.insert(at + 7, " gravity=\"0 0 0\" ");
  std::unique_ptr<World> world = test::MakeWorld(asset, "flat");
  ASSERT_NE(world, nullptr);
  Simulation sim(*world);
  BaseZ(sim, sim.data()) += 0.2;
  mj_forward(sim.model(), sim.data());
  ASSERT_EQ(sim.data()->ncon, 0);
  const Vec3 force = {120, -200, 80};
  double p0[3], p1[3];
  for (int k = 0; k < 3; ++k) p0[k] = Momentum(sim, k);
  sim.Push(force, 0.05);
  for (int i = 0; i < 100; ++i) sim.Step();
  mj_forward(sim.model(), sim.data());
  for (int k = 0; k < 3; ++k) p1[k] = Momentum(sim, k);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(p1[k] - p0[k], force[k] * 0.05, 1e-3 * std::abs(force[k] * 0.05)) << "axis " << k;
  }
  // After the push the momentum stays (joint armature, inertia that belongs to no body,
  // lets it drift slightly as the limbs swing).
  for (int i = 0; i < 100; ++i) sim.Step();
  mj_forward(sim.model(), sim.data());
  EXPECT_NEAR(Momentum(sim, 0), p1[0], 1e-3 * std::abs(p1[0]));
}

// Cassie standing under the balance controller: a short, strong push changes the
// horizontal momentum by about the impulse (ground friction also acts meanwhile).
TEST(PushTest, StandingRobotGainsAboutTheImpulse) {
  const World& world = SharedWorld("cassie");
  struct Case {
    int axis;
    double force, duration;
  };
  for (const Case& c : {Case{0, 1000, 0.01}, Case{1, 1000, 0.01}, Case{0, -500, 0.02}}) {
    SCOPED_TRACE("axis " + std::to_string(c.axis) + " force " + std::to_string(c.force));
    Simulation sim(world);
    test::RunStanding(sim, 0.5);  // Settle.
    control::StandingController controller(sim.model(), sim.index(), sim.description(),
                                           control::StandSpecOf(sim.description()));
    std::vector<double> torques(sim.model()->nu);
    const double p0 = Momentum(sim, c.axis);
    Vec3 force{0, 0, 0};
    force[c.axis] = c.force;
    sim.Push(force, c.duration);
    const long steps = std::lround(c.duration / sim.model()->opt.timestep);
    for (long i = 0; i < steps; ++i) {
      controller.Compute(sim.model(), sim.data(), sim.Measure(), torques.data());
      sim.SetTorques(torques.data());
      sim.Step();
    }
    mj_forward(sim.model(), sim.data());
    const double impulse = c.force * c.duration;
    EXPECT_NEAR(Momentum(sim, c.axis) - p0, impulse, 0.15 * std::abs(impulse));
  }
}

// Standing Cassie and Digit: the feet carry the weight, and each foot's estimate equals
// the contact force MuJoCo itself sums onto the foot body (mj_rnePostConstraint).
class GrfTest : public ::testing::TestWithParam<const char*> {};

TEST_P(GrfTest, MatchesWeightAndMuJoCoContactForces) {
  const World& world = SharedWorld(GetParam());
  Simulation sim(world);
  const test::StandStats stats = test::RunStanding(sim, 1.0);
  ASSERT_FALSE(stats.unstable);
  const mjModel* m = sim.model();
  mjData* d = sim.data();
  mj_forward(m, d);
  const Measurements& meas = sim.Measure();
  const double weight = sim.index().total_mass * -m->opt.gravity[2];
  const double total_z = meas.foot[0].grf[2] + meas.foot[1].grf[2];
  EXPECT_NEAR(total_z, weight, 0.03 * weight);
  // cfrc_ext also holds equality (connect) forces, and Cassie's plantar rod connects to its
  // foot body. Hide the equality rows so that MuJoCo sums contact forces only.
  const int ne = d->ne;
  d->ne = 0;
  mj_rnePostConstraint(m, d);
  d->ne = ne;
  for (int side = 0; side < 2; ++side) {
    SCOPED_TRACE(side == 0 ? "left" : "right");
    const FootState& f = meas.foot[side];
    EXPECT_TRUE(f.contact);
    EXPECT_GT(f.grf[2], 0.2 * weight);  // Both feet share the load.
    // Sum cfrc_ext's force part (last 3 of [torque; force], world frame) over the bodies
    // that hold the foot geoms.
    std::vector<int> bodies;
    for (int g : sim.index().side[side].foot_geoms) {
      if (std::find(bodies.begin(), bodies.end(), m->geom_bodyid[g]) == bodies.end()) bodies.push_back(m->geom_bodyid[g]);
    }
    double reference[3] = {0, 0, 0};
    for (int b : bodies) {
      for (int k = 0; k < 3; ++k) reference[k] += d->cfrc_ext[6 * b + 3 + k];
    }
    const double norm = std::sqrt(reference[0] * reference[0] + reference[1] * reference[1] + reference[2] * reference[2]);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(f.grf[k], reference[k], 1e-6 * norm) << "component " << k;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, GrfTest, ::testing::Values("cassie", "digit"),
                         test::StringParamName());

TEST(GrfTest, FeetInTheAirCarryNothing) {
  for (const char* robot : {"cassie", "digit", "rabbit"}) {
    SCOPED_TRACE(robot);
    const World& world = SharedWorld(robot);
    Simulation sim(world);
    test::RunStanding(sim, 0.2);  // Feet loaded.
    ASSERT_TRUE(sim.Measure().foot[0].contact);
    ASSERT_TRUE(sim.Measure().foot[1].contact);
    sim.ResetToStand();
    BaseZ(sim, sim.data()) += 0.2;
    mj_forward(sim.model(), sim.data());
    const Measurements& m = sim.Measure();
    for (int side = 0; side < 2; ++side) {
      EXPECT_FALSE(m.foot[side].contact) << side;
      for (int k = 0; k < 3; ++k) EXPECT_EQ(m.foot[side].grf[k], 0) << side << " " << k;
    }
  }
}

TEST(MeasureTest, ComAndFeetMatchMuJoCo) {
  const World& world = SharedWorld("digit");
  Simulation sim(world);
  test::RunStanding(sim, 0.2);
  const Measurements& m = sim.Measure();
  const mjData* d = sim.data();
  const robot::RobotIndex& index = sim.index();
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(m.com[k], d->subtree_com[3 * index.base_body + k]);
    EXPECT_EQ(m.base_position[k], d->xpos[3 * index.base_body + k]);
    EXPECT_EQ(m.foot[0].position[k], d->site_xpos[3 * index.side[0].foot_site + k]);
    EXPECT_EQ(m.foot[1].position[k], d->site_xpos[3 * index.side[1].foot_site + k]);
  }
  EXPECT_EQ(m.time, sim.time());
  // Left foot on the left.
  const double cy = std::cos(m.rpy[2]), sy = std::sin(m.rpy[2]);
  const double left_y = -sy * m.foot[0].position[0] + cy * m.foot[0].position[1];
  const double right_y = -sy * m.foot[1].position[0] + cy * m.foot[1].position[1];
  EXPECT_GT(left_y, right_y);
}

}  // namespace
}  // namespace cascade::sim
