#include "cascade/rollout/rollout.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace cascade::rollout {

Rollout::Rollout(sim::Simulation& sim, control::Controller& controller, control::CascadeController* walking)
    : sim_(sim), controller_(controller), walking_(walking), torques_(static_cast<size_t>(sim.model()->nu), 0.0) {
  observers_.reserve(8);
}

Rollout::Rollout(sim::Simulation& sim, control::CascadeController& controller) : Rollout(sim, controller, &controller) {}

Rollout::Rollout(sim::Simulation& sim, control::Controller& controller) : Rollout(sim, controller, nullptr) {}

void Rollout::AddObserver(Observer* observer) { observers_.push_back(observer); }

bool Rollout::Start(long ticks, std::string* error) {
  tick_limit_ = ticks;
  ticks_done_ = 0;
  tick_time_ = sim_.time();
  measured_ = nullptr;
  std::fill(torques_.begin(), torques_.end(), 0.0);
  end_ = End::kRunning;
  stop_cause_ = 0;
  stop_requested_ = false;
  paused_ = false;
  physics_seconds_ = 0;
  std::string ignored;
  for (Observer* o : observers_) {
    if (!o->OnStart(*this, error ? error : &ignored)) {
      end_ = End::kStopped;
      return false;
    }
  }
  return true;
}

void Rollout::Stop(int cause) {
  if (stop_requested_) return;
  stop_requested_ = true;
  stop_cause_ = cause;
}

void Rollout::Finish(End why) {
  end_ = why;
  for (Observer* o : observers_) o->OnEnd(*this);
}

bool Rollout::Notify(void (Observer::*hook)(Rollout&)) {
  for (Observer* o : observers_) {
    (o->*hook)(*this);
    if (stop_requested_) {
      Finish(End::kStopped);
      return true;
    }
  }
  return false;
}

bool Rollout::Tick() {
  if (end_ != End::kRunning) return false;
  if (paused_) {
    // The decision the tick waited for has been given: finish it.
    paused_ = false;
    controller_.ResumeTick(*measured_, sim_.data(), torques_.data());
    return FinishTick();
  }
  tick_time_ = sim_.time();
  if (stop_requested_) {  // Stopped from OnStart or between ticks.
    Finish(End::kStopped);
    return false;
  }
  if (tick_limit_ >= 0 && ticks_done_ >= tick_limit_) {
    Finish(End::kDuration);
    return false;
  }
  if (Notify(&Observer::BeforeTick)) return false;
  // Measure exactly once per tick: with sensor noise, each measurement draws from the
  // simulation's noise stream.
  measured_ = &sim_.Measure();
  controller_.ComputeTick(*measured_, sim_.data(), torques_.data());
  if (controller_.AwaitingDecision()) {
    paused_ = true;
    return true;
  }
  return FinishTick();
}

bool Rollout::FinishTick() {
  sim_.SetTorques(torques_.data());
  if (Notify(&Observer::OnTick)) return false;
  if (timing_) {
    const auto t0 = std::chrono::steady_clock::now();
    sim_.Step();
    physics_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } else {
    sim_.Step();
  }
  ++ticks_done_;
  if (sim_.Unstable()) {
    Finish(End::kUnstable);
    return false;
  }
  return !Notify(&Observer::OnStep);
}

End Rollout::Run() {
  while (Tick() && !paused_) {
  }
  return end_;
}

TrueBase MeasureTrueBase(const sim::Simulation& sim) {
  const mjModel* m = sim.model();
  const mjData* d = sim.data();
  const int base = sim.index().base_body;
  TrueBase s;
  for (int i = 0; i < 3; ++i) s.position[i] = d->xpos[3 * base + i];
  s.rpy = sim::RollPitchYaw(d->xmat + 9 * base);
  double vel[6];
  mj_objectVelocity(m, d, mjOBJ_BODY, base, vel, 0);  // As Simulation::Measure: [rot; lin].
  const double cy = std::cos(s.rpy[2]), sy = std::sin(s.rpy[2]);
  s.velocity_heading = {cy * vel[3] + sy * vel[4], -sy * vel[3] + cy * vel[4], vel[5]};
  return s;
}

bool HasFallen(const sim::Simulation& sim, const sim::Vec3& base_position, const sim::Vec3& rpy) {
  const double min_height = sim.description().FallHeight();
  const double ground = sim.world().height()(base_position[0], base_position[1]);
  return sim.Unstable() || base_position[2] - ground < min_height || std::abs(rpy[0]) > 1.0 ||
         std::abs(rpy[1]) > 1.0;
}

void FallTerminator::BeforeTick(Rollout& r) {
  const TrueBase base = MeasureTrueBase(r.sim());
  if (HasFallen(r.sim(), base.position, base.rpy)) r.Stop(kFell);
}

}  // namespace cascade::rollout
