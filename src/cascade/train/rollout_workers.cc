#include "cascade/train/rollout_workers.h"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <map>
#include <type_traits>

#include "cascade/control/motion_policy.h"
#include "cascade/parallel/cluster.h"
#include "cascade/parallel/message.h"
#include "cascade/train/train_config.h"

namespace cascade::train {
namespace {

using parallel::Cluster;
using parallel::Put;
using parallel::PutString;
using parallel::Take;
using parallel::TakeString;

// The messages from the leader (Cluster::Broadcast); the first byte says which.
constexpr char kSetup = 'S';  // folder, config.toml text, threads
constexpr char kRun = 'R';    // a batch of jobs
// parallel::kStopMessage is sent by Cluster::Finalize.

// Results cross ranks as their bytes: every rank runs the same binary.
static_assert(std::is_trivially_copyable_v<EpisodeResult>);

// The jobs, each parameter vector once (the episodes of one candidate, and the evaluation
// episodes, share theirs).
std::string EncodeJobs(const std::vector<RolloutJob>& jobs, size_t dimension) {
  std::map<const double*, uint32_t> index;
  std::vector<const double*> vectors;
  for (const RolloutJob& j : jobs) {
    if (index.emplace(j.params, static_cast<uint32_t>(vectors.size())).second) vectors.push_back(j.params);
  }
  std::string out(1, kRun);
  Put(&out, static_cast<uint64_t>(dimension));
  Put(&out, static_cast<uint64_t>(vectors.size()));
  for (const double* v : vectors) out.append(reinterpret_cast<const char*>(v), dimension * sizeof(double));
  Put(&out, static_cast<uint64_t>(jobs.size()));
  for (const RolloutJob& j : jobs) {
    Put(&out, index[j.params]);
    Put(&out, j.seed);
    Put(&out, static_cast<uint8_t>(j.command.has_value()));
    Put(&out, j.command ? j.command->vx : 0.0);
    Put(&out, j.command ? j.command->vy : 0.0);
    Put(&out, static_cast<int32_t>(j.steps));
    Put(&out, static_cast<uint8_t>(j.fall_only));
    Put(&out, j.min_phase);
  }
  return out;
}

bool DecodeJobs(const std::string& in, std::vector<std::vector<double>>* vectors, std::vector<RolloutJob>* jobs) {
  size_t at = 1;
  uint64_t dimension = 0, count = 0, n = 0;
  if (!Take(in, &at, &dimension) || !Take(in, &at, &count)) return false;
  vectors->assign(count, std::vector<double>(dimension));
  for (std::vector<double>& v : *vectors) {
    if (at + dimension * sizeof(double) > in.size()) return false;
    std::memcpy(v.data(), in.data() + at, dimension * sizeof(double));
    at += dimension * sizeof(double);
  }
  if (!Take(in, &at, &n)) return false;
  jobs->assign(n, RolloutJob{});
  for (RolloutJob& j : *jobs) {
    uint32_t v = 0;
    uint8_t has_command = 0, fall_only = 0;
    double vx = 0, vy = 0;
    int32_t steps = 0;
    if (!Take(in, &at, &v) || v >= count || !Take(in, &at, &j.seed) || !Take(in, &at, &has_command) ||
        !Take(in, &at, &vx) || !Take(in, &at, &vy) || !Take(in, &at, &steps) || !Take(in, &at, &fall_only) ||
        !Take(in, &at, &j.min_phase)) {
      return false;
    }
    j.params = (*vectors)[v].data();
    if (has_command) j.command = CommandOverride{vx, vy};
    j.steps = steps;
    j.fall_only = fall_only != 0;
  }
  return at == in.size();
}

std::string EncodeResults(const EpisodeResult* results, size_t n) {
  return std::string(reinterpret_cast<const char*>(results), n * sizeof(EpisodeResult));
}

}  // namespace

RolloutWorkers::RolloutWorkers(const sim::World& world, const rollout::StatePool& pool, const policy::Policy& structure,
                               const EpisodeConfig& config, int threads, const std::string& folder,
                               const std::string& config_text)
    : config_(config),
      dimension_(structure.ParameterCount()),
      runners_(static_cast<size_t>(std::max(1, threads))),
      pool_(threads, [&, specs = EpisodeSpecsOf(world.description())](int worker) {
        runners_[static_cast<size_t>(worker)] = std::make_unique<EpisodeRunner>(world, pool, structure, specs, config_);
      }) {
  if (Cluster::leader() && Cluster::size() > 1 && !folder.empty()) {
    std::string setup(1, kSetup);
    PutString(&setup, folder);
    PutString(&setup, config_text);
    Put(&setup, static_cast<int32_t>(threads));
    Cluster::Broadcast(&setup);
  }
}

RolloutWorkers::~RolloutWorkers() = default;

void RolloutWorkers::set_timing(bool on, StateRecorder* recorder) {
  timing_ = on;
  for (std::unique_ptr<EpisodeRunner>& r : runners_) r->set_timing(on, recorder);
}

void RolloutWorkers::RunRange(size_t begin, size_t end) {
  results_.resize(jobs_.size());
  pool_.Run(end - begin, [this, begin](size_t k, int worker) {
    const size_t i = begin + k;
    const RolloutJob& job = jobs_[i];
    results_[i] = runners_[static_cast<size_t>(worker)]->Run(
        job.params, job.seed, job.command ? &*job.command : nullptr, job.steps, job.fall_only, job.min_phase);
  });
}

void RolloutWorkers::Run() {
  results_.resize(jobs_.size());
  const int ranks = Cluster::size();
  if (ranks <= 1 || timing_ || !Cluster::leader()) {
    RunRange(0, jobs_.size());
    return;
  }
  std::string batch = EncodeJobs(jobs_, dimension_);
  Cluster::Broadcast(&batch);
  size_t begin = 0, end = 0;
  Cluster::Share(jobs_.size(), 0, ranks, &begin, &end);
  RunRange(begin, end);
  const auto own_done = std::chrono::steady_clock::now();
  std::vector<std::string> all;
  Cluster::Gather(EncodeResults(results_.data() + begin, end - begin), &all);
  ++traffic_.batches;
  traffic_.bytes_sent += static_cast<double>(batch.size());
  traffic_.wait_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - own_done).count();
  for (int r = 1; r < ranks; ++r) {
    Cluster::Share(jobs_.size(), r, ranks, &begin, &end);
    const std::string& bytes = all[static_cast<size_t>(r)];
    if (bytes.size() != (end - begin) * sizeof(EpisodeResult)) {
      Cluster::Abort(fmt::format("rank {} sent {} bytes of results for {} episodes", r, bytes.size(), end - begin));
    }
    std::memcpy(static_cast<void*>(results_.data() + begin), bytes.data(), bytes.size());
    traffic_.bytes_gathered += static_cast<double>(bytes.size());
  }
}

