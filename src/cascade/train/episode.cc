#include "cascade/train/episode.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>

#include "cascade/control/balance.h"
#include "cascade/math/angle.h"

namespace cascade::train {
namespace {

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  // Fixed by the code (not by the standard library's distribution implementation).
  const double u = static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
  return lo + (hi - lo) * u;
}

using math::WrapAngle;

sim::SimOptions EpisodeSimOptions(const EpisodeConfig& config) {
  sim::SimOptions o = config.randomize ? sim::SimOptions::Table5() : sim::SimOptions{};
  o.measure_com_velocity = false;  // Nothing in a walking episode reads it.
  return o;
}

}  // namespace

bool ReadEpisodeSpecs(const robot::RobotDescription& description, EpisodeSpecs* out, std::string* error) {
  EpisodeSpecs specs;
  if (!ReadRewardSpec(description, &specs.reward, error) ||
      !ReadTerminationSpec(description, &specs.termination, error) ||
      !control::ReadRegulatorSpec(description, &specs.regulation, error)) {
    return false;
  }
  *out = specs;
  return true;
}

bool LoadCheckedRobot(const std::string& name_or_path, robot::RobotAsset* asset, std::string* error) {
  return LoadCheckedRobot(name_or_path, {}, asset, error);
}

bool LoadCheckedRobot(const std::string& name_or_path, const std::map<std::string, double>& set,
                      robot::RobotAsset* asset, std::string* error) {
  robot::RobotAsset loaded;
  control::StandSpec stand;
  EpisodeSpecs episode;
  if (!robot::LoadRobot(name_or_path, set, &loaded, error) ||
      !control::ReadStandSpec(loaded.description, &stand, error) ||
      !ReadEpisodeSpecs(loaded.description, &episode, error)) {
    // A value from the set reads as if the file had it: say where it came from.
    if (!set.empty()) *error += " (with the config's robot_set applied)";
    return false;
  }
  *asset = std::move(loaded);
  return true;
}

EpisodeSpecs EpisodeSpecsOf(const robot::RobotDescription& description) {
  return {RewardSpecOf(description), TerminationSpecOf(description), control::RegulatorSpecOf(description)};
}

void MeasureRewardInputs(const robot::RobotDescription& d, const sim::Measurements& s,
                         const control::ControllerStatus& st, double ground_height, double heading, RewardInputs* in) {
  in->vbar_x = st.velocity.vbar_x;
  in->vbar_y = st.velocity.vbar_y;
  in->height = s.base_position[2] - ground_height;
  const double qx = 0.5 * (s.foot[0].position[0] + s.foot[1].position[0]);
  const double qy = 0.5 * (s.foot[0].position[1] + s.foot[1].position[1]);
  in->com_to_feet = d.planar ? std::abs(s.com[0] - qx) : std::hypot(s.com[0] - qx, s.com[1] - qy);
  in->roll = d.planar ? 0 : s.rpy[0];
  in->pitch = s.rpy[1];
  in->yaw_error = d.planar ? 0 : WrapAngle(s.rpy[2] - heading);
  in->roll_rate = d.planar ? 0 : s.angular_velocity_heading[0];
  in->pitch_rate = s.angular_velocity_heading[1];
  in->yaw_rate = d.planar ? 0 : s.angular_velocity_heading[2];
  const double fdx = s.foot[0].position[0] - s.foot[1].position[0];
  const double fdy = s.foot[0].position[1] - s.foot[1].position[1];
  in->feet_distance = d.planar ? std::abs(fdx) : std::hypot(fdx, fdy);
  const sim::FootState& stance_foot = s.foot[st.stance];
  in->stance_foot_speed2 = 0;
  for (int i = 0; i < 3; ++i) {
    in->stance_foot_speed2 += stance_foot.linear_velocity[i] * stance_foot.linear_velocity[i] +
                              stance_foot.angular_velocity[i] * stance_foot.angular_velocity[i];
  }
}

CommandOverride StratifiedCommand(const EpisodeConfig& config, int k, int n) {
  int stride = std::max(1, static_cast<int>(std::lround(0.618 * n)));
  while (std::gcd(stride, n) != 1) ++stride;
  const int j = static_cast<int>((static_cast<long>(k) * stride) % n);
  const auto centre = [n](double lo, double hi, int bin) { return lo + (hi - lo) * (bin + 0.5) / n; };
  return {centre(config.vx_min, config.vx_max, k), centre(config.vy_min, config.vy_max, j)};
}

