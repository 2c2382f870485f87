// The one control loop: the order of a tick's hooks, how a rollout ends (duration, a
// terminator before or after the controller, a diverging physics step, an observer that
// cannot start), and that the same start gives the same rollout.
#include "cascade/rollout/rollout.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "cascade/control/balance.h"
#include "support/robots.h"

namespace cascade::rollout {
namespace {

// Writes down every hook as it is called.
class Log final : public Observer {
 public:
  std::vector<std::string> calls;
  bool OnStart(Rollout& r, std::string*) override {
    calls.push_back("start " + std::to_string(r.ticks()));
    return true;
  }
  void BeforeTick(Rollout& r) override { calls.push_back("before " + std::to_string(r.ticks())); }
  void OnTick(Rollout& r) override { calls.push_back("tick " + std::to_string(r.ticks())); }
  void OnStep(Rollout& r) override { calls.push_back("step " + std::to_string(r.ticks())); }
  void OnEnd(Rollout& r) override { calls.push_back("end " + std::to_string(r.ticks())); }
};

// Calls Stop at a chosen tick, before or after the controller.
class StopAt final : public Observer {
 public:
  StopAt(long tick, bool before_control, int cause) : tick_(tick), before_(before_control), cause_(cause) {}
  void BeforeTick(Rollout& r) override {
    if (before_ && r.ticks() == tick_) r.Stop(cause_);
  }
  void OnTick(Rollout& r) override {
    if (!before_ && r.ticks() == tick_) r.Stop(cause_);
  }
  double time_at_stop = -1;
  void OnEnd(Rollout& r) override { time_at_stop = r.sim().time(); }