struct EpisodeServer::Served {
  robot::RobotAsset asset;
  std::unique_ptr<sim::World> world;
  rollout::StatePool pool;
  policy::Policy structure;
  std::unique_ptr<RolloutWorkers> workers;
  std::vector<std::vector<double>> vectors;
};

EpisodeServer::EpisodeServer() = default;
EpisodeServer::~EpisodeServer() = default;

bool EpisodeServer::Handle(const std::string& message) {
  if (message.empty() || (message[0] != kSetup && message[0] != kRun)) return false;
  if (message[0] == kSetup) {
    size_t at = 1;
    std::string folder, config_text, error;
    int32_t threads = 1;
    if (!TakeString(message, &at, &folder) || !TakeString(message, &at, &config_text) ||
        !Take(message, &at, &threads)) {
      Cluster::Abort("a malformed set-up message from rank 0");
    }
    served_.reset();
    auto s = std::make_unique<Served>();
    TrainConfig config;
    if (!ParseConfig(config_text, folder + "/config.toml", &config, &error) ||
        !robot::LoadRobot(folder + "/robot.toml", &s->asset, &error) ||
        !(s->world = sim::World::Create(s->asset, sim::TerrainSpec{}, &error)) ||
        !rollout::LoadPool(folder + "/pool.json", &s->pool, &error)) {
      Cluster::Abort("cannot serve the run in " + folder +
                     " (a rank needs the run folder on a shared file system): " + error);
    }
    s->structure = control::MakePolicy(s->asset.description);
    s->workers = std::make_unique<RolloutWorkers>(*s->world, s->pool, s->structure, config.episode, threads);
    served_ = std::move(s);
    return true;
  }
  if (!served_) Cluster::Abort("a batch of episodes from rank 0 before its set-up");
  RolloutWorkers& w = *served_->workers;
  if (!DecodeJobs(message, &served_->vectors, &w.jobs())) Cluster::Abort("a malformed batch of episodes from rank 0");
  size_t begin = 0, end = 0;
  Cluster::Share(w.jobs().size(), Cluster::rank(), Cluster::size(), &begin, &end);
  w.RunRange(begin, end);
  std::vector<std::string> ignored;
  Cluster::Gather(EncodeResults(w.results().data() + begin, end - begin), &ignored);
  return true;
}

}  // namespace cascade::train