// Scores an episode tick by tick: counts the steps by what ended them, ends the episode
// on (27) (or only on a fall), and sums the reward (13) and the tracking error.
class EpisodeScorer final : public rollout::Observer {
 public:
  EpisodeScorer(const sim::World& world, const control::CascadeController& controller, const EpisodeSpecs& specs,
                const EpisodeConfig& config)
      : world_(world),
        controller_(controller),
        specs_(specs),
        config_(config),
        reward_average_steps_(static_cast<int>(specs.reward.velocity_steps)),
        reward_steps_average_(reward_average_steps_) {}

  void Begin(EpisodeResult* out, double heading, bool fall_only) {
    out_ = out;
    heading_ = heading;
    fall_only_ = fall_only;
    violated_ = false;
    error_sum_ = 0;
    error_count_ = 0;
    reward_average_pending_ = true;
  }

  void OnTick(rollout::Rollout& r) override {
    const robot::RobotDescription& d = world_.description();
    const sim::Measurements& s = r.measured();
    const control::ControllerStatus& st = controller_.status();
    EpisodeResult& out = *out_;
    const double dt = r.sim().model()->opt.timestep;  // The terms below are per tick.
    if (reward_average_steps_ > 0) {
      if (reward_average_pending_) {  // Until a step completes: the controller's vbar at the first tick.
        reward_steps_average_.Reset(st.velocity.vbar_x, st.velocity.vbar_y);
        reward_average_pending_ = false;
      }
      if (st.switched && st.steps > 1) {
        const double ticks = static_cast<double>(st.last_step_ticks);
        reward_steps_average_.AddStep(st.step_average_x * ticks, st.step_average_y * ticks, st.last_step_ticks);
      }
    }
    if (st.switched && st.steps > 1) {
      ++out.step_ends[static_cast<size_t>(st.last_step_end)];
      out.step_seconds += st.last_step_duration;
      if (!st.last_step_lifted) ++out.dragged_steps;
      const bool standing = !st.last_step_lifted || (st.last_step_end == control::StepEnd::kMinPhase &&
                                                     2 * st.last_step_guard_hold > st.last_step_duration);
      if (standing) ++out.standing_steps;
      const double pace_target = specs_.reward.short_step_phase * d.step_duration;  // short_step and long_step's
      if (specs_.reward.guard_hold > 0 && st.last_step_end == control::StepEnd::kMinPhase) {
        const double held_ticks = st.last_step_guard_hold / dt;
        const double penalty = -specs_.reward.guard_hold * held_ticks;
        out.guard_hold_penalty += penalty;
        out.total += penalty;
      }
      if (specs_.reward.short_step > 0) {
        const double shortfall = pace_target - st.last_step_duration;
        if (shortfall > 0) {
          const double penalty = -specs_.reward.short_step * shortfall / dt;
          out.short_step_penalty += penalty;
          out.total += penalty;
        }
      }
      if (specs_.reward.long_step > 0 && !standing) {
        const double pace = std::min(1.0, st.last_step_duration / pace_target);
        const double bonus = specs_.reward.long_step * pace * st.last_step_duration / dt;
        out.long_step_bonus += bonus;
        out.total += bonus;
      }
    }
    // The command the controller follows (ramped toward the sampled one, see GaitSpec).
    in_.vx_cmd = controller_.command().vx;
    in_.vy_cmd = controller_.command().vy;
    MeasureRewardInputs(d, s, st, world_.height()(s.base_position[0], s.base_position[1]), heading_, &in_);
    if (reward_average_steps_ > 0) {
      in_.vbar_x = reward_steps_average_.mean_x();
      in_.vbar_y = reward_steps_average_.mean_y();
    }
    const Termination full = TerminationCause(specs_.termination, d.planar, in_);
    if (full != Termination::kNone && !violated_) {
      violated_ = true;
      out.steps_within_termination = r.ticks();
    }
    const Termination cause = fall_only_ ? FallCause(specs_.termination, d.planar, in_) : full;
    if (cause != Termination::kNone) {
      out.terminated = true;
      out.termination = cause;
      r.Stop(static_cast<int>(cause));
      return;
    }
    // The torques as handed to the simulation (after its clamp and any delay).
    const mjModel* m = r.sim().model();
    const mjData* data = r.sim().data();
    in_.control_squared = 0;
    for (int a = 0; a < m->nu; ++a) {
      // Torque as a fraction of the actuator's limit: dimensionless, so one weight serves
      // robots of any size and gearing.
      const robot::ActuatorIndex& act = r.sim().index().actuators[a];
      const double u = data->ctrl[a] * act.gear / act.torque_limit;
      in_.control_squared += u * u;
    }
    const RewardVector rv = RewardTerms(specs_.reward, in_);
    for (int i = 0; i < kRewardTerms; ++i) {
      const double weighted = specs_.reward.weights[i] * rv[i];
      out.terms[i] += weighted;
      out.total += weighted;
    }
    if (st.switched && s.time >= config_.tracking_after) {
      // The average of the step that just ended (vbar: with regulator.velocity_steps, v^ls
      // is the one before it; else the two are equal at a switch).
      error_sum_ +=
          std::abs(st.velocity.vbar_x - in_.vx_cmd) + (d.planar ? 0 : std::abs(st.velocity.vbar_y - in_.vy_cmd));
      ++error_count_;
    }
  }