 private:
  long tick_;
  bool before_;
  int cause_;
};

struct Standing {
  Standing() : world(test::MakeWorld(test::LoadAsset("cassie"), "flat")) {
    sim = std::make_unique<sim::Simulation>(*world);
    sim->ResetToStand();
    controller = std::make_unique<control::StandingController>(sim->model(), sim->index(), sim->description(),
                                                               control::StandSpecOf(sim->description()));
  }
  double dt() const { return sim->model()->opt.timestep; }
  std::unique_ptr<sim::World> world;
  std::unique_ptr<sim::Simulation> sim;
  std::unique_ptr<control::StandingController> controller;
};

TEST(RolloutTest, HooksRunInTickOrderAndTheDurationEndsIt) {
  Standing s;
  Rollout r(*s.sim, *s.controller);
  Log log;
  r.AddObserver(&log);
  ASSERT_TRUE(r.Start(2));
  EXPECT_EQ(r.Run(), End::kDuration);
  EXPECT_EQ(log.calls, (std::vector<std::string>{"start 0", "before 0", "tick 0", "step 1", "before 1", "tick 1",
                                                 "step 2", "end 2"}));
  EXPECT_EQ(r.ticks(), 2);
  EXPECT_NEAR(s.sim->time(), 2 * s.dt(), 1e-12);
  EXPECT_EQ(r.walking(), nullptr);
  EXPECT_FALSE(r.Tick()) << "an ended rollout does not tick";
  EXPECT_EQ(log.calls.size(), 8u) << "OnEnd runs once";
}

TEST(RolloutTest, AStopBeforeTheControllerEndsTheTickThereAndKeepsItsCause) {
  Standing s;
  Rollout r(*s.sim, *s.controller);
  StopAt stop(3, /*before_control=*/true, 7);
  Log log;
  r.AddObserver(&stop);
  r.AddObserver(&log);
  ASSERT_TRUE(r.Start(100));
  EXPECT_EQ(r.Run(), End::kStopped);
  EXPECT_EQ(r.stop_cause(), 7);
  EXPECT_EQ(r.ticks(), 3);
  EXPECT_NEAR(stop.time_at_stop, 3 * s.dt(), 1e-12);
  // The observer after the terminator does not see the stopped tick.
  EXPECT_EQ(log.calls[log.calls.size() - 2], "step 3");
  EXPECT_EQ(log.calls.back(), "end 3");
}

TEST(RolloutTest, AStopAfterTheControllerSkipsThePhysicsStep) {
  Standing s;
  Rollout r(*s.sim, *s.controller);
  StopAt stop(4, /*before_control=*/false, 2);
  r.AddObserver(&stop);
  ASSERT_TRUE(r.Start(100));
  EXPECT_EQ(r.Run(), End::kStopped);
  EXPECT_EQ(r.ticks(), 4);
  EXPECT_NEAR(stop.time_at_stop, 4 * s.dt(), 1e-12) << "no step after the stop";
  EXPECT_NEAR(r.tick_time(), 4 * s.dt(), 1e-12);
}

TEST(RolloutTest, ADivergingStepEndsItAtTheLastStateItHad) {
  Standing s;
  // Breaks the state just before the physics step of tick 5.
  struct Break final : Observer {
    void OnTick(Rollout& r) override {
      if (r.ticks() == 5) r.sim().data()->qvel[0] = NAN;
    }
  } breaker;
  Rollout r(*s.sim, *s.controller);
  r.AddObserver(&breaker);
  ASSERT_TRUE(r.Start(100));
  EXPECT_EQ(r.Run(), End::kUnstable);
  EXPECT_EQ(r.ticks(), 6) << "the diverging step counts";
  EXPECT_NEAR(r.tick_time(), 5 * s.dt(), 1e-12);
}

TEST(RolloutTest, AnObserverThatCannotStartStopsTheStart) {
  Standing s;
  struct Refuse final : Observer {
    bool OnStart(Rollout&, std::string* error) override {
      *error = "video.mp4: cannot open";
      return false;
    }
  } refuse;
  Rollout r(*s.sim, *s.controller);
  r.AddObserver(&refuse);
  std::string error;
  EXPECT_FALSE(r.Start(10, &error));
  EXPECT_EQ(error, "video.mp4: cannot open");
  EXPECT_FALSE(r.Tick());
}

TEST(RolloutTest, TheFallTerminatorStopsARobotWithoutTorques) {
  Standing s;
  struct Limp final : control::Controller {
    void ComputeTick(const sim::Measurements&, const mjData*, double*) override {}
  } limp;
  Rollout r(*s.sim, limp);
  FallTerminator fall;
  r.AddObserver(&fall);
  ASSERT_TRUE(r.Start(std::lround(5.0 / s.dt())));
  EXPECT_EQ(r.Run(), End::kStopped);
  EXPECT_EQ(r.stop_cause(), FallTerminator::kFell);
  const TrueBase base = MeasureTrueBase(*s.sim);
  EXPECT_TRUE(HasFallen(*s.sim, base.position, base.rpy));
  EXPECT_LT(r.tick_time(), 5.0);

  // With the balance controller, the same robot stands the whole time.
  s.sim->ResetToStand();
  Rollout stand(*s.sim, *s.controller);
  stand.AddObserver(&fall);
  ASSERT_TRUE(stand.Start(std::lround(1.0 / s.dt())));
  EXPECT_EQ(stand.Run(), End::kDuration);
}

TEST(RolloutTest, TheSameStartGivesTheSameRollout) {
  Standing a, b;
  Rollout ra(*a.sim, *a.controller), rb(*b.sim, *b.controller);
  ASSERT_TRUE(ra.Start(500));
  ASSERT_TRUE(rb.Start(500));
  ra.Run();
  rb.Run();
  for (int i = 0; i < a.sim->model()->nq; ++i) EXPECT_EQ(a.sim->data()->qpos[i], b.sim->data()->qpos[i]) << i;
  // A restarted rollout counts from zero again.
  a.sim->ResetToStand();
  ASSERT_TRUE(ra.Start(3));
  EXPECT_EQ(ra.ticks(), 0);
  EXPECT_EQ(ra.Run(), End::kDuration);
  EXPECT_EQ(ra.ticks(), 3);
}

}  // namespace
}  // namespace cascade::rollout
