// The bench subcommand: simulation speed on one core (raw mj_step and a full standing tick)
// and, with --training, how close training rollouts come to it on one and on all threads.
#include <fmt/core.h>
#include <sched.h>
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <system_error>
#include <thread>
#include <vector>

#include "cascade/control/balance.h"
#include "cascade/io/files.h"
#include "cascade/mj/handles.h"
#include "cascade/robot/robot_model.h"
#include "cascade/rollout/rollout.h"
#include "cascade/sim/simulation.h"
#include "cascade/train/trainer.h"
#include "commands.h"

namespace cascade::app {
namespace {

namespace fs = std::filesystem;

struct Spread {
  double median = 0, min = 0, max = 0;
};

Spread Summarize(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v.front(), v.back()};
}

std::string SpreadText(const Spread& s) {
  return fmt::format("{:>8.0f} steps/s (median; {:.0f}..{:.0f})", s.median, s.min, s.max);
}

// A fresh folder under the system's temporary directory, removed with the object.
class ScratchFolder {
 public:
  bool Create(std::string* error) {
    std::string pattern = (fs::temp_directory_path() / "cascade-bench-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      *error = pattern + ": cannot create a temporary folder";
      return false;
    }
    path_ = pattern;
    return true;
  }
  ~ScratchFolder() {
    std::error_code ignored;
    if (!path_.empty()) fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// The CPUs this process may run on (sched_getaffinity), in order; empty when unknown.
std::vector<int> AllowedCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof(set), &set) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  }
  return cpus;
}

// Pins the calling thread, and the threads it starts while pinned, to one CPU (cpu < 0:
// no change); the destructor restores the mask it found. The vCPUs of a VM can differ in
// speed by a third (this machine's do), so a one-thread figure means something only with
// the CPU it ran on.
class CpuPin {
 public:
  explicit CpuPin(int cpu) {
    if (cpu < 0 || sched_getaffinity(0, sizeof(saved_), &saved_) != 0) return;
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    pinned_ = sched_setaffinity(0, sizeof(one), &one) == 0;
  }
  ~CpuPin() {
    if (pinned_) sched_setaffinity(0, sizeof(saved_), &saved_);
  }
  CpuPin(const CpuPin&) = delete;
  CpuPin& operator=(const CpuPin&) = delete;

 private:
  cpu_set_t saved_;
  bool pinned_ = false;
};

struct PhysicsSpeed {
  long steps = 0;
  Spread raw, tick;
  Spread raw_parallel;  // All threads replaying at once: the sum of their rates.
  int threads = 1;
};