  void OnEnd(rollout::Rollout& r) override {
    EpisodeResult& out = *out_;
    out.sim_steps = r.ticks();
    if (r.end() == rollout::End::kUnstable) {
      out.terminated = true;
      out.termination = Termination::kUnstable;
    }
    if (!violated_) out.steps_within_termination = out.sim_steps;
    out.policy_queries = controller_.status().policy_queries;
    out.mean_velocity_error = error_count_ > 0 ? error_sum_ / static_cast<double>(error_count_) : NAN;
  }

 private:
  const sim::World& world_;
  const control::CascadeController& controller_;
  const EpisodeSpecs& specs_;
  const EpisodeConfig& config_;
  EpisodeResult* out_ = nullptr;
  double heading_ = 0;
  bool fall_only_ = false;
  bool violated_ = false;  // (27) fired already (in a fall-only episode).
  double error_sum_ = 0;
  long error_count_ = 0;
  RewardInputs in_;
  int reward_average_steps_ = 0;                // reward.velocity_steps; 0: the controller's vbar.
  control::StepsAverage reward_steps_average_;  // What r_vx, r_vy compare when it is > 0.
  bool reward_average_pending_ = true;          // Reset from the controller at the first tick.
};

// Shows a benchmark the state before every physics step of a timed episode.
class EpisodeRunner::RecordingObserver final : public rollout::Observer {
 public:
  explicit RecordingObserver(StateRecorder* recorder) : recorder_(recorder) {}
  void OnTick(rollout::Rollout& r) override { recorder_->Record(r.sim().model(), r.sim().data()); }

 private:
  StateRecorder* recorder_;
};

// Starts each push at the first tick at (or within half a step of) its start time.
class EpisodeRunner::PushObserver final : public rollout::Observer {
 public:
  explicit PushObserver(std::vector<EpisodePush> pushes) : pushes_(std::move(pushes)) {}
  bool OnStart(rollout::Rollout&, std::string*) override {
    next_ = 0;
    return true;
  }
  void BeforeTick(rollout::Rollout& r) override {
    sim::Simulation& sim = r.sim();
    const double dt = sim.model()->opt.timestep;
    const double t = static_cast<double>(r.ticks()) * dt;
    while (next_ < pushes_.size() && t >= pushes_[next_].start - 0.5 * dt) {
      const EpisodePush& p = pushes_[next_++];
      sim::Vec3 force = p.force;
      if (p.heading_frame) {
        const double yaw = rollout::MeasureTrueBase(sim).rpy[2];
        const double c = std::cos(yaw), s = std::sin(yaw);
        force = {c * p.force[0] - s * p.force[1], s * p.force[0] + c * p.force[1], p.force[2]};
      }
      sim.Push(force, p.duration);
    }
  }

 private:
  std::vector<EpisodePush> pushes_;
  size_t next_ = 0;
};

