// The train subcommand: Evolution Strategies on a robot's motion policy, in a run folder
// that can be stopped (Ctrl-C) and resumed without changing the result.
#include <fmt/core.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <memory>
#include <optional>

#include "cascade/io/files.h"
#include "cascade/parallel/cluster.h"
#include "cascade/robot/robot_model.h"
#include "cascade/train/rollout_workers.h"
#include "cascade/train/trainer.h"
#include "commands.h"

namespace cascade::app {
namespace {

// Set by SIGINT/SIGTERM; the trainer finishes the current update and checkpoints. A
// lock-free atomic is safe to store from a signal handler.
std::atomic<bool> g_stop{false};
std::atomic<int> g_stop_signal{0};  // Which signal stopped the run (its exit code is 128 + it).
static_assert(std::atomic<bool>::is_always_lock_free);
static_assert(std::atomic<int>::is_always_lock_free);

void OnStopSignal(int signal) {
  g_stop_signal.store(signal);
  g_stop.store(true);
  constexpr char kMessage[] = "\ncascade: stopping after this update (press Ctrl-C again to quit at once)\n";
  // write(2) is async-signal-safe; printf is not.
  [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, kMessage, sizeof(kMessage) - 1);
}

// Installs the stop handlers for the lifetime of the object. SA_RESETHAND makes a second
// signal act as usual (terminate), for a user who does not want to wait for the update.
class StopSignals {
 public:
  StopSignals() {
    struct sigaction action {};
    action.sa_handler = OnStopSignal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

struct TrainArgs {
  std::string robot;
  std::string config;
  bool accept_edited = false;
  std::string out;
  std::string resume;
  int threads = 0;
  int updates = 0;
  uint64_t seed = 0;
  std::vector<std::string> set;
};

std::string Duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  if (s >= 3600) return fmt::format("{}h{:02}m", s / 3600, (s % 3600) / 60);
  if (s >= 60) return fmt::format("{}m{:02}s", s / 60, s % 60);
  return fmt::format("{}s", s);
}

std::string Rate(double per_second) {
  if (!std::isfinite(per_second)) return "?";
  return per_second >= 1e4 ? fmt::format("{:.1f}k", per_second / 1e3) : fmt::format("{:.0f}", per_second);
}

std::string DefaultRunFolder(const std::string& robot) {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char stamp[32];
  std::strftime(stamp, sizeof(stamp), "%Y%m%d-%H%M%S", &local);
  return "runs/" + robot + "-" + stamp;
}

// Progress of one session: a single updating line with a bar on a terminal, one plain line
// per update otherwise (logs, CI).
class ProgressPrinter {
 public:
  ProgressPrinter(const train::Trainer& trainer, bool tty)
      : trainer_(trainer),
        tty_(tty),
        update0_(trainer.updates_done()),
        steps0_(trainer.sim_steps()),
        wall0_(trainer.wall_seconds()) {}

  void operator()(const train::UpdateRow& row) {
    const int total = trainer_.config().updates;
    const double session_wall = row.wall_seconds - wall0_;
    const double session_updates = static_cast<double>(row.update - update0_);
    const double steps_per_second = static_cast<double>(row.sim_steps - steps0_) / session_wall;
    const double remaining = std::max(0.0, static_cast<double>(total) - static_cast<double>(row.update));
    const double eta = remaining * session_wall / session_updates;
    const std::string eval = std::isnan(row.eval_return) ? "-" : fmt::format("{:.1f}", row.eval_return);
    if (tty_) {
      constexpr int kWidth = 20;
      const int filled = std::min(kWidth, static_cast<int>(kWidth * static_cast<double>(row.update) / total));
      fmt::print("\r[{}{}] {}/{}  return {:.1f} (max {:.1f})  eval {}  sigma {:.4g}  {} steps/s  ETA {}\x1b[K",
                 std::string(static_cast<size_t>(filled), '#'), std::string(static_cast<size_t>(kWidth - filled), '.'),
                 row.update, total, row.return_mean, row.return_max, eval, row.sigma, Rate(steps_per_second),
                 Duration(eta));
    } else {
      fmt::print("update {}/{}  return mean {:.2f} max {:.2f}  eval {}  sigma {:.4g}  {} steps/s  ETA {}\n", row.update,
                 total, row.return_mean, row.return_max, eval, row.sigma, Rate(steps_per_second), Duration(eta));
    }
    std::fflush(stdout);
    printed_ = true;
    if (!row.warning.empty()) {
      if (tty_) fmt::print("\n");
      fmt::print(stderr, "cascade train: warning: update {}: {}\n", row.update, row.warning);
    }
  }

  /// Ends the updating line so later output starts on its own line.
  void Finish() {
    if (tty_ && printed_) fmt::print("\n");
  }