// Raw physics: the standing controller's torques recorded once, then replayed with only
// mj_step timed; and the full standing tick (measure, balance, step) for comparison.
PhysicsSpeed MeasurePhysics(const sim::World& world, double seconds, int repetitions, int threads) {
  sim::Simulation sim(world);
  control::StandingController controller(sim.model(), sim.index(), sim.description(),
                                         control::StandSpecOf(sim.description()));
  rollout::Rollout stand(sim, controller);
  const mjModel* m = sim.model();
  PhysicsSpeed out;
  out.steps = std::lround(seconds / m->opt.timestep);
  std::vector<double> ctrl(static_cast<size_t>(out.steps) * m->nu);
  // Records each tick's actuator inputs as the simulation was given them.
  struct Recorder final : rollout::Observer {
    std::vector<double>* ctrl = nullptr;
    void OnTick(rollout::Rollout& r) override {
      const int nu = r.sim().model()->nu;
      std::copy(r.sim().data()->ctrl, r.sim().data()->ctrl + nu, ctrl->begin() + r.ticks() * nu);
    }
  } recorder;
  recorder.ctrl = &ctrl;
  sim.ResetToStand();
  stand.AddObserver(&recorder);
  stand.Start(out.steps);
  stand.Run();
  stand.ClearObservers();
  std::vector<double> raw, tick;
  const auto rate = [&](std::chrono::steady_clock::time_point t0) {
    return static_cast<double>(out.steps) / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  for (int r = 0; r < repetitions; ++r) {
    sim.ResetToStand();
    auto t0 = std::chrono::steady_clock::now();
    for (long i = 0; i < out.steps; ++i) {
      std::copy(ctrl.begin() + i * m->nu, ctrl.begin() + (i + 1) * m->nu, sim.data()->ctrl);
      mj_step(m, sim.data());
    }
    raw.push_back(rate(t0));
    sim.ResetToStand();
    stand.Start(out.steps);
    t0 = std::chrono::steady_clock::now();
    stand.Run();
    tick.push_back(rate(t0));
  }
  out.raw = Summarize(raw);
  out.tick = Summarize(tick);

  // The same replay on every thread at once, each with its own data: how far the physics
  // alone scales on this machine (shared caches and memory bandwidth), the ceiling for training.
  out.threads = threads;
  if (threads > 1) {
    std::vector<double> parallel;
    for (int r = 0; r < repetitions; ++r) {
      std::vector<double> rates(static_cast<size_t>(threads));
      std::vector<std::thread> pool;
      for (int t = 0; t < threads; ++t) {
        pool.emplace_back([&, t] {
          sim::Simulation own(world);
          own.ResetToStand();
          const auto t0 = std::chrono::steady_clock::now();
          for (long i = 0; i < out.steps; ++i) {
            std::copy(ctrl.begin() + i * m->nu, ctrl.begin() + (i + 1) * m->nu, own.data()->ctrl);
            mj_step(m, own.data());
          }
          rates[static_cast<size_t>(t)] = rate(t0);
        });
      }
      for (std::thread& t : pool) t.join();
      double sum = 0;
      for (double x : rates) sum += x;
      parallel.push_back(sum);
    }
    out.raw_parallel = Summarize(parallel);
  }
  return out;
}

// Every `every`-th state a timed training episode stepped from, in a buffer reserved up
// front (nothing is allocated while the episodes run): the training workload's own states,
// for a replay that times mj_step on them with nothing else around it.
class TrainingStates : public train::StateRecorder {
 public:
  TrainingStates(const mjModel* m, long every, size_t capacity)
      : every_(every), capacity_(capacity), size_(Size(m)), buffer_(capacity * size_) {}

  void Record(const mjModel* m, const mjData* d) override {
    if (seen_++ % every_ != 0 || count_ == capacity_) return;
    double* out = buffer_.data() + count_ * size_;
    out = Copy(&d->time, 1, out);
    out = Copy(d->qpos, m->nq, out);
    out = Copy(d->qvel, m->nv, out);
    out = Copy(d->act, m->na, out);
    out = Copy(d->ctrl, m->nu, out);
    out = Copy(d->qacc_warmstart, m->nv, out);
    out = Copy(d->qfrc_applied, m->nv, out);
    out = Copy(d->xfrc_applied, 6 * m->nbody, out);
    // The episode's randomized masses (sim::Simulation::Randomize): the warm start of the
    // constraint solver fits them, and on the nominal model it needs more iterations.
    out = Copy(m->body_mass, m->nbody, out);
    out = Copy(m->body_inertia, 3 * m->nbody, out);
    Copy(m->body_ipos, 3 * m->nbody, out);
    ++count_;
  }
  void Restore(size_t i, mjModel* m, mjData* d) const {
    const double* in = buffer_.data() + i * size_;
    in = Paste(in, 1, &d->time);
    in = Paste(in, m->nq, d->qpos);
    in = Paste(in, m->nv, d->qvel);
    in = Paste(in, m->na, d->act);
    in = Paste(in, m->nu, d->ctrl);
    in = Paste(in, m->nv, d->qacc_warmstart);
    in = Paste(in, m->nv, d->qfrc_applied);
    in = Paste(in, 6 * m->nbody, d->xfrc_applied);
    in = Paste(in, m->nbody, m->body_mass);
    in = Paste(in, 3 * m->nbody, m->body_inertia);
    Paste(in, 3 * m->nbody, m->body_ipos);
  }
  size_t count() const { return count_; }

 private:
  static size_t Size(const mjModel* m) {
    return static_cast<size_t>(1 + m->nq + 4 * m->nv + m->na + m->nu + 13 * m->nbody);
  }
  static double* Copy(const double* from, int n, double* to) { return std::copy(from, from + n, to); }
  static const double* Paste(const double* from, int n, double* to) {
    std::copy(from, from + n, to);
    return from + n;
  }
  long every_;
  size_t capacity_, size_;
  std::vector<double> buffer_;
  long seen_ = 0;
  size_t count_ = 0;
};

// mj_step alone on the recorded training states: each state restored, then stepped once;
// on `threads` threads at once (each its own data over the whole set), the sum of their rates.
double ReplayTrainingStates(const sim::World& world, const TrainingStates& states, int threads) {
  std::vector<double> rates(static_cast<size_t>(threads));
  const auto replay = [&](int t) {
    const mj::ModelPtr own(mj_copyModel(nullptr, world.model()));  // Its masses are the states'.
    mjModel* m = own.get();
    const mj::DataPtr data = mj::MakeData(m);
    mjData* d = data.get();
    const auto t0 = std::chrono::steady_clock::now();
    for (size_t i = 0; i < states.count(); ++i) {
      states.Restore(i, m, d);
      mj_step(m, d);
    }
    rates[static_cast<size_t>(t)] =
        static_cast<double>(states.count()) / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  if (threads == 1) {
    replay(0);
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(replay, t);
    for (std::thread& t : pool) t.join();
  }
  double sum = 0;
  for (double r : rates) sum += r;
  return sum;
}

// `updates` updates of the run prepared in `prepared` (at update 0), on `threads` threads,
// in a copy of it so every measurement starts from the same state. Steps count training
// and evaluation episodes; the time is the updates' own wall time (progress.csv's).
struct TrainingSpeed {
  double steps_per_s = 0;     // Training + evaluation steps over the updates' wall time.
  double physics_per_s = 0;   // The same steps over the time spent inside mj_step, per thread.
  double in_physics = 0;      // Share of the episodes' thread time spent inside mj_step.
  double thread_busy = 0;     // Share of threads x wall time spent inside episodes.
};

bool MeasureTraining(const fs::path& prepared, const fs::path& work, int threads, int updates,
                     TrainingStates* recorder, TrainingSpeed* out, std::string* error) {
  std::error_code ec;
  fs::remove_all(work, ec);
  fs::copy(prepared, work, fs::copy_options::recursive, ec);
  if (ec) {
    *error = work.string() + ": cannot copy the prepared run: " + ec.message();
    return false;
  }
  train::ResumeOptions options;
  options.threads = threads;
  options.command_line = "cascade bench --training";
  std::unique_ptr<train::Trainer> trainer = train::Trainer::Resume(work.string(), options, error);
  if (!trainer) return false;
  trainer->SetTiming(true, recorder);
  const long steps0 = trainer->sim_steps() + trainer->eval_sim_steps();
  const double wall0 = trainer->wall_seconds();
  if (!trainer->RunUpdates(updates, nullptr, nullptr, error)) return false;
  const double wall = trainer->wall_seconds() - wall0;
  const double steps = static_cast<double>(trainer->sim_steps() + trainer->eval_sim_steps() - steps0);
  const train::RolloutTiming& t = trainer->timing();
  out->steps_per_s = steps / wall;
  out->physics_per_s = steps / t.physics_seconds;
  out->in_physics = t.physics_seconds / t.episode_seconds;
  out->thread_busy = t.episode_seconds / (threads * wall);
  return true;
}

struct BenchArgs {
  std::string robot;
  double seconds = 2.0;
  int repetitions = 5;
  bool training = false;
  std::string config;
  int updates = 4;
  int threads = 0;
};

}  // namespace

void RegisterBench(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("bench", "Measure simulation speed: raw mj_step and a full standing tick on one core; "
                                          "with --training, training rollouts on 1 and on all threads against it");
  auto a = std::make_shared<BenchArgs>();
  cmd->add_option("--robot", a->robot, "Robot name or folder with robot.toml")->required();
  cmd->add_option("--seconds", a->seconds, "Simulated seconds per raw repetition")
      ->capture_default_str()
      ->check(FiniteIn(1e-3, 600.0));
  cmd->add_option("--repetitions", a->repetitions, "Repetitions (the median and the range are reported)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_flag("--training", a->training,
                "Also time training: --updates updates of a new run (evaluation episodes included and counted) "
                "with 1 thread and with --threads, interleaved, each repetition from the same start");
  cmd->add_option("--config", a->config, "With --training: the run's config (default: the robot's training defaults)");
  cmd->add_option("--updates", a->updates, "With --training: updates per measurement")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  cmd->add_option("--threads", a->threads, "With --training: threads of the parallel measurement (default: one per "
                                           "hardware thread)")
      ->check(CLI::Range(0, 256));
  cmd->callback([a, exit_code] {
    std::string error;
    // The config is read once before the robot, for its robot_set (the robot as the run would
    // train it), and again on top of that robot's defaults, as `cascade train` does.
    const bool with_config = a->training && !a->config.empty();
    std::string text;
    train::TrainConfig probe;
    if (with_config &&
        (!io::ReadFile(a->config, &text, &error) || !train::ParseConfig(text, a->config, &probe, &error))) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    robot::RobotAsset asset;
    std::unique_ptr<sim::World> world;
    if (!train::LoadCheckedRobot(a->robot, probe.robot_set, &asset, &error) ||
        !(world = sim::World::Create(asset, {}, &error))) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    // The training run is checked before anything is measured.
    train::TrainConfig config = train::RobotTrainDefaults(asset.description);
    // The bench times the whole network's updates; a --config may still ask for a search.
    config.gait_search.updates = 0;
    if (with_config && !train::ParseConfig(text, a->config, &config, &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    config.robot = a->robot;
    config.updates = a->updates;
    config.threads = 1;
    const int threads = a->threads > 0 ? a->threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    ScratchFolder scratch;
    if (a->training && !train::ValidateConfig(config, &error)) {
      PrintError((a->config.empty() ? "" : a->config + ": ") + error);
      *exit_code = kError;
      return;
    }
    if (a->training && !scratch.Create(&error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    const double timestep = world->model()->opt.timestep;
    const PhysicsSpeed physics = MeasurePhysics(*world, a->seconds, a->repetitions, threads);
    fmt::print("{}: {} steps of {} ms, {} repetitions, one core\n", asset.description.name, physics.steps,
               timestep * 1e3, a->repetitions);
    fmt::print("  mj_step, standing robot          {}  ({:.1f} us/step, {:.1f}x real time)\n", SpreadText(physics.raw),
               1e6 / physics.raw.median, physics.raw.median * timestep);
    fmt::print("  full tick (measure+balance+step) {}  ({:.1f} us/step)\n", SpreadText(physics.tick),
               1e6 / physics.tick.median);
    if (physics.threads > 1) {
      fmt::print("  {:<33}{}  ({:.2f}x one core: the physics' own scaling here)\n",
                 fmt::format("mj_step, standing, {} threads", physics.threads), SpreadText(physics.raw_parallel),
                 physics.raw_parallel.median / physics.raw.median);
    }
    if (!a->training) return;

    const fs::path prepared = scratch.path() / "prepared";
    fmt::print("preparing a run of {} (pool of {} states) in {}...\n", asset.description.name, config.pool.count,
               scratch.path().string());
    std::fflush(stdout);
    if (!train::Trainer::Create(prepared.string(), config, asset, "cascade bench --training", &error)) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    std::vector<double> one, many, physics_rate, physics_rate_n, in_physics, busy1, busyn;
    // The first 1-thread measurement records up to 20000 of the states its episodes step
    // from, evenly spaced over the most steps the updates can take.
    const long most_steps = static_cast<long>(a->updates) *
                            (static_cast<long>(config.es.population) * config.episodes_per_candidate +
                             config.eval_episodes) *
                            config.episode.steps;
    constexpr long kRecordedStates = 20000;
    TrainingStates states(world->model(), std::max(1L, (most_steps + kRecordedStates - 1) / kRecordedStates),
                          static_cast<size_t>(kRecordedStates));
    // Each repetition measures 1 thread pinned to each CPU in turn, with the replay of the
    // training states right after it on the same CPU, then all threads unpinned. The ratios
    // are taken within a repetition (the machine drifts between speed modes) and their
    // medians reported; N threads are compared with the sum of the CPUs' one-thread rates.
    std::vector<int> cpus = AllowedCpus();
    if (cpus.size() > static_cast<size_t>(threads)) cpus.resize(static_cast<size_t>(threads));
    if (cpus.size() < 2) cpus = {-1};  // One CPU, or unknown: nothing to tell apart.
    std::vector<std::vector<double>> one_on(cpus.size()), replay_on(cpus.size());
    std::vector<double> replay1, replayn, ratio_raw, ratio_threads;
    for (int r = 0; r < a->repetitions; ++r) {
      std::string line = fmt::format("  repetition {}/{}: 1 thread", r + 1, a->repetitions);
      double sum_one = 0;
      TrainingSpeed s1, sn;
      for (size_t k = 0; k < cpus.size(); ++k) {
        const CpuPin pin(cpus[k]);
        TrainingSpeed sk;
        if (!MeasureTraining(prepared, scratch.path() / "work", 1, a->updates, r == 0 && k == 0 ? &states : nullptr,
                             &sk, &error)) {
          PrintError(error);
          *exit_code = kError;
          return;
        }
        const double raw = ReplayTrainingStates(*world, states, 1);
        one_on[k].push_back(sk.steps_per_s);
        replay_on[k].push_back(raw);
        replay1.push_back(raw);
        ratio_raw.push_back(sk.steps_per_s / raw);
        sum_one += sk.steps_per_s;
        // The CPUs' mean of each share and rate, like the one-thread rate.
        const double w = 1.0 / static_cast<double>(cpus.size());
        s1.physics_per_s += w * sk.physics_per_s;
        s1.in_physics += w * sk.in_physics;
        s1.thread_busy += w * sk.thread_busy;
        line += fmt::format("{} {:.0f} steps/s ({:.1f} % of raw on its states)",
                            cpus[k] < 0 ? "" : fmt::format(" on cpu {}", cpus[k]), sk.steps_per_s,
                            100 * ratio_raw.back());
        if (k + 1 < cpus.size()) line += ",";
      }
      if (threads > 1) replayn.push_back(ReplayTrainingStates(*world, states, threads));
      if (!MeasureTraining(prepared, scratch.path() / "work", threads, a->updates, nullptr, &sn, &error)) {
        PrintError(error);
        *exit_code = kError;
        return;
      }
      // Unpinned, the single thread's CPU is the scheduler's choice: the sum over CPUs
      // is divided by their count to compare with it.
      const double one_thread = sum_one / static_cast<double>(cpus.size());
      one.push_back(one_thread);
      many.push_back(sn.steps_per_s);
      ratio_threads.push_back(sn.steps_per_s * static_cast<double>(cpus.size()) / (threads * sum_one));
      physics_rate.push_back(s1.physics_per_s);
      physics_rate_n.push_back(sn.physics_per_s * threads);
      in_physics.push_back(s1.in_physics);
      busy1.push_back(s1.thread_busy);
      busyn.push_back(sn.thread_busy);
      fmt::print("{}; {} threads {:.0f} ({:.2f}x one thread)\n", line, threads, sn.steps_per_s,
                 ratio_threads.back() * threads);
      std::fflush(stdout);
    }
    const Spread raw_training = Summarize(replay1);
    const Spread t1 = Summarize(one), tn = Summarize(many), phys = Summarize(physics_rate);
    fmt::print("training, {} updates from update 0 (evaluation included), {} repetitions:\n", a->updates,
               a->repetitions);
    fmt::print("  1 thread                         {}{}\n", SpreadText(t1),
               cpus.size() > 1 ? " (mean of the CPUs')" : "");
    for (size_t k = 0; k < cpus.size() && cpus.size() > 1; ++k) {
      fmt::print("  {:<33}{}  (raw mj_step on its training states {:.0f})\n", fmt::format("1 thread on cpu {}", cpus[k]),
                 SpreadText(Summarize(one_on[k])), Summarize(replay_on[k]).median);
    }
    fmt::print("  {:<33}{}\n", fmt::format("{} threads", threads), SpreadText(tn));
    fmt::print("  mj_step inside those episodes    {}  (1 thread: the physics of the training states)\n",
               SpreadText(phys));
    if (threads > 1) {
      const Spread physn = Summarize(physics_rate_n);
      fmt::print("  {:<33}{}  ({:.2f}x one thread's: {:.1f} % per thread)\n",
                 fmt::format("mj_step inside, {} threads", threads), SpreadText(physn), physn.median / phys.median,
                 100 * physn.median / (threads * phys.median));
    }
    fmt::print("  raw mj_step, training states     {}  ({} states of those episodes, each restored and stepped "
               "alone)\n",
               SpreadText(raw_training), states.count());
    if (threads > 1) {
      const Spread raw_training_n = Summarize(replayn);
      fmt::print("  {:<33}{}  ({:.2f}x one core)\n", fmt::format("raw mj_step, training, {} threads", threads),
                 SpreadText(raw_training_n), raw_training_n.median / raw_training.median);
    }
    const Spread r_raw = Summarize(ratio_raw), r_threads = Summarize(ratio_threads);
    fmt::print("  1 thread / raw mj_step           {:.1f} % of the training states' (per CPU and repetition {:.1f}..{:.1f}), "
               "{:.1f} % of the standing robot's ({:.1f} % of mj_step timed inside the episodes)\n",
               100 * r_raw.median, 100 * r_raw.min, 100 * r_raw.max, 100 * t1.median / physics.raw.median,
               100 * t1.median / phys.median);
    fmt::print("  {:<33}{:.1f} %  ({:.2f}x one thread; per repetition {:.2f}..{:.2f})\n",
               fmt::format("{} threads / ({} x 1 thread)", threads, threads), 100 * r_threads.median,
               r_threads.median * threads, r_threads.min * threads, r_threads.max * threads);
    fmt::print("  where 1 thread's time goes       {:.1f} % inside mj_step, {:.1f} % elsewhere in episodes, {:.1f} % "
               "outside episodes\n",
               100 * Summarize(in_physics).median * Summarize(busy1).median,
               100 * (1 - Summarize(in_physics).median) * Summarize(busy1).median, 100 * (1 - Summarize(busy1).median));
    fmt::print("  {:<33}{:.1f} % of {} x wall time inside episodes\n", fmt::format("{} threads busy", threads),
               100 * Summarize(busyn).median, threads);
  });
}

}  // namespace cascade::app