void EpisodeRunner::set_pushes(std::vector<EpisodePush> pushes) {
  pushes_ = pushes.empty() ? nullptr : std::make_unique<PushObserver>(std::move(pushes));
  rollout_.ClearObservers();
  if (pushes_) rollout_.AddObserver(pushes_.get());
  rollout_.AddObserver(scorer_.get());
  if (recording_) rollout_.AddObserver(recording_.get());
}

EpisodeRunner::EpisodeRunner(const sim::World& world, const rollout::StatePool& pool, const policy::Policy& structure,
                             const EpisodeSpecs& specs, const EpisodeConfig& config)
    : world_(world),
      pool_(pool),
      specs_(specs),
      config_(config),
      sim_(world, EpisodeSimOptions(config)),
      controller_(sim_.model(), sim_.index(), sim_.description(), specs_.regulation, structure),
      rollout_(sim_, controller_),
      scorer_(std::make_unique<EpisodeScorer>(world, controller_, specs_, config_)) {
  rollout_.AddObserver(scorer_.get());
}

EpisodeRunner::~EpisodeRunner() = default;

void EpisodeRunner::set_timing(bool on, StateRecorder* recorder) {
  timing_ = on;
  rollout_.set_timing(on);
  rollout_.ClearObservers();
  if (pushes_) rollout_.AddObserver(pushes_.get());
  rollout_.AddObserver(scorer_.get());
  recording_.reset();
  if (on && recorder) {
    // After the scorer: the recorder sees the state just before the physics step.
    recording_ = std::make_unique<RecordingObserver>(recorder);
    rollout_.AddObserver(recording_.get());
  }
}

void EpisodeRunner::Setup(const double* params, uint64_t seed, const CommandOverride* command, int steps,
                          bool fall_only, double min_phase, EpisodeResult* out) {
  std::mt19937_64 rng(seed);
  const robot::RobotDescription& d = world_.description();
  const size_t start = static_cast<size_t>(rng() % pool_.states.size());
  out->vx_cmd = Uniform(rng, config_.vx_min, config_.vx_max);
  out->vy_cmd = d.planar ? 0 : Uniform(rng, config_.vy_min, config_.vy_max);
  if (command) {
    out->vx_cmd = command->vx;
    out->vy_cmd = d.planar ? 0 : command->vy;
  }
  const uint64_t randomization_seed = rng();
  if (config_.randomize) {
    sim_.Randomize(randomization_seed);
  }
  sim_.Reset(pool_.states[start]);
  if (params) controller_.SetPolicyParameters(params);
  controller_.set_external_actions(params == nullptr);
  controller_.set_min_phase(min_phase);
  const double heading = sim_.Measure().rpy[2];
  controller_.SetCommand({out->vx_cmd, out->vy_cmd, heading});
  controller_.Reset(sim_.Measure());
  scorer_->Begin(out, heading, fall_only);
  rollout_.Start(steps > 0 ? steps : config_.steps);
}

EpisodeResult EpisodeRunner::Run(const double* params, uint64_t seed, const CommandOverride* command, int steps,
                                 bool fall_only, double min_phase) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point episode_start = timing_ ? Clock::now() : Clock::time_point{};
  EpisodeResult out;
  stepping_done_ = true;
  Setup(params, seed, command, steps, fall_only, min_phase, &out);
  rollout_.Run();
  scorer_->Begin(nullptr, 0, false);  // `out` is about to go.
  if (timing_) {
    out.physics_seconds = rollout_.physics_seconds();
    out.wall_seconds = std::chrono::duration<double>(Clock::now() - episode_start).count();
  }
  return out;
}

void EpisodeRunner::BeginSteps(uint64_t seed, const CommandOverride* command, int steps) {
  stepped_ = EpisodeResult{};
  stepping_done_ = false;
  Setup(nullptr, seed, command, steps, false, 0, &stepped_);
}

EpisodeRunner::StepOutcome EpisodeRunner::StepWith(const double* action) {
  StepOutcome outcome;
  if (stepping_done_) return outcome;
  controller_.SetStepAction(action);
  const double before = stepped_.total;
  const rollout::End end = rollout_.Run();
  outcome.reward = stepped_.total - before;
  if (end != rollout::End::kRunning) {
    stepping_done_ = true;
    outcome.terminated = stepped_.terminated;
    outcome.truncated = !stepped_.terminated;
    scorer_->Begin(nullptr, 0, false);
  }
  return outcome;
}

}  // namespace cascade::train
