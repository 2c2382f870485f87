// The one control loop: measure -> control -> physics step, tick after tick, with observers
// that watch it and terminators that end it. Training episodes, evaluation scenarios,
// `cascade run`, `play`, `stand`, the pool of start states, the benchmarks and the tests all
// step a robot through a Rollout, so the order of one tick is written once (see
// docs/architecture.md, "One tick").
#pragma once

#include <string>
#include <vector>

#include "cascade/control/cascade_controller.h"
#include "cascade/control/controller.h"
#include "cascade/sim/simulation.h"

namespace cascade::rollout {

/// Why a rollout ended.
enum class End {
  kRunning,   ///< Not ended yet.
  kDuration,  ///< It ran the ticks it was started with.
  kStopped,   ///< An observer (a terminator) called Stop.
  kUnstable,  ///< The physics step diverged; MuJoCo reset the state (see tick_time()).
};

class Rollout;

/// Watches a rollout; called on its thread, in the order the observers were added. An
/// observer that ends the rollout (a fall check, training's early termination (27)) is a
/// terminator: it calls Rollout::Stop from BeforeTick or OnTick.
class Observer {
 public:
  virtual ~Observer() = default;
  /// Once, from Rollout::Start; false stops the start with `*error` (e.g. a video that
  /// cannot be opened).
  virtual bool OnStart(Rollout&, std::string* error) {
    (void)error;
    return true;
  }
  /// At the start of each tick, before the measurement, on the state the tick starts from:
  /// where a fall is checked on the true state, a push starts, a command schedule moves on.
  virtual void BeforeTick(Rollout&) {}
  /// After the controller computed this tick's torques from this tick's measurements and
  /// they were handed to the simulation, before the physics step: what the tick measured,
  /// decided and scored. Stopping here skips the physics step.
  virtual void OnTick(Rollout&) {}
  /// After the physics step, unless it diverged.
  virtual void OnStep(Rollout&) {}
  /// Once, when the rollout ends (Rollout::end() says why).
  virtual void OnEnd(Rollout&) {}
};

/// Steps `sim` with `controller`. The caller resets both (start state, command) and then
/// calls Start; the rollout owns neither. Allocation-free per tick after Start.
class Rollout {
 public:
  /// Lifetime: `sim` and `controller` are referenced and must outlive the rollout.
  Rollout(sim::Simulation& sim, control::CascadeController& controller);
  /// Any other controller (the standing balance controller): walking() is null.
  Rollout(sim::Simulation& sim, control::Controller& controller);
  Rollout(const Rollout&) = delete;
  Rollout& operator=(const Rollout&) = delete;

  /// Adds an observer (not owned; it must outlive the rollout's runs). Before Start.
  void AddObserver(Observer* observer);
  /// Removes every observer.
  void ClearObservers() { observers_.clear(); }

  /// Starts a rollout of at most `ticks` ticks (< 0: until stopped) from the simulation's
  /// current state. False (with the observer's `*error`) when an observer's OnStart fails.
  bool Start(long ticks, std::string* error = nullptr);
  /// One tick; false once the rollout has ended (OnEnd has then been called). When the
  /// controller awaits a decision (control::Controller::AwaitingDecision) the tick stops
  /// after its ComputeTick and paused() is true; the next Tick, once the decision is given,
  /// finishes that tick (ResumeTick) instead of starting another.
  bool Tick();
  /// Ticks until the rollout ends, or pauses for a decision; returns why (kRunning when
  /// paused).
  End Run();
  /// The current tick waits for the controller's decision.
  bool paused() const { return paused_; }
  /// Ends the rollout at this point of the tick (from an observer). `cause` is kept for
  /// whoever reads the rollout afterwards (stop_cause()); the physics step is skipped when
  /// called before it.
  void Stop(int cause = 0);

  /// Times the physics steps from now on (physics_seconds); changes no result.
  void set_timing(bool on) { timing_ = on; }

  sim::Simulation& sim() { return sim_; }
  const sim::Simulation& sim() const { return sim_; }
  /// The cascade controller being stepped, or null for any other controller.
  const control::CascadeController* walking() const { return walking_; }
  /// Ticks completed (physics steps taken) since Start.
  long ticks() const { return ticks_done_; }
  long tick_limit() const { return tick_limit_; }
  /// The simulation time at the start of the current (or last) tick: when the rollout ended
  /// unstable, the time of the last state it had.
  double tick_time() const { return tick_time_; }
  /// This tick's measurements and torques. measured() is valid from the first tick's
  /// OnTick on (in OnEnd only when a tick measured: has_measured()).
  const sim::Measurements& measured() const { return *measured_; }
  bool has_measured() const { return measured_ != nullptr; }
  const std::vector<double>& torques() const { return torques_; }
  End end() const { return end_; }
  int stop_cause() const { return stop_cause_; }
  /// Time inside the physics steps since Start, with set_timing(true); else 0.
  double physics_seconds() const { return physics_seconds_; }

 private:
  Rollout(sim::Simulation& sim, control::Controller& controller, control::CascadeController* walking);
  void Finish(End why);
  // Calls `hook` on every observer in order; true (and ended) when one of them stopped it.
  bool Notify(void (Observer::*hook)(Rollout&));

  sim::Simulation& sim_;
  control::Controller& controller_;
  bool FinishTick();  // Torques to the simulation, OnTick, the physics step, OnStep.

  control::CascadeController* walking_;
  std::vector<Observer*> observers_;
  std::vector<double> torques_;
  const sim::Measurements* measured_ = nullptr;
  long tick_limit_ = 0;
  long ticks_done_ = 0;
  double tick_time_ = 0;
  End end_ = End::kRunning;
  int stop_cause_ = 0;
  bool stop_requested_ = false;
  bool paused_ = false;
  bool timing_ = false;
  double physics_seconds_ = 0;
};

/// The robot's true base state, read from mjData directly, so that neither the sensor noise
/// the controller sees nor its random stream touches what is judged or recorded.
struct TrueBase {
  sim::Vec3 position{};          ///< World (m).
  sim::Vec3 rpy{};               ///< Roll, pitch, yaw (rad).
  sim::Vec3 velocity_heading{};  ///< Base velocity in the heading frame of the true yaw (m/s).
};
TrueBase MeasureTrueBase(const sim::Simulation& sim);

/// True when the robot has fallen: the state is unstable, the base is lower than
/// robot.fall_height above the ground under it, or |roll| or |pitch| exceeds 1 rad.
bool HasFallen(const sim::Simulation& sim, const sim::Vec3& base_position, const sim::Vec3& rpy);

/// The fall check as a terminator: at the start of each tick, HasFallen on the true state
/// stops the rollout with cause kFell.
class FallTerminator final : public Observer {
 public:
  static constexpr int kFell = 1;
  void BeforeTick(Rollout& r) override;
};

}  // namespace cascade::rollout
