// The control loop allocates nothing: a Rollout's tick (Simulation's Measure, SetTorques and
// Step, StandingController or CascadeController, stance switches and policy queries
// included, with a terminator and an observer) makes no heap allocation once warmed up. This program
// replaces the global operator new/delete with counting versions (hence its own
// executable) and also counts MuJoCo's own allocations through mju_user_malloc.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include "cascade/control/balance.h"
#include "cascade/control/cascade_controller.h"
#include "cascade/control/motion_policy.h"
#include "cascade/rollout/pool.h"
#include "cascade/rollout/rollout.h"
#include "cascade/train/episode.h"
#include "support/robots.h"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<long> g_mujoco_allocations{0};

void* CountedAlloc(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}

// MuJoCo lays out its model and data buffers assuming 64-byte aligned blocks.
void* MujocoMalloc(std::size_t size) {
  g_mujoco_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::aligned_alloc(64, (size + 63) / 64 * 64);
}
void MujocoFree(void* p) { std::free(p); }
}  // namespace

void* operator new(std::size_t size) { return CountedAlloc(size); }
void* operator new[](std::size_t size) { return CountedAlloc(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace cascade::control {
namespace {

TEST(CountingAllocatorTest, CountsAllocations) {
  const long before = g_allocations.load();
  auto* v = new std::vector<int>(1000);
  delete v;
  EXPECT_GE(g_allocations.load() - before, 2);
}

class NoAllocTest : public ::testing::TestWithParam<const char*> {};

// Counts MuJoCo's own allocations while it lives; it must outlive every MuJoCo object
// made under it (declare it first).
struct MujocoAllocationHooks {
  MujocoAllocationHooks() {
    mju_user_malloc = MujocoMalloc;
    mju_user_free = MujocoFree;
  }
  ~MujocoAllocationHooks() {
    mju_user_malloc = nullptr;
    mju_user_free = nullptr;
  }
};

// Cassie on flat ground with its hand-chosen stepping gait: a policy that steps from the
// first tick. `error` says why it could not be loaded.
struct Stepping {
  Stepping() : asset(test::LoadAsset("cassie")), world(test::MakeWorld(asset, "flat")) {
    if (!LoadPolicyForRobot(std::string(CASCADE_TEST_POLICIES_DIR) + "/cassie_step_in_place.json", asset.description,
                            &policy, &error)) {
      return;
    }
    if (!world) error = "cannot make Cassie's world";
  }
  robot::RobotAsset asset;
  policy::Policy policy;
  std::unique_ptr<sim::World> world;
  std::string error;
};

TEST_P(NoAllocTest, ControlTicksAllocateNothing) {
  const MujocoAllocationHooks hooks;  // Before any MuJoCo object exists.
  {
    std::unique_ptr<sim::World> world = test::MakeWorld(test::LoadAsset(GetParam()), "flat");
    ASSERT_NE(world, nullptr);
    sim::SimOptions options = sim::SimOptions::Table5();
    options.torque_delay_steps = 2;
    options.noise_joint_pos = 0.001;
    options.noise_gyro = 0.01;
    sim::Simulation sim(*world, options);
    sim.Randomize(3);
    StandingController controller(sim.model(), sim.index(), sim.description(), control::StandSpecOf(sim.description()));
    rollout::Rollout run(sim, controller);
    run.Start(-1);
    auto tick = [&] { ASSERT_TRUE(run.Tick()); };
    for (int i = 0; i < 50; ++i) tick();  // Warm-up.
    ASSERT_GT(g_mujoco_allocations.load(), 0) << "the MuJoCo allocation hook is not in use";
    const long before = g_allocations.load();
    const long mujoco_before = g_mujoco_allocations.load();
    for (int i = 0; i < 100; ++i) tick();
    const long allocated = g_allocations.load() - before;
    const long mujoco_allocated = g_mujoco_allocations.load() - mujoco_before;
    EXPECT_EQ(allocated, 0) << "operator new calls in 100 control ticks";
    EXPECT_EQ(mujoco_allocated, 0) << "mju_malloc calls in 100 control ticks";
    EXPECT_FALSE(sim.Unstable());
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, NoAllocTest, ::testing::Values("rabbit", "cassie", "digit"),
                         test::StringParamName());

TEST(NoAllocTest, CascadeControllerTicksAllocateNothingAcrossSwitches) {
  const MujocoAllocationHooks hooks;
  {
    const Stepping cassie;
    ASSERT_TRUE(cassie.error.empty()) << cassie.error;
    sim::SimOptions options;
    options.torque_delay_steps = 2;
    options.noise_joint_pos = 0.001;
    options.noise_gyro = 0.01;
    sim::Simulation sim(*cassie.world, options);
    sim.ResetToStand();
    CascadeController controller(sim.model(), sim.index(), sim.description(),
                                 control::RegulatorSpecOf(sim.description()), cassie.policy);
    controller.SetCommand({0, 0, 0});
    controller.Reset(sim.Measure());
    // The rollout as training steps it: a terminator that checks every tick, a counter.
    struct Switches final : rollout::Observer {
      long count = 0;
      void OnTick(rollout::Rollout& run) override {
        if (run.walking()->status().switched) ++count;
      }
    } counter;
    rollout::FallTerminator fall;
    rollout::Rollout run(sim, controller);
    run.AddObserver(&fall);
    run.AddObserver(&counter);
    run.Start(-1);
    const long& switches = counter.count;
    auto tick = [&] { ASSERT_TRUE(run.Tick()); };
    for (int i = 0; i < 50; ++i) tick();  // Warm-up.
    ASSERT_GT(g_mujoco_allocations.load(), 0) << "the MuJoCo allocation hook is not in use";
    const long before = g_allocations.load();
    const long mujoco_before = g_mujoco_allocations.load();
    const long switches_before = switches;
    const long queries_before = controller.status().policy_queries;
    for (int i = 0; i < 2400; ++i) tick();  // 1.2 s of stepping: ~6 stance switches.
    const long allocated = g_allocations.load() - before;
    const long mujoco_allocated = g_mujoco_allocations.load() - mujoco_before;
    EXPECT_EQ(allocated, 0) << "operator new calls in 2400 cascade control ticks";
    EXPECT_EQ(mujoco_allocated, 0) << "mju_malloc calls in 2400 cascade control ticks";
    EXPECT_GE(switches - switches_before, 2) << "no stance switch inside the counted window";
    EXPECT_GE(controller.status().policy_queries - queries_before, 2);
    EXPECT_FALSE(sim.Unstable());
    EXPECT_GT(sim.Measure().base_position[2], 0.8);
  }
}

// A whole training episode (EpisodeRunner::Run: the pool state, the command, Table 5
// randomization, the rollout with its scorer) allocates nothing once the runner exists.
TEST(NoAllocTest, TrainingEpisodesAllocateNothing) {
  const MujocoAllocationHooks hooks;
  {
    const Stepping cassie;
    ASSERT_TRUE(cassie.error.empty()) << cassie.error;
    std::string error;
    rollout::PoolOptions pool_options;
    pool_options.count = 2;
    rollout::StatePool pool;
    ASSERT_TRUE(rollout::BuildPool(*cassie.world, pool_options, &pool, &error)) << error;
    train::EpisodeConfig config;
    config.steps = 2000;
    train::EpisodeRunner runner(*cassie.world, pool, cassie.policy, train::EpisodeSpecsOf(cassie.world->description()),
                                config);
    const std::vector<double> params = GetParameters(cassie.policy);
    runner.Run(params.data(), 1);  // Warm-up.
    const long before = g_allocations.load();
    const long mujoco_before = g_mujoco_allocations.load();
    const train::EpisodeResult r = runner.Run(params.data(), 2);
    const long allocated = g_allocations.load() - before;
    const long mujoco_allocated = g_mujoco_allocations.load() - mujoco_before;
    EXPECT_EQ(allocated, 0) << "operator new calls in one training episode";
    EXPECT_EQ(mujoco_allocated, 0) << "mju_malloc calls in one training episode";
    EXPECT_GT(r.sim_steps, 100);
    EXPECT_GE(r.policy_queries, 1);
  }
}

}  // namespace
}  // namespace cascade::control
