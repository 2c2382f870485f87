// Raw simulation speed of each robot, and the cost of the standing controller on top.
// Each benchmark starts from the standing keyframe and restores it every 1000 steps, so
// every iteration simulates a robot in ground contact (not a falling or lying one).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "cascade/control/balance.h"
#include "cascade/control/cascade_controller.h"
#include "cascade/control/motion_policy.h"
#include "cascade/rollout/rollout.h"
#include "cascade/sim/simulation.h"

namespace {

namespace policy = cascade::policy;
constexpr int kStepsBetweenResets = 1000;

struct Fixture {
  cascade::robot::RobotAsset asset;
  std::unique_ptr<cascade::sim::World> world;
  std::unique_ptr<cascade::sim::Simulation> sim;
  cascade::sim::State stand;

  explicit Fixture(const std::string& robot) {
    std::string error;
    if (!cascade::robot::LoadRobot(std::string(CASCADE_BENCH_MODELS_DIR) + "/" + robot, &asset, &error) ||
        !(world = cascade::sim::World::Create(asset, {}, &error))) {
      throw std::runtime_error(error);
    }
    sim = std::make_unique<cascade::sim::Simulation>(*world);
    sim->ResetToStand();
    stand = sim->Save();
  }
};

// mj_step alone on a standing robot: the standing controller's torques for 1000 ticks
// are recorded first, then replayed (a copy into ctrl) while only mj_step is timed.
void BM_MjStep(benchmark::State& state, const std::string& robot) {
  Fixture f(robot);
  cascade::control::StandingController controller(f.sim->model(), f.sim->index(), f.sim->description(),
                                                  cascade::control::StandSpecOf(f.sim->description()));
  const mjModel* m = f.sim->model();
  mjData* d = f.sim->data();
  std::vector<double> ctrl(static_cast<size_t>(kStepsBetweenResets) * m->nu);
  struct Recorder final : cascade::rollout::Observer {
    std::vector<double>* ctrl = nullptr;
    void OnTick(cascade::rollout::Rollout& r) override {
      const int nu = r.sim().model()->nu;
      std::copy(r.sim().data()->ctrl, r.sim().data()->ctrl + nu, ctrl->begin() + r.ticks() * nu);
    }
  } recorder;
  recorder.ctrl = &ctrl;
  cascade::rollout::Rollout stand(*f.sim, controller);
  stand.AddObserver(&recorder);
  stand.Start(kStepsBetweenResets);
  stand.Run();
  f.sim->Reset(f.stand);
  int n = 0;
  for (auto _ : state) {
    std::copy(ctrl.begin() + static_cast<long>(n) * m->nu, ctrl.begin() + static_cast<long>(n + 1) * m->nu, d->ctrl);
    mj_step(m, d);
    if (++n == kStepsBetweenResets) {
      state.PauseTiming();
      f.sim->Reset(f.stand);
      n = 0;
      state.ResumeTiming();
    }
  }
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// One full standing tick of a Rollout: measure, balance controller, torques, step.
void BM_StandingTick(benchmark::State& state, const std::string& robot) {
  Fixture f(robot);
  cascade::control::StandingController controller(f.sim->model(), f.sim->index(), f.sim->description(),
                                                  cascade::control::StandSpecOf(f.sim->description()));
  cascade::rollout::Rollout rollout(*f.sim, controller);
  rollout.Start(-1);
  int n = 0;
  for (auto _ : state) {
    rollout.Tick();
    if (++n == kStepsBetweenResets) {
      state.PauseTiming();
      f.sim->Reset(f.stand);
      rollout.Start(-1);
      n = 0;
      state.ResumeTiming();
    }
  }
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// The controller alone (measurements + balance), without stepping.
void BM_StandingControllerOnly(benchmark::State& state, const std::string& robot) {
  Fixture f(robot);
  cascade::control::StandingController controller(f.sim->model(), f.sim->index(), f.sim->description(),
                                                  cascade::control::StandSpecOf(f.sim->description()));
  std::vector<double> torques(f.sim->model()->nu);
  for (auto _ : state) {
    controller.Compute(f.sim->model(), f.sim->data(), f.sim->Measure(), torques.data());
    benchmark::DoNotOptimize(torques.data());
  }
}

// One motion-policy query (pi_y: 6 features -> 24/28 coefficients), as at every switch.
void BM_PolicyQuery(benchmark::State& state, const std::string& robot) {
  Fixture f(robot);
  policy::Policy p = cascade::control::MakePolicy(f.asset.description);
  std::vector<double> params(p.ParameterCount());
  for (size_t i = 0; i < params.size(); ++i) params[i] = 0.1 * std::sin(0.37 * static_cast<double>(i));
  cascade::control::SetParameters(params.data(), &p);
  std::vector<double> features(p.input_count(), 0.1), action(p.output_count()), scratch(p.ScratchSize());
  for (auto _ : state) {
    p.Evaluate(features.data(), action.data(), scratch.data());
    benchmark::DoNotOptimize(action.data());
  }
}

// One cascade control tick (features, switching, Bezier references, regulators, PD) on a
// robot stepping in place with the hand-chosen coefficients, without the physics step.
void BM_CascadeTick(benchmark::State& state, const std::string& robot) {
  Fixture f(robot);
  policy::Policy p;
  std::string error;
  if (!cascade::control::LoadPolicyForRobot(std::string(CASCADE_BENCH_POLICIES_DIR) + "/" + robot +
                                                "_step_in_place.json",
                                            f.asset.description, &p, &error)) {
    state.SkipWithError(error.c_str());
    return;
  }
  cascade::control::CascadeController controller(f.sim->model(), f.sim->index(), f.sim->description(),
                                                 cascade::control::RegulatorSpecOf(f.sim->description()), p);
  controller.Reset(f.sim->Measure());
  std::vector<double> torques(f.sim->model()->nu);
  // Walk 1 s first so the tick is timed mid-gait, then time Compute on fresh measurements.
  cascade::rollout::Rollout walk(*f.sim, controller);
  walk.Start(2000);
  walk.Run();
  const cascade::sim::Measurements& m = f.sim->Measure();
  for (auto _ : state) {
    controller.Compute(m, torques.data());
    benchmark::DoNotOptimize(torques.data());
  }
}

// Measurements of the state (what the controller reads each tick).
void BM_Measure(benchmark::State& state, const std::string& robot) {
  Fixture f(robot);
  for (auto _ : state) benchmark::DoNotOptimize(&f.sim->Measure());
}

}  // namespace

BENCHMARK_CAPTURE(BM_PolicyQuery, cassie, std::string("cassie"));
BENCHMARK_CAPTURE(BM_PolicyQuery, digit, std::string("digit"));
BENCHMARK_CAPTURE(BM_CascadeTick, cassie, std::string("cassie"));
BENCHMARK_CAPTURE(BM_Measure, cassie, std::string("cassie"));
BENCHMARK_CAPTURE(BM_MjStep, rabbit, std::string("rabbit"));
BENCHMARK_CAPTURE(BM_MjStep, cassie, std::string("cassie"));
BENCHMARK_CAPTURE(BM_MjStep, digit, std::string("digit"));
BENCHMARK_CAPTURE(BM_StandingTick, rabbit, std::string("rabbit"));
BENCHMARK_CAPTURE(BM_StandingTick, cassie, std::string("cassie"));
BENCHMARK_CAPTURE(BM_StandingTick, digit, std::string("digit"));
BENCHMARK_CAPTURE(BM_StandingControllerOnly, cassie, std::string("cassie"));
BENCHMARK_CAPTURE(BM_StandingControllerOnly, digit, std::string("digit"));

BENCHMARK_MAIN();