 private:
  const train::Trainer& trainer_;
  bool tty_;
  uint64_t update0_;
  long steps0_;
  double wall0_;
  bool printed_ = false;
};

// Builds a new run's config: defaults (the robot's command ranges included) < --config
// file < --robot/--seed/--updates/--threads < --set, validated once at the end so a file
// without `robot` works with --robot. The layers are applied twice: once to learn which
// robot the run is for, then on top of that robot's defaults.
bool BuildConfig(const TrainArgs& a, const CLI::App& cmd, train::TrainConfig* c, robot::RobotAsset* asset,
                 std::string* error) {
  std::string text;
  if (!a.config.empty() && !io::ReadFile(a.config, &text, error)) return false;
  auto layer = [&](train::TrainConfig* out) {
    if (!a.config.empty() && !train::ParseConfig(text, a.config, out, error)) return false;
    if (cmd.count("--robot")) out->robot = a.robot;
    if (cmd.count("--seed")) out->seed = a.seed;
    if (cmd.count("--updates")) out->updates = a.updates;
    if (cmd.count("--threads")) out->threads = a.threads;
    return train::ApplyOverrides(a.set, out, error);
  };
  auto valid = [&](const train::TrainConfig& config) {
    std::string problem;
    train::TrainConfig resolved = config;  // As the run will have it (Trainer::Create resolves it too).
    train::ResolveStart(&resolved);
    if (train::ValidateConfig(resolved, &problem)) return true;
    *error = (a.config.empty() ? "" : a.config + " with the command line: ") + problem;
    return false;
  };
  train::TrainConfig probe;
  if (!layer(&probe) || !valid(probe)) return false;
  // On TrainConfig{} the search is off: here it is on only when the file or --set asked.
  if (probe.gait_search.updates > 0 && (!probe.init_gait.empty() || !probe.init_policy.empty())) {
    *error = (a.config.empty() ? "" : a.config + " with the command line: ") +
             std::string("gait_search.updates and ") + (probe.init_gait.empty() ? "init_policy" : "init_gait") +
             ": a run from a known gait does not search one; set gait_search.updates = 0 or drop the known gait";
    return false;
  }
  if (cmd.count("--robot") && probe.robot != a.robot) {
    *error = "--robot " + a.robot + " and --set robot=" + probe.robot + " disagree: give the robot once";
    return false;
  }
  if (!train::LoadCheckedRobot(probe.robot, probe.robot_set, asset, error)) return false;
  *c = train::RobotTrainDefaults(asset->description);
  c->robot = probe.robot;
  return layer(c) && valid(*c);
}

}  // namespace

void RegisterTrain(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("train", "Learn a walking policy with Evolution Strategies (stop with Ctrl-C, "
                                          "continue with --resume)");
  auto a = std::make_shared<TrainArgs>();
  cmd->add_option("--robot", a->robot, "Robot name or folder with robot.toml (or `robot` in --config)");
  cmd->add_option("--config", a->config, "Training config (TOML); keys as in a run folder's config.toml");
  cmd->add_option("--out", a->out, "Run folder to create (default: runs/<robot>-<YYYYmmdd-HHMMSS>)");
  cmd->add_option("--resume", a->resume, "Continue the run in this folder from its last checkpoint");
  cmd->add_flag("--accept-edited", a->accept_edited,
                "With --resume: continue even though checkpoint.json or progress.csv was edited (their checksums "
                "disagree) or config.toml's settings are not the ones the checkpoint recorded");
  cmd->add_option("--threads", a->threads, "Rollout threads (default: one per hardware thread); results do not "
                                           "depend on it")->check(CLI::Range(0, train::kMaxTrainThreads));
  cmd->add_option("--seed", a->seed, "Run seed: fixes every perturbation and episode (default 1)");
  cmd->add_option("--updates", a->updates, "ES updates of the whole run (default 1500); with --resume, a new total")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--set", a->set,
                  "Override any config key, e.g. --set es.sigma=0.05 --set episode.steps=4000; "
                  "robot_set.KEY=NUMBER changes a robot.toml value for this run, e.g. "
                  "--set robot_set.gait.min_phase=0.3 (repeatable)");
  cmd->callback([a, cmd, exit_code] {
    std::string error;
    std::unique_ptr<train::Trainer> trainer;
    const std::string command = CommandLineText();
    if (!a->resume.empty()) {
      for (const char* option : {"--robot", "--config", "--out", "--seed", "--set"}) {
        if (cmd->count(option)) {
          PrintError(fmt::format("{} cannot be combined with --resume: a resumed run keeps its config.toml "
                                 "(only --threads and --updates may change)", option));
          *exit_code = kError;
          return;
        }
      }
      train::ResumeOptions options;
      if (cmd->count("--threads")) options.threads = a->threads;
      if (cmd->count("--updates")) options.updates = a->updates;
      options.command_line = command;
      options.accept_edited = a->accept_edited;
      trainer = train::Trainer::Resume(a->resume, options, &error);
      if (!trainer) {
        PrintError(error);
        *exit_code = kError;
        return;
      }
      fmt::print("resuming {} at update {}/{}\n", a->resume, trainer->updates_done(), trainer->config().updates);
      if (trainer->dropped_rows() > 0) {
        fmt::print("progress.csv: {} row{} after the last checkpoint dropped; they are recomputed, identically\n",
                   trainer->dropped_rows(), trainer->dropped_rows() == 1 ? "" : "s");
      }
    } else {
      train::TrainConfig config;
      robot::RobotAsset asset;
      if (!BuildConfig(*a, *cmd, &config, &asset, &error)) {
        PrintError(error);
        *exit_code = kError;
        return;
      }
      const std::string folder = a->out.empty() ? DefaultRunFolder(asset.description.name) : a->out;
      // Before the pool's seconds: a setting that will not be used is said first.
      const std::string unused = train::UnusedSearchGuardWarning(config);
      if (!unused.empty()) fmt::print(stderr, "cascade train: warning: {}\n", unused);
      fmt::print("building the pool of {} balanced initial states for {}...\n", config.pool.count,
                 asset.description.name);
      std::fflush(stdout);
      trainer = train::Trainer::Create(folder, config, asset, command, &error);
      if (!trainer) {
        PrintError(error);
        *exit_code = kError;
        return;
      }
    }
    const train::TrainConfig& c = trainer->config();
    fmt::print("training {} ({} parameters) in {}: {} updates, population {}, {} steps per episode, {} thread{}\n",
               trainer->description().name, trainer->parameter_count(), trainer->folder(), c.updates,
               c.es.population, c.episode.steps, trainer->threads(), trainer->threads() == 1 ? "" : "s");
    std::fflush(stdout);

    ProgressPrinter printer(*trainer, ::isatty(STDOUT_FILENO) != 0);
    const uint64_t first = trainer->updates_done();
    bool ok = false;
    {
      g_stop.store(false);
      g_stop_signal.store(0);
      StopSignals signals;
      ok = trainer->RunUpdates(trainer->remaining_updates(), std::ref(printer), &g_stop, &error);
    }
    printer.Finish();
    if (!ok) {
      PrintError(error);
      *exit_code = kError;
      return;
    }
    const std::string best = trainer->Path(train::kBestPolicyFile);
    const std::string plot = trainer->Path(train::kPlotFile);
    std::error_code ec;
    const bool interrupted = g_stop.load() && trainer->remaining_updates() > 0;
    if (interrupted) {
      fmt::print("stopped after update {}/{}; checkpoint written. Continue with: cascade train --resume {}\n",
                 trainer->updates_done(), c.updates, trainer->folder());
    } else if (first == trainer->updates_done()) {
      fmt::print("the run is complete ({} updates); pass --updates N with --resume to extend it\n",
                 trainer->updates_done());
    }
    fmt::print("updates          {} ({} this session)\n", trainer->updates_done(), trainer->updates_done() - first);
    fmt::print("episodes         {}\n", trainer->episodes());
    fmt::print("sim steps        {} (+ {} in evaluation episodes)\n", trainer->sim_steps(), trainer->eval_sim_steps());
    fmt::print("policy queries   {}\n", trainer->policy_queries());
    fmt::print("wall time        {} ({:.1f} s)\n", Duration(trainer->wall_seconds()), trainer->wall_seconds());
    const train::ClusterTraffic& traffic = trainer->cluster_traffic();
    const uint64_t session = trainer->updates_done() - first;
    if (parallel::Cluster::size() > 1 && session > 0) {
      const double n = static_cast<double>(session);
      fmt::print("MPI ranks        {}: per update {:.1f} kB to the ranks, {:.1f} kB of results back, {:.1f} ms waiting "
                 "for the slowest rank ({} batches)\n",
                 parallel::Cluster::size(), traffic.bytes_sent / n / 1e3, traffic.bytes_gathered / n / 1e3,
                 1e3 * traffic.wait_seconds / n, traffic.batches);
    }
    if (std::isfinite(trainer->best_eval_return())) {
      fmt::print("best eval return {:.2f} (after update {})\n", trainer->best_eval_return(),
                 trainer->best_eval_update());
    }
    if (std::filesystem::exists(best, ec)) fmt::print("best policy      {}\n", best);
    if (std::filesystem::exists(plot, ec)) {
      fmt::print("learning curve   {}\n", plot);
    } else {
      fmt::print("learning curve   not drawn (see {})\n", trainer->Path(train::kLogFile));
    }
    // Stopped by a signal before the end: the shell's convention (130 after Ctrl-C, 143
    // after SIGTERM), so a script can tell a stopped run from a finished one.
    *exit_code = interrupted ? 128 + g_stop_signal.load() : kOk;
  });
}

}  // namespace cascade::app
