#include "cascade/train/step_envs.h"

#include <algorithm>
#include <cmath>

#include "cascade/control/motion_policy.h"
#include "cascade/sim/terrain.h"
#include "cascade/train/train_config.h"

namespace cascade::train {

StepEnvOptions DefaultStepEnvOptions(const robot::RobotDescription& description) {
  const TrainConfig defaults = RobotTrainDefaults(description);
  StepEnvOptions o;
  o.episode = defaults.episode;
  if (o.episode.steps == 0) o.episode.steps = DefaultEpisodeSteps(description);
  o.pool = defaults.pool;
  return o;
}

std::unique_ptr<StepEnvs> StepEnvs::Create(const robot::RobotAsset& robot, const StepEnvOptions& options,
                                           std::string* error) {
  if (options.count < 1 || options.count > 4096) {
    *error = "step environments: count must be in [1, 4096] (got " + std::to_string(options.count) + ")";
    return nullptr;
  }
  if (options.episode.steps < 0 || options.pool.count < 1) {
    *error = "step environments: episode steps must be >= 0 and the pool must hold at least one state";
    return nullptr;
  }
  for (size_t i = 0; i < options.pushes.size(); ++i) {
    const EpisodePush& p = options.pushes[i];
    const bool finite = std::isfinite(p.start) && std::isfinite(p.duration) && std::isfinite(p.force[0]) &&
                        std::isfinite(p.force[1]) && std::isfinite(p.force[2]);
    if (!finite || p.start < 0 || !(p.duration > 0) || (i > 0 && p.start < options.pushes[i - 1].start)) {
      *error = "step environments: push " + std::to_string(i) +
               ": needs a finite force, start >= 0 (in order) and duration > 0";
      return nullptr;
    }
  }
  EpisodeSpecs specs;
  sim::TerrainSpec terrain;
  if (!ReadEpisodeSpecs(robot.description, &specs, error) || !sim::ParseTerrain(options.terrain, &terrain, error)) {
    return nullptr;
  }
  std::unique_ptr<StepEnvs> envs(new StepEnvs());
  envs->world_ = sim::World::Create(robot, terrain, error);
  if (!envs->world_) return nullptr;
  // The start states are balanced on flat ground, as the trainer's are.
  std::unique_ptr<sim::World> flat;
  if (terrain.kind != sim::TerrainSpec::Kind::kFlat && !(flat = sim::World::Create(robot, sim::TerrainSpec{}, error))) {
    return nullptr;
  }
  if (!rollout::BuildPool(flat ? *flat : *envs->world_, options.pool, &envs->pool_, error)) return nullptr;
  EpisodeConfig episode = options.episode;
  if (episode.steps == 0) episode.steps = DefaultEpisodeSteps(robot.description);
  const policy::Policy structure = control::MakePolicy(robot.description);
  for (int i = 0; i < options.count; ++i) {
    envs->runners_.push_back(std::make_unique<EpisodeRunner>(*envs->world_, envs->pool_, structure, specs, episode));
    if (!options.pushes.empty()) envs->runners_.back()->set_pushes(options.pushes);
  }
  envs->threads_ = std::make_unique<parallel::WorkerPool>(parallel::ThreadsFor(options.threads, options.count));
  envs->observation_size_ = structure.input_count();
  envs->action_size_ = structure.output_count();
  for (const policy::OutputSpec& o : structure.outputs) {
    envs->low_.push_back(o.lo);
    envs->high_.push_back(o.hi);
  }
  envs->clamped_.assign(static_cast<size_t>(options.count) * envs->action_size_, 0.0);
  return envs;
}

StepEnvs::~StepEnvs() = default;

void StepEnvs::ResetOne(int i, uint64_t seed, double* observation) {
  EpisodeRunner& r = *runners_[static_cast<size_t>(i)];
  r.BeginSteps(seed);
  std::copy(r.observation().begin(), r.observation().end(), observation);
}

void StepEnvs::Reset(const uint64_t* seeds, double* observations) {
  threads_->Run(runners_.size(), [&](size_t i, int) {
    ResetOne(static_cast<int>(i), seeds[i], observations + i * static_cast<size_t>(observation_size_));
  });
}

void StepEnvs::Step(const double* actions, double* observations, double* rewards, bool* terminated, bool* truncated) {
  const size_t m = static_cast<size_t>(action_size_), f = static_cast<size_t>(observation_size_);
  threads_->Run(runners_.size(), [&](size_t i, int) {
    EpisodeRunner& r = *runners_[i];
    double* a = clamped_.data() + i * m;
    for (size_t k = 0; k < m; ++k) a[k] = std::clamp(actions[i * m + k], low_[k], high_[k]);
    const EpisodeRunner::StepOutcome out = r.StepWith(a);
    rewards[i] = out.reward;
    terminated[i] = r.stepping_done() && r.stepped().terminated;
    truncated[i] = r.stepping_done() && !r.stepped().terminated;
    std::copy(r.observation().begin(), r.observation().end(), observations + i * f);
  });
}

EpisodeResult StepEnvs::RunEpisode(const std::vector<double>& params, uint64_t seed) {
  // On the pool's thread, where the stepped episodes run, so that the two compare.
  EpisodeResult result;
  threads_->Run(1, [&](size_t, int) { result = runners_.front()->Run(params.data(), seed); });
  return result;
}

}  // namespace cascade::train
