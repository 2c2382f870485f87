#include "cascade/train/trainer.h"

#include <fmt/core.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "cascade/io/files.h"
#include "cascade/io/plot.h"
#include "cascade/parallel/worker_pool.h"
#include "cascade/train/rollout_workers.h"

namespace cascade::train {

namespace {

namespace fs = std::filesystem;

// What gait search try `k` (0 first) scores its candidates in, for the log and the curve.
std::string TryScoreName(const GaitSearchConfig& g, int k) {
  return ScoresStepsWithinTermination(g, k) ? "steps within (27)" : "steps survived + steps within (27)";
}

// splitmix64's finalizer: a bijective mix, so neighbouring counters give unrelated seeds.
uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Salts that keep the training and evaluation episode streams apart from each other and
// from the ES noise streams (which mix the bare seed).
constexpr uint64_t kTrainingSalt = 0x747261696e696e67ULL;    // "training"
constexpr uint64_t kEvaluationSalt = 0x6576616c75617465ULL;  // "evaluate"
constexpr uint64_t kGaitSearchSalt = 0x6761697473656172ULL;  // "gaitsear": the gait search's ES noise

// Shortest text that reads back as the same double ("0.1", "nan").
std::string Num(double x) { return fmt::format("{}", x); }

std::string JoinColumns() {
  std::string header;
  for (const std::string& c : ProgressColumns()) header += (header.empty() ? "" : ",") + c;
  return header;
}

nlohmann::json FiniteOrNull(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
double NullAsMinusInfinity(const nlohmann::json& j) { return j.is_null() ? -INFINITY : j.get<double>(); }

// nlohmann writes doubles with round-trip precision, so the state comes back bit for bit.
nlohmann::json EsStateJson(const es::EsState& s) {
  return {{"theta", s.theta},
          {"adam_m", s.adam_m},
          {"adam_v", s.adam_v},
          {"sgd_velocity", s.sgd_velocity},
          {"sigma", s.sigma},
          {"learning_rate", s.learning_rate},
          {"update", s.update},
          {"best_theta", s.best_theta},
          {"best_fitness", FiniteOrNull(s.best_fitness)}};
}

// The config as it fixes the run's numbers: all but `updates`, `threads` and
// `checkpoint_every`, which a resume may change.
std::string ResultDefiningConfig(TrainConfig c) {
  c.updates = 0;
  c.threads = 0;
  c.checkpoint_every = 1;
  return WriteConfig(c);
}

// The first line where two WriteConfig texts of this version differ, a "key = value" line
// with its section's name in front; empty strings when they are equal.
std::pair<std::string, std::string> FirstDifference(const std::string& a, const std::string& b) {
  std::istringstream ia(a), ib(b);
  std::string la, lb, section;
  const auto named = [&](const std::string& line) {
    if (line.empty()) return std::string("(nothing)");
    return section.empty() || line.find(" = ") == std::string::npos ? line : section + "." + line;
  };
  while (true) {
    const bool more_a = static_cast<bool>(std::getline(ia, la));
    const bool more_b = static_cast<bool>(std::getline(ib, lb));
    if (!more_a && !more_b) return {};
    if (!more_a) la.clear();
    if (!more_b) lb.clear();
    if (la != lb) return {named(la), named(lb)};
    if (la.size() > 2 && la.front() == '[' && la.back() == ']') section = la.substr(1, la.size() - 2);
  }
}

// A gait an evaluation scored, for the checkpoint.
template <typename Gait>
nlohmann::json GaitJson(const Gait& g) {
  return {{"update", g.update}, {"eval_return", FiniteOrNull(g.eval_return)}, {"walked", g.walked},
          {"theta", g.theta}};
}
template <typename Gait>
Gait GaitFromJson(const nlohmann::json& j) {
  Gait g;
  g.update = j.at("update").get<uint64_t>();
  g.eval_return = NullAsMinusInfinity(j.at("eval_return"));
  // Checkpoints from before standing steps were told apart counted the episodes run to
  // their end ("survived"), standing or not: not this count, so it is not recorded.
  g.walked = j.value("walked", -1);
  g.theta = j.at("theta").get<std::vector<double>>();
  return g;
}

// The inverse of EsStateJson; throws nlohmann's exceptions on a missing or mistyped key.
es::EsState EsStateFromJson(const nlohmann::json& e) {
  es::EsState s;
  s.theta = e.at("theta").get<std::vector<double>>();
  s.adam_m = e.at("adam_m").get<std::vector<double>>();
  s.adam_v = e.at("adam_v").get<std::vector<double>>();
  s.sgd_velocity = e.at("sgd_velocity").get<std::vector<double>>();
  s.sigma = e.at("sigma").get<double>();
  s.learning_rate = e.at("learning_rate").get<double>();
  s.update = e.at("update").get<uint64_t>();
  s.best_theta = e.at("best_theta").get<std::vector<double>>();
  s.best_fitness = NullAsMinusInfinity(e.at("best_fitness"));
  return s;
}

// A run killed while Create was writing its first files: no checkpoint, no progress row,
// and nothing but the files a start writes. Nothing of value is in it; a new start into
// the same --out reuses it.
bool IsUnfinishedStart(const std::string& folder) {
  std::error_code ec;
  if (fs::exists(folder + "/" + kCheckpointFile, ec)) return false;
  const std::set<std::string> start_files = {kConfigFile, kRobotFile,    kRobotModelFile, kProgressFile,
                                             kPoolFile,   kInitGaitFile, kInitPolicyFile, kLogFile,
                                             kLockFile};
  bool any = false;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    const bool temporary = name.find(".tmp.") != std::string::npos;
    if (!e.is_regular_file(ec) || (!temporary && start_files.count(name) == 0)) return false;
    any = any || name != kLockFile;
  }
  std::string progress, ignored;
  if (fs::exists(folder + "/" + kProgressFile, ec) &&
      (!io::ReadFile(folder + "/" + kProgressFile, &progress, &ignored) ||
       std::count(progress.begin(), progress.end(), '\n') > 1)) {
    return false;
  }
  return any && !ec;
}

bool IsEmptyOrMissingFolder(const std::string& folder, bool* exists, std::string* error) {
  std::error_code ec;
  *exists = fs::exists(folder, ec);
  if (!*exists) return true;
  if (!fs::is_directory(folder, ec)) {
    *error = folder + ": exists and is not a folder";
    return false;
  }
  if (IsUnfinishedStart(folder)) return true;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
    if (e.path().filename() == kLockFile) continue;  // Left by an earlier holder; harmless.
    *error = folder + ": folder exists and is not empty (continue it with `cascade train --resume " + folder +
             "` or choose another --out)";
    return false;
  }
  return true;
}

// FNV-1a, 64 bit: a checksum to notice edits and mismatched files, not a defence against
// someone forging them.
constexpr uint64_t kFnvOffset = 14695981039346656037ULL;
uint64_t Fnv1a(const std::string& text, uint64_t hash = kFnvOffset) {
  for (const unsigned char c : text) {
    hash ^= c;
    hash *= 1099511628211ULL;
  }
  return hash;
}
std::string Hex(uint64_t x) { return fmt::format("{:016x}", x); }

// The run folder's lock, held for the Trainer's life: a second `cascade train` on the same
// folder (a fresh run or a --resume) is refused instead of interleaving its rows.
bool LockRunFolder(const std::string& folder, io::FileLock* lock, std::string* error) {
  long holder = 0;
  std::string problem;
  if (lock->Acquire(folder + "/" + kLockFile, &holder, &problem)) return true;
  *error = !problem.empty() ? problem
                            : folder + ": in use by another cascade train" +
                                  (holder > 0 ? " (pid " + std::to_string(holder) + ")" : std::string()) +
                                  "; wait for it to finish or stop it (Ctrl-C) first";
  return false;
}


}  // namespace

std::vector<std::string> ProgressColumns() {
  std::vector<std::string> c = {"update",      "episodes",   "sim_steps", "policy_queries",
                                "wall_seconds", "return_mean", "return_max", "return_min"};
  for (int i = 0; i < kRewardTerms; ++i) c.emplace_back(RewardTermName(i));
  for (const char* s : {"mean_velocity_error", "sigma", "learning_rate", "eval_return", "stage"}) c.emplace_back(s);
  return c;
}

std::string FormatProgressRow(const UpdateRow& r) {
  std::string line = fmt::format("{},{},{},{},{},{},{},{}", r.update, r.episodes, r.sim_steps, r.policy_queries,
                                 Num(r.wall_seconds), Num(r.return_mean), Num(r.return_max), Num(r.return_min));
  for (double t : r.terms) line += "," + Num(t);
  line += fmt::format(",{},{},{},{},{}", Num(r.mean_velocity_error), Num(r.sigma), Num(r.learning_rate),
                      Num(r.eval_return), r.gait_search ? "gait" : "es");
  return line;
}

int CandidatePair(const es::EsOptions& options, int member) { return options.antithetic ? member / 2 : member; }

uint64_t EpisodeSeed(uint64_t run_seed, uint64_t update, int pair, int episode) {
  uint64_t s = SplitMix64(run_seed ^ kTrainingSalt);
  s = SplitMix64(s ^ update);
  s = SplitMix64(s ^ static_cast<uint64_t>(pair));
  return SplitMix64(s ^ static_cast<uint64_t>(episode));
}

uint64_t EvaluationSeed(uint64_t run_seed, int k) {
  return SplitMix64(SplitMix64(run_seed ^ kEvaluationSalt) ^ static_cast<uint64_t>(k));
}

Trainer::~Trainer() = default;

int Trainer::remaining_updates() const {
  const long long left = static_cast<long long>(config_.updates) - static_cast<long long>(updates_done());
  return left > 0 ? static_cast<int>(left) : 0;
}

namespace {

// "feet_distance 11, yaw_rate 2": the early endings by cause.
std::string CauseList(const std::array<int, kTerminationKinds>& endings) {
  std::string causes;
  for (int k = 1; k < kTerminationKinds; ++k) {
    const int n = endings[static_cast<size_t>(k)];
    if (n == 0) continue;
    if (!causes.empty()) causes += ", ";
    causes += fmt::format("{} {}", TerminationName(static_cast<Termination>(k)), n);
  }
  return causes;
}

}  // namespace

std::string DescribeEndings(const std::array<int, kTerminationKinds>& endings) {
  int total = 0;
  for (int n : endings) total += n;
  const int early = total - endings[static_cast<size_t>(Termination::kNone)];
  if (early == 0) return fmt::format("{} of {} ran to the end", total, total);
  return fmt::format("{} of {} ended early ({})", early, total, CauseList(endings));
}

// ", 3 of them standing": the evaluation episodes that ran to their end but not walking.
std::string DescribeStanding(const UpdateRow& row) {
  const int standing = row.eval_endings[static_cast<size_t>(Termination::kNone)] - row.eval_walked;
  return standing > 0 ? fmt::format(", {} of them standing", standing) : "";
}

std::string DescribeStepEnds(const UpdateRow& row) {
  long total = 0;
  for (long n : row.step_ends) total += n;
  if (total == 0) return "steps: none completed";
  auto percent = [&](control::StepEnd e) {
    return 100.0 * static_cast<double>(row.step_ends[static_cast<size_t>(e)]) / static_cast<double>(total);
  };
  return fmt::format(
      "steps: mean {:.3f} s, {:.0f}% ended by the ground reaction, {:.0f}% by the min_phase guard, {:.0f}% by "
      "max_phase",
      row.step_seconds / static_cast<double>(total), percent(control::StepEnd::kGround),
      percent(control::StepEnd::kMinPhase), percent(control::StepEnd::kMaxPhase));
}

bool AcceptsGait(const GaitScore& gait, int needed, double floor) {
  return needed == 0 || (gait.walked >= needed && gait.eval_return > floor);
}

bool GaitRanksAbove(const GaitScore& a, const GaitScore& b, int needed, double floor) {
  const bool a_accepted = AcceptsGait(a, needed, floor);
  if (a_accepted != AcceptsGait(b, needed, floor)) return a_accepted;
  if (a.walked != b.walked) return a.walked > b.walked;
  return a.eval_return > b.eval_return;
}

std::string DiagnoseUpdate(const UpdateRow& row, int episodes, const robot::RobotDescription& d) {
  long total = 0;
  for (long n : row.step_ends) total += n;
  if (episodes > 0 && row.ended_within_two_steps == episodes) {
    // The hint follows the most common cause.
    int top = 1;
    for (int k = 2; k < kTerminationKinds; ++k) {
      if (row.endings[static_cast<size_t>(k)] > row.endings[static_cast<size_t>(top)]) top = k;
    }
    const Termination cause = static_cast<Termination>(top);
    const char* hint =
        cause == Termination::kFeetDistance
            ? "the feet leave termination's feet_min..feet_max band: check the [policy] swing hip roll range "
              "(mid-range must keep the feet apart) and the [termination] feet bounds"
        : cause == Termination::kHeight || cause == Termination::kPitch || cause == Termination::kRoll
            ? "the robot cannot hold the stance the policy plans: check the [policy] ranges (mid-range must be a "
              "pose it can stand in) and the [actuators] PD gains (the stance knee must carry the weight)"
            : "the robot turns or tips faster than the [termination] rate bounds allow: check the [policy] hip "
              "yaw ranges and the [actuators] damping";
    return fmt::format("every training episode ended within its first two steps ({}): {}. Learning starts from "
                       "nothing here and may be slow or fail if this lasts",
                       CauseList(row.endings), hint);
  }
  if (total == 0) return "";
  const double max_phase =
      static_cast<double>(row.step_ends[static_cast<size_t>(control::StepEnd::kMaxPhase)]) / static_cast<double>(total);
  if (max_phase >= 0.9) {
    return fmt::format("{:.0f}% of steps were ended by the max_phase guard: the swing foot never carried "
                       "gait.grf_threshold = {} N when it landed. Set it well below the robot's weight on one foot",
                       100 * max_phase, d.gait.grf_threshold);
  }
  const double dragged = static_cast<double>(row.dragged_steps) / static_cast<double>(total);
  if (dragged >= 0.9) {
    return fmt::format("in {:.0f}% of steps the swing foot never unloaded below gait.grf_threshold = {} N: it "
                       "drags. Check that the [policy] swing ranges can lift the foot, and that the threshold is "
                       "above what a swinging foot still carries",
                       100 * dragged, d.gait.grf_threshold);
  }
  return "";
}

namespace {

// gait_search.min_phase against the robot (at Create, before anything is written, and at
// Open, for a resume): a guard at or past gait.max_phase leaves no step to the ground.
bool CheckSearchGuard(const TrainConfig& c, const robot::RobotDescription& d, std::string* error) {
  const double guard = c.gait_search.min_phase;
  if (guard > 0 && !(guard < d.gait.max_phase)) {
    *error = fmt::format(
        "gait_search.min_phase = {} must be below the robot's gait.max_phase ({}): no step could "
        "end on the ground reaction",
        guard, d.gait.max_phase);
    return false;
  }
  const RewardSpec reward = EpisodeSpecsOf(d).reward;
  if (guard > 0 && (reward.short_step > 0 || reward.long_step > 0) && !(guard < reward.short_step_phase)) {
    // (13)'s step terms read the step against short_step_phase: under a later guard every
    // step of the search is long, so short_step would never charge and long_step always pay.
    *error = fmt::format(
        "gait_search.min_phase = {} must be below the robot's reward.short_step_phase ({}) when reward.short_step "
        "or reward.long_step is on: no step of the search could be short",
        guard, reward.short_step_phase);
    return false;
  }
  return true;
}

}  // namespace

std::unique_ptr<Trainer> Trainer::Create(const std::string& folder, const TrainConfig& config,
                                         const robot::RobotAsset& robot, const std::string& command_line,
                                         std::string* error) {
  TrainConfig c = config;
  if (c.episode.steps == 0) c.episode.steps = DefaultEpisodeSteps(robot.description);
  const bool search_dropped = ResolveStart(&c);
  if (!ValidateConfig(c, error)) return nullptr;
  EpisodeSpecs specs;  // The robot's reward, termination and regulator sections, checked before anything runs.
  if (!ReadEpisodeSpecs(robot.description, &specs, error) || !CheckSearchGuard(c, robot.description, error)) {
    return nullptr;
  }
  bool existed = false;
  if (!IsEmptyOrMissingFolder(folder, &existed, error)) return nullptr;
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) {
    *error = folder + ": cannot create the run folder: " + ec.message();
    return nullptr;
  }
  // Locked before anything is written, and checked again under the lock: of two runs
  // started into one --out at once, one gets the lock and the other stops here.
  io::FileLock lock;
  if (!LockRunFolder(folder, &lock, error)) return nullptr;
  bool ignored_exists = false;
  if (!IsEmptyOrMissingFolder(folder, &ignored_exists, error)) return nullptr;
  const bool reused = existed && IsUnfinishedStart(folder);
  if (reused) {
    for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
      if (e.path().filename() != kLockFile) fs::remove(e.path(), ec);
    }
  }
  // A failed start leaves nothing behind, so the same --out can be used again.
  auto fail = [&]() -> std::unique_ptr<Trainer> {
    std::error_code ignored;
    if (existed) {
      for (const fs::directory_entry& e : fs::directory_iterator(folder, ignored)) fs::remove_all(e.path(), ignored);
    } else {
      fs::remove_all(folder, ignored);
    }
    return nullptr;
  };

  // The run keeps its own copy of the robot: a later edit of models/ cannot change a
  // resumed run, and the folder alone reproduces it.
  robot::RobotDescription copy = robot.description;
  copy.model_file = kRobotModelFile;
  const std::string robot_toml = folder + "/" + kRobotFile;
  if (!io::WriteFileAtomically(folder + "/" + kConfigFile, WriteConfig(c), error) ||
      !io::WriteFileAtomically(folder + "/" + kRobotModelFile, robot.model_source, error) ||
      !io::WriteFileAtomically(robot_toml, robot::WriteDescription(copy), error) ||
      !io::WriteFileAtomically(folder + "/" + kProgressFile, JoinColumns() + "\n", error)) {
    return fail();
  }
  // The files the model names (meshes, textures), at the same places beside the copy. One
  // that would land outside the folder ("../x.stl") stays where it is, named from there.
  const fs::path model_folder = fs::path(robot.model_path).parent_path();
  for (const std::string& asset : robot::ModelAssetFiles(robot.model_xml)) {
    if (asset.rfind("..", 0) == 0) continue;
    std::string bytes;
    const fs::path target = fs::path(folder) / asset;
    std::error_code mkdir_error;
    fs::create_directories(target.parent_path(), mkdir_error);
    if (!io::ReadFile((model_folder / asset).string(), &bytes, error) ||
        !io::WriteFileAtomically(target.string(), bytes, error)) {
      return fail();
    }
  }
  // A starting policy is checked against the robot and kept in the folder, so a resume
  // reads the folder's copy, whatever happens to the original.
  const auto keep_policy = [&](const char* key, const std::string& source, const char* kept) {
    policy::Policy checked;
    std::string text;
    if (source.empty()) return true;
    if (control::LoadPolicyForRobot(source, robot.description, &checked, error) &&
        io::ReadFile(source, &text, error) && io::WriteFileAtomically(folder + "/" + kept, text, error)) {
      return true;
    }
    *error = std::string(key) + ": " + *error;
    return false;
  };
  if (!keep_policy("init_gait", c.init_gait, kInitGaitFile) ||
      !keep_policy("init_policy", c.init_policy, kInitPolicyFile)) {
    return fail();
  }
  std::unique_ptr<Trainer> t = FinishStart(folder, c, std::move(lock), command_line,
                                           reused ? "started again (an earlier start here was cut short): "
                                                  : "started: ",
                                           search_dropped ? fmt::format("{} starts from a known gait: no gait search "
                                                                        "(gait_search.updates 0)",
                                                                        c.init_gait.empty() ? "init_policy" : "init_gait")
                                                          : "",
                                           error);
  return t ? std::move(t) : fail();
}

std::unique_ptr<Trainer> Trainer::FinishStart(const std::string& folder, const TrainConfig& c, io::FileLock lock,
                                              const std::string& command_line, const std::string& log_prefix,
                                              const std::string& note, std::string* error) {
  // From the folder's own robot copy, so a run whose start was interrupted (killed while
  // building the pool) finishes it exactly as it would have.
  robot::RobotAsset asset;
  if (!robot::LoadRobot(folder + "/" + kRobotFile, &asset, error)) return nullptr;
  std::unique_ptr<sim::World> world = sim::World::Create(asset, sim::TerrainSpec{}, error);
  if (!world) return nullptr;
  rollout::StatePool pool;
  const auto pool_start = std::chrono::steady_clock::now();
  if (!rollout::BuildPool(*world, c.pool, &pool, error)) return nullptr;
  io::CrashPoint("pool-built");
  if (!rollout::SavePool(pool, folder + "/" + kPoolFile, error)) {
    return nullptr;
  }
  const double pool_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - pool_start).count();

  std::unique_ptr<Trainer> t(new Trainer());
  t->lock_ = std::move(lock);
  t->command_line_ = command_line;
  t->progress_hash_ = Fnv1a(JoinColumns() + "\n");  // progress.csv as Create wrote it.
  if (!t->Open(folder, c, error)) return nullptr;
  t->Log(log_prefix + command_line);
  t->Log(fmt::format("robot {} ({} policy parameters), {} thread{}, population {}, {} updates, episode {} steps, "
                     "seed {}; pool of {} states built in {:.1f} s",
                     t->description().name, t->parameter_count(), t->threads_, t->threads_ == 1 ? "" : "s",
                     c.es.population, c.updates,
                     c.episode.steps, c.seed, t->pool_.states.size(), pool_seconds));
  if (!note.empty()) t->Log(note);
  if (t->gait_es_ && c.gait_search.min_phase > 0) {
    t->Log(
        fmt::format("the gait search's episodes step under a min_phase guard of {} (gait_search.min_phase), the "
                    "whole network's under the robot's gait.min_phase = {}",
                    c.gait_search.min_phase, t->description().gait.min_phase));
  }
  const std::string unused = UnusedSearchGuardWarning(c);
  if (!unused.empty()) t->Log("warning: " + unused);
  if (c.gait_search.updates > c.updates) {
    t->Log(fmt::format("the run's {} updates end inside its gait search of {} updates a try", c.updates,
                       c.gait_search.updates));
  }
  if (t->gait_es_ && c.gait_search.keep == "best" && t->EpisodesToAccept() > 0) t->EvaluateInitialNetwork();
  if (!t->WriteCheckpoint(error)) return nullptr;
  return t;
}

std::unique_ptr<Trainer> Trainer::Resume(const std::string& folder, const ResumeOptions& options,
                                         std::string* error) {
  const std::string config_path = folder + "/" + kConfigFile;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    *error = folder + ": no such run folder";
    return nullptr;
  }
  io::FileLock lock;
  if (!LockRunFolder(folder, &lock, error)) return nullptr;
  const std::string restart =
      "; nothing was trained yet: run the same `cascade train` command with --out " + folder + " to start it again";
  if (!fs::exists(config_path, ec) && IsUnfinishedStart(folder)) {
    *error = folder + ": stopped before its start was written (no " + kConfigFile + ")" + restart;
    return nullptr;
  }
  TrainConfig c;
  if (!ReadConfigFile(config_path, &c, error)) return nullptr;
  bool rewrite_config = false;
  if (options.threads) c.threads = *options.threads;
  if (options.updates && *options.updates != c.updates) {
    c.updates = *options.updates;
    rewrite_config = true;
  }
  std::string problem;
  if (!ValidateConfig(c, &problem)) {
    *error = problem;
    return nullptr;
  }
  // Atomic writes killed before their rename leave "<file>.tmp.<pid>" behind; under the
  // folder's lock no live process can be writing there.
  io::RemoveDeadTemporaries(folder, false);
  std::string progress;
  const bool started = fs::exists(folder + "/" + kCheckpointFile, ec) ||
                       (io::ReadFile(folder + "/" + kProgressFile, &progress, error) &&
                        std::count(progress.begin(), progress.end(), '\n') > 1);
  if (!started) {
    // Stopped before its first checkpoint, with no update done: Create had written the
    // config and the robot copies and was building the pool. The start is finished as it
    // would have been.
    for (const char* file : {kRobotFile, kRobotModelFile, kProgressFile}) {
      if (!fs::exists(folder + "/" + file, ec)) {
        *error = folder + ": stopped before its start was written (no " + file + ")" + restart;
        return nullptr;
      }
    }
    if (rewrite_config && !io::WriteFileAtomically(config_path, WriteConfig(c), error)) return nullptr;
    return FinishStart(folder, c, std::move(lock), options.command_line,
                       "resumed before the first checkpoint (building the pool again): ", "", error);
  }
  std::unique_ptr<Trainer> t(new Trainer());
  t->lock_ = std::move(lock);
  t->accept_edited_ = options.accept_edited;
  if (!t->Open(folder, c, error)) return nullptr;
  if (!t->LoadCheckpoint(error) || !t->TruncateProgress(error)) return nullptr;
  if (options.updates && static_cast<uint64_t>(*options.updates) < t->updates_done()) {
    *error = fmt::format("updates {} is fewer than the {} updates the run has done", *options.updates,
                         t->updates_done());
    return nullptr;
  }
  if (rewrite_config && !io::WriteFileAtomically(config_path, t->config_text_, error)) return nullptr;
  t->Log(fmt::format("resumed at update {} with {} thread{}: {}", t->updates_done(), t->threads_,
                     t->threads_ == 1 ? "" : "s",
                     options.command_line.empty() ? "(no command line)" : options.command_line));
  // A checkpoint from before the initial network's evaluation existed, stopped inside its
  // search: the evaluation is what a start would have computed (fixed episodes, theta0).
  if (t->in_gait_search() && t->config_.gait_search.keep == "best" && t->EpisodesToAccept() > 0 &&
      t->initial_eval_return_ == -INFINITY) {
    t->EvaluateInitialNetwork();
  }
  return t;
}

bool Trainer::Open(const std::string& folder, const TrainConfig& config, std::string* error) {
  folder_ = folder;
  config_ = config;
  const std::string robot_toml = Path(kRobotFile);
  EpisodeSpecs specs;
  if (!robot::LoadRobot(robot_toml, &asset_, error) || !ReadEpisodeSpecs(asset_.description, &specs, error))
    return false;
  if (config_.episode.steps == 0) config_.episode.steps = DefaultEpisodeSteps(asset_.description);
  if (!CheckSearchGuard(config_, asset_.description, error)) return false;
  config_text_ = WriteConfig(config_);
  world_ = sim::World::Create(asset_, sim::TerrainSpec{}, error);
  if (!world_) return false;
  const std::string pool_path = Path(kPoolFile);
  if (!rollout::LoadPool(pool_path, &pool_, error)) return false;
  const mjModel* m = world_->model();
  if (pool_.robot != asset_.description.name || pool_.nq != m->nq || pool_.nv != m->nv) {
    *error = fmt::format("{}: pool of robot {} (nq {}, nv {}) does not fit robot {} (nq {}, nv {})", pool_path,
                         pool_.robot, pool_.nq, pool_.nv, asset_.description.name, m->nq, m->nv);
    return false;
  }
  if (pool_.states.empty()) {
    *error = pool_path + ": the pool holds no states";
    return false;
  }
  structure_ = control::MakePolicy(asset_.description);
  es::EsOptions options = config_.es;
  options.seed = config_.seed;
  {
    std::vector<double> theta0 = config_.init == "zeros"
                                     ? control::GetParameters(structure_)
                                     : control::RandomParameters(structure_, config_.seed, config_.init_output_scale);
    if (!config_.init_gait.empty()) {
      const std::string gait_path = Path(kInitGaitFile);
      policy::Policy gait;
      policy::Policy start = structure_;
      control::SetParameters(theta0.data(), &start);
      std::string anchor_error;
      if (!control::LoadPolicyForRobot(gait_path, asset_.description, &gait, error)) return false;
      if (!control::AnchorAtZeroFeatures(gait, &start, &anchor_error)) {
        *error = gait_path + ": " + anchor_error;
        return false;
      }
      theta0 = control::GetParameters(start);
    }
    if (!config_.init_policy.empty()) {
      policy::Policy start;
      if (!control::LoadPolicyForRobot(Path(kInitPolicyFile), asset_.description, &start, error)) return false;
      theta0 = control::GetParameters(start);
    }
    theta0_ = theta0;
    es_ = es::EvolutionStrategy::Create(std::move(theta0), options, error);
    if (!es_) return false;
    bias_offset_ = theta0_.size() - static_cast<size_t>(structure_.output_count());
    if (config_.gait_search.updates > 0) {
      gait_es_ = MakeGaitSearch(0, error);
      if (!gait_es_) return false;
      gait_candidates_.assign(static_cast<size_t>(config_.es.population), theta0_);
      gait_theta_ = theta0_;
    }
  }
  // One per hardware thread unless told, and never more than the most episodes one Run()
  // hands out (a thread without work only costs its model copy).
  const int per = std::max(config_.episodes_per_candidate, config_.gait_search.updates > 0 ? config_.gait_search.episodes : 0);
  const int most_jobs = std::max(config_.es.population * per, config_.eval_episodes);
  threads_ = config_.threads > 0 ? config_.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  threads_ = std::min(threads_, most_jobs);
  fitness_.assign(static_cast<size_t>(config_.es.population), 0.0);
  eval_theta_.assign(static_cast<size_t>(es_->dimension()), 0.0);
  workers_ = std::make_unique<RolloutWorkers>(*world_, pool_, structure_, config_.episode, threads_, folder_, config_text_);
  return true;
}

std::unique_ptr<es::EvolutionStrategy> Trainer::MakeGaitSearch(int k, std::string* error) const {
  es::EsOptions g = config_.es;
  // Try 0's noise is the one runs had before tries existed; each later try of a score has its own.
  g.seed = (config_.seed ^ kGaitSearchSalt) +
           static_cast<uint64_t>(GaitTryOfItsScore(config_.gait_search, k)) * 0x9e3779b97f4a7c15ULL;
  g.sigma = config_.gait_search.sigma;
  g.sigma_min = std::min(g.sigma_min, g.sigma);
  g.learning_rate = config_.gait_search.learning_rate;
  g.learning_rate_min = std::min(g.learning_rate_min, g.learning_rate);
  return es::EvolutionStrategy::Create(
      std::vector<double>(theta0_.begin() + static_cast<std::ptrdiff_t>(bias_offset_), theta0_.end()), g, error);
}

bool Trainer::LoadCheckpoint(std::string* error) {
  const std::string path = Path(kCheckpointFile);
  std::string text;
  if (!io::ReadFile(path, &text, error)) return false;
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) {
    *error = path + ": not valid JSON (truncated or corrupt checkpoint)";
    return false;
  }
  // Checkpoints written before checksums existed have none; they resume as before.
  if (j.is_object() && j.contains("checksum") && j["checksum"].is_string()) {
    const std::string recorded = j["checksum"].get<std::string>();
    j.erase("checksum");
    if (Hex(Fnv1a(j.dump())) != recorded && !accept_edited_) {
      *error = path + ": its checksum does not match its content (edited by hand, or damaged); resume with "
                      "--accept-edited to use it anyway";
      return false;
    }
  }
  // The settings the checkpoint was made under (checkpoints from before this was recorded
  // have none): a config.toml edited, truncated to a shorter valid file or copied from
  // another run would otherwise resume silently with other numbers.
  if (j.is_object() && j.contains("config") && j["config"].is_string() && !accept_edited_) {
    TrainConfig recorded;
    std::string parse_error;
    if (!ParseConfigSkippingUnknown(j["config"].get<std::string>(), path + " (its config)", &recorded,
                                    &parse_error)) {
      *error = parse_error;
      return false;
    }
    if (recorded.episode.steps == 0) recorded.episode.steps = DefaultEpisodeSteps(asset_.description);
    const auto [now, then] = FirstDifference(ResultDefiningConfig(config_), ResultDefiningConfig(recorded));
    if (!now.empty()) {
      *error = fmt::format("{}: has `{}` where {} recorded `{}` (edited, truncated, or from another run); resume "
                           "with --accept-edited to use it anyway",
                           Path(kConfigFile), now, kCheckpointFile, then);
      return false;
    }
  }
  expected_progress_checksum_ =
      j.is_object() && j.contains("progress_checksum") && j["progress_checksum"].is_string()
          ? j["progress_checksum"].get<std::string>()
          : std::string();
  try {
    if (!j.is_object() || j.value("format", "") != "cascade-checkpoint") {
      *error = path + ": not a cascade checkpoint (format is not \"cascade-checkpoint\")";
      return false;
    }
    const int version = j.at("version").get<int>();
    if (version != kCheckpointVersion) {
      *error = fmt::format("{}: checkpoint version {} (this cascade reads version {})", path, version,
                           kCheckpointVersion);
      return false;
    }
    const std::string robot = j.at("robot").get<std::string>();
    if (robot != asset_.description.name) {
      *error = path + ": checkpoint of robot " + robot + ", but the run's robot is " + asset_.description.name;
      return false;
    }
    const es::EsState s = EsStateFromJson(j.at("es"));
    uint64_t gait_updates = 0;
    if (gait_es_) {
      if (!j.contains("gait_search")) {
        *error = path + ": no gait_search state, but the run's config has gait_search.updates > 0";
        return false;
      }
      const es::EsState gs = EsStateFromJson(j.at("gait_search"));
      const uint64_t per_try = static_cast<uint64_t>(config_.gait_search.updates);
      // Checkpoints from before tries hold one try, over once it had all its updates.
      gait_try_ = j.value("gait_try", 0);
      gait_search_over_ = j.contains("gait_search_over") ? j.at("gait_search_over").get<bool>() : gs.update >= per_try;
      // A try ends (and the next starts, or the search is over) right after its last
      // update, before any checkpoint.
      if (gait_try_ < 0 || gait_try_ >= config_.gait_search.tries || gs.update > per_try ||
          gait_search_over_ != (gs.update == per_try)) {
        *error = fmt::format("{}: gait search try {} at its update {} does not fit gait_search.tries {} of {} updates",
                             path, gait_try_ + 1, gs.update, config_.gait_search.tries, per_try);
        return false;
      }
      std::string es_error;
      if (gait_try_ > 0 && !(gait_es_ = MakeGaitSearch(gait_try_, &es_error))) {
        *error = path + ": " + es_error;
        return false;
      }
      if (!gait_es_->Restore(gs, &es_error)) {
        *error = path + ": " + es_error;
        return false;
      }
      gait_updates = gait_updates_done();
      if (!gait_search_over_ && s.update != 0) {
        *error = path + ": the gait search is unfinished, but the whole network's ES has updates";
        return false;
      }
      if (j.contains("initial_eval_return")) initial_eval_return_ = NullAsMinusInfinity(j.at("initial_eval_return"));
      if (j.contains("gait_try_best")) {
        try_best_ = GaitFromJson<EvaluatedGait>(j.at("gait_try_best"));
        gait_pick_ = GaitFromJson<EvaluatedGait>(j.at("gait_pick"));
      } else {
        // One try, every evaluation so far of its gaits: its best is best.json's.
        try_best_ = {j.at("best_eval_update").get<uint64_t>(), NullAsMinusInfinity(j.at("best_eval_return")), -1,
                     j.at("best_theta").get<std::vector<double>>()};
      }
      for (const std::vector<double>* theta : {&try_best_.theta, &gait_pick_.theta}) {
        if (!theta->empty() && theta->size() != theta0_.size()) {
          *error = fmt::format("{}: a gait of the search has {} values, expected {}", path, theta->size(),
                               theta0_.size());
          return false;
        }
      }
    }
    if (j.at("update").get<uint64_t>() != s.update + gait_updates) {
      *error = path + ": update disagrees with es.update and gait_search.update";
      return false;
    }
    std::vector<double> best = j.at("best_theta").get<std::vector<double>>();
    if (!best.empty() && best.size() != static_cast<size_t>(es_->dimension())) {
      *error = fmt::format("{}: best_theta has {} values, expected {}", path, best.size(), es_->dimension());
      return false;
    }
    std::string es_error;
    if (!es_->Restore(s, &es_error)) {  // Checks every size against the policy's parameter count.
      *error = path + ": " + es_error;
      return false;
    }
    episodes_ = j.at("episodes").get<long>();
    sim_steps_ = j.at("sim_steps").get<long>();
    policy_queries_ = j.at("policy_queries").get<long>();
    eval_sim_steps_ = j.at("eval_sim_steps").get<long>();
    wall_seconds_ = j.at("wall_seconds").get<double>();
    best_eval_return_ = NullAsMinusInfinity(j.at("best_eval_return"));
    best_eval_update_ = j.at("best_eval_update").get<uint64_t>();
    best_theta_ = std::move(best);
    command_line_ = j.at("command").get<std::string>();
  } catch (const std::exception& ex) {
    *error = path + ": " + ex.what();
    return false;
  }
  checkpoint_update_ = updates_done();
  return true;
}

bool Trainer::TruncateProgress(std::string* error) {
  const std::string path = Path(kProgressFile);
  std::string text;
  if (!io::ReadFile(path, &text, error)) return false;
  std::istringstream in(text);
  std::string line;
  std::string kept;
  size_t rows = 0;
  const size_t wanted = static_cast<size_t>(updates_done());
  if (!std::getline(in, line) || line != JoinColumns()) {
    *error = path + ": the first line is not the expected header";
    return false;
  }
  kept = line + "\n";
  // Rows after the checkpoint are dropped: the resumed run recomputes them identically.
  while (rows < wanted && std::getline(in, line)) {
    kept += line + "\n";
    ++rows;
  }
  if (rows < wanted) {
    *error = fmt::format("{}: has {} rows, but {} is at update {}", path, rows, kCheckpointFile, wanted);
    return false;
  }
  progress_hash_ = Fnv1a(kept);
  if (!expected_progress_checksum_.empty() && Hex(progress_hash_) != expected_progress_checksum_ && !accept_edited_) {
    *error = fmt::format("{}: its first {} rows are not the ones {} recorded (edited, or from another run); resume "
                         "with --accept-edited to use them anyway",
                         path, wanted, kCheckpointFile);
    return false;
  }
  size_t dropped = 0;
  while (std::getline(in, line)) ++dropped;
  if (dropped > 0) {
    Log(fmt::format("{}: {} row{} after the checkpoint at update {} dropped; they are recomputed", path, dropped,
                    dropped == 1 ? "" : "s", wanted));
    dropped_rows_ = dropped;
  }
  return kept == text || io::WriteFileAtomically(path, kept, error);
}

void Trainer::Log(const std::string& line) {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char stamp[32];
  std::strftime(stamp, sizeof(stamp), "%Y-%m-%d %H:%M:%S", &local);
  std::ofstream out(Path(kLogFile), std::ios::app);
  out << stamp << "  " << line << "\n";
}

bool Trainer::SavePolicyFile(const char* file, const std::vector<double>& params, uint64_t update,
                             double eval_return, std::string* error) const {
  policy::Policy p = structure_;
  control::SetParameters(params.data(), &p);
  const nlohmann::json meta = {{"kind", "trained"},
                               {"which", file == std::string(kBestPolicyFile)
                                             ? "mean parameters with the highest evaluation return"
                                             : "mean parameters at the last checkpoint"},
                               {"robot", asset_.description.name},
                               {"command", command_line_},
                               {"seed", config_.seed},
                               {"update", update},
                               {"eval_return", FiniteOrNull(eval_return)},
                               {"config", config_text_}};
  return control::SavePolicy(p, meta, Path(file), error);
}

const std::vector<double>& Trainer::theta() const {
  if (!in_gait_search()) return es_->theta();
  std::copy(gait_es_->theta().begin(), gait_es_->theta().end(),
            gait_theta_.begin() + static_cast<std::ptrdiff_t>(bias_offset_));
  return gait_theta_;
}

void Trainer::FillGaitCandidates(const std::vector<std::vector<double>>& biases) {
  for (size_t i = 0; i < biases.size(); ++i) {
    std::copy(biases[i].begin(), biases[i].end(), gait_candidates_[i].begin() + static_cast<std::ptrdiff_t>(bias_offset_));
  }
}

void Trainer::StartFullSearch(std::vector<double> start, const std::string& why) {
  gait_search_over_ = true;
  Log(why);
  es::EsOptions options = config_.es;
  options.seed = config_.seed;
  std::string error;
  es_ = es::EvolutionStrategy::Create(std::move(start), options, &error);
  if (!es_) {
    // The options and the dimension are those Open validated, and the gait search keeps
    // its parameters finite: only a bug gets here.
    std::fprintf(stderr, "cascade: internal error: the whole network's search cannot start: %s\n", error.c_str());
    std::abort();
  }
}

int Trainer::EpisodesToAccept() const {
  return static_cast<int>(std::ceil(config_.gait_search.accept * config_.eval_episodes - 1e-9));
}

bool Trainer::Acceptable(const EvaluatedGait& gait) const {
  return AcceptsGait({gait.walked, gait.eval_return}, EpisodesToAccept(), initial_eval_return_);
}

bool Trainer::RanksAbove(const EvaluatedGait& a, const EvaluatedGait& b) const {
  if (a.theta.empty()) return false;
  if (b.theta.empty()) return true;
  return GaitRanksAbove({a.walked, a.eval_return}, {b.walked, b.eval_return}, EpisodesToAccept(),
                        initial_eval_return_);
}

void Trainer::EvaluateInitialNetwork() {
  std::copy(theta0_.begin(), theta0_.end(), eval_theta_.begin());
  workers_->jobs().clear();
  AddEvaluationJobs(true);
  workers_->Run();
  UpdateRow row;  // Only its evaluation fields: theta0's evaluation is no update and no best.json.
  SumEvaluation(0, &row);
  // Stored as a checkpoint's null when not finite, which reads back as -inf.
  initial_eval_return_ = std::isfinite(row.eval_return) ? row.eval_return : -INFINITY;
  Log(fmt::format("the initial network's evaluation: return {:.2f}, {}{}; a gait search try accepts a gait that "
                  "beats that return and walks at least {} of the {} episodes to their end",
                  row.eval_return, DescribeEndings(row.eval_endings), DescribeStanding(row), EpisodesToAccept(),
                  config_.eval_episodes));
}

std::string Trainer::DescribeGait(const EvaluatedGait& gait) const {
  return fmt::format("update {}, evaluation return {:.2f}, {} of {} evaluation episodes walked to their end",
                     gait.update, gait.eval_return, gait.walked, config_.eval_episodes);
}

double Trainer::ReturnToBeatAfterSearch(double search_return) const {
  // A search under a guard of its own scored its gaits under that guard: the whole
  // network's first evaluation, under the robot's, replaces best.json whatever it scores.
  return std::isfinite(search_return) && config_.gait_search.min_phase <= 0 ? search_return : -INFINITY;
}

bool Trainer::RestartBest(const std::vector<double>& theta, uint64_t update, double eval_return,
                          std::string* error) {
  best_theta_ = theta;
  best_eval_update_ = update;
  best_eval_return_ = ReturnToBeatAfterSearch(eval_return);
  return SavePolicyFile(kBestPolicyFile, best_theta_, best_eval_update_, best_eval_return_, error);
}

bool Trainer::EndGaitTry(std::string* error) {
  const GaitSearchConfig& g = config_.gait_search;
  if (g.keep != "best") {
    std::vector<double> start = theta0_;
    std::copy(gait_es_->theta().begin(), gait_es_->theta().end(),
              start.begin() + static_cast<std::ptrdiff_t>(bias_offset_));
    StartFullSearch(std::move(start), fmt::format("gait search done after update {}: the whole network's ES starts "
                                                  "from its biases",
                                                  updates_done()));
    best_eval_return_ = ReturnToBeatAfterSearch(best_eval_return_);
    return true;
  }
  if (RanksAbove(try_best_, gait_pick_)) gait_pick_ = try_best_;
  const int needed = EpisodesToAccept();
  const std::string rule =
      needed == 0 ? "gait_search.accept 0: any gait"
                  : fmt::format("gait_search.accept {} asks {} walked and a return above the initial network's {:.2f}",
                                g.accept, needed, initial_eval_return_);
  if (Acceptable(try_best_) && !gait_pick_.theta.empty()) {
    // Every earlier try's gait was refused, so this try's is the pick.
    StartFullSearch(gait_pick_.theta, fmt::format("gait search try {} of {} accepted its best gait ({}; {}): the "
                                                  "whole network's ES starts from it after update {}",
                                                  gait_try_ + 1, g.tries, DescribeGait(gait_pick_), rule,
                                                  updates_done()));
    return RestartBest(gait_pick_.theta, gait_pick_.update, gait_pick_.eval_return, error);
  }
  const std::string refused = fmt::format("gait search try {} of {} ended after update {}: its best gait ({}) is "
                                          "refused ({})",
                                          gait_try_ + 1, g.tries, updates_done(), DescribeGait(try_best_), rule);
  if (gait_try_ + 1 >= g.tries) {
    // A gait that falls, stands where the commands ask it to walk, or walks worse than the
    // start is no start: on Rabbit, whose initial network learns to walk without a search,
    // the search's standing gait held the ES near 850 for 320 updates.
    StartFullSearch(theta0_, refused + fmt::format("; no try of {} found a gait: the whole network's ES starts from "
                                                   "the initial network (as without a search, but with the episodes of the updates it is at)",
                                                   g.tries));
    return RestartBest(theta0_, 0, initial_eval_return_, error);
  }
  // With "alternate" the next try repeats a try of its own score: new noise only for that score.
  const int next = gait_try_ + 1;
  Log(refused + (g.score != "alternate"
                     ? std::string("; searching again from the initial biases with new noise")
                     : fmt::format("; searching again from the initial biases with the noise and episodes of the "
                                   "\"{}\" score's try {}, candidates scored in {}",
                                   ScoresStepsWithinTermination(g, next) ? "termination" : "fall_and_termination",
                                   GaitTryOfItsScore(g, next) + 1, TryScoreName(g, next))));
  ++gait_try_;
  try_best_ = {};
  std::string es_error;
  gait_es_ = MakeGaitSearch(gait_try_, &es_error);
  if (!gait_es_) {
    // The same options and dimension as try 0's, which Open created: only a bug gets here.
    std::fprintf(stderr, "cascade: internal error: gait search try %d cannot start: %s\n", gait_try_ + 1,
                 es_error.c_str());
    std::abort();
  }
  return true;
}

void Trainer::AddCandidateJobs(const std::vector<std::vector<double>>& candidates, uint64_t update, int per, int steps,
                               bool fall_only, double min_phase, std::span<const CommandOverride> commands) {
  std::vector<RolloutJob>& jobs = workers_->jobs();
  for (int i = 0; i < config_.es.population; ++i) {
    const int pair = CandidatePair(config_.es, i);
    for (int e = 0; e < per; ++e) {
      std::optional<CommandOverride> command;
      if (!commands.empty()) command = commands[commands.size() == 1 ? 0 : static_cast<size_t>(e)];
      jobs.push_back({candidates[static_cast<size_t>(i)].data(), EpisodeSeed(config_.seed, update, pair, e), command,
                      steps, fall_only, min_phase});
    }
  }
}

void Trainer::ScoreCandidates(size_t first, int per, Score score, UpdateRow* row) {
  // Reduced in job order: the sums do not depend on the thread that ran each episode.
  const std::vector<EpisodeResult>& results = workers_->results();
  const int population = config_.es.population;
  RewardVector terms{};
  double error_sum = 0;
  long error_count = 0;
  for (int i = 0; i < population; ++i) {
    double sum = 0;
    for (int e = 0; e < per; ++e) {
      const EpisodeResult& r = results[first + static_cast<size_t>(i * per + e)];
      // The gait search scores how long a gait stays up and keeps within (27), or only the
      // latter; the reward is for later.
      switch (score) {
        case Score::kReturn: sum += r.total; break;
        case Score::kStepsToFallAndTermination:
          sum += static_cast<double>(r.sim_steps + r.steps_within_termination);
          break;
        case Score::kStepsToTermination: sum += static_cast<double>(r.steps_within_termination); break;
      }
      for (int k = 0; k < kRewardTerms; ++k) terms[k] += r.terms[k];
      if (!std::isnan(r.mean_velocity_error)) {
        error_sum += r.mean_velocity_error;
        ++error_count;
      }
      sim_steps_ += r.sim_steps;
      policy_queries_ += r.policy_queries;
      timing_.episode_seconds += r.wall_seconds;
      timing_.physics_seconds += r.physics_seconds;
      ++row->endings[static_cast<size_t>(r.termination)];
      for (size_t k = 0; k < r.step_ends.size(); ++k) row->step_ends[k] += r.step_ends[k];
      row->step_seconds += r.step_seconds;
      row->dragged_steps += r.dragged_steps;
      long completed = 0;
      for (long n : r.step_ends) completed += n;
      if (r.terminated && completed <= 1) ++row->ended_within_two_steps;
    }
    fitness_[static_cast<size_t>(i)] = sum / per;
  }
  const long episodes = static_cast<long>(population) * per;
  episodes_ += episodes;
  for (int k = 0; k < kRewardTerms; ++k) row->terms[k] = terms[k] / static_cast<double>(episodes);
  row->mean_velocity_error = error_count > 0 ? error_sum / static_cast<double>(error_count) : NAN;
}

void Trainer::SetTiming(bool on, StateRecorder* recorder) { workers_->set_timing(on, recorder); }

const ClusterTraffic& Trainer::cluster_traffic() const { return workers_->traffic(); }

size_t Trainer::AddEvaluationJobs(bool gait_search) {
  std::vector<RolloutJob>& jobs = workers_->jobs();
  const bool stratified = config_.eval_commands == "stratified";
  const double min_phase = gait_search ? config_.gait_search.min_phase : 0;
  for (int k = 0; k < config_.eval_episodes; ++k) {
    std::optional<CommandOverride> command;
    if (stratified) command = StratifiedCommand(config_.episode, k, config_.eval_episodes);
    jobs.push_back({eval_theta_.data(), EvaluationSeed(config_.seed, k), command, 0, false, min_phase});
  }
  return static_cast<size_t>(config_.eval_episodes);
}

void Trainer::SumEvaluation(size_t first, UpdateRow* row) {
  const std::vector<EpisodeResult>& results = workers_->results();
  double sum = 0;
  for (int k = 0; k < config_.eval_episodes; ++k) {
    const EpisodeResult& r = results[first + static_cast<size_t>(k)];
    sum += r.total;
    eval_sim_steps_ += r.sim_steps;
    timing_.episode_seconds += r.wall_seconds;
    timing_.physics_seconds += r.physics_seconds;
    ++row->eval_endings[static_cast<size_t>(r.termination)];
    long completed = 0;
    for (long n : r.step_ends) completed += n;
    if (r.termination == Termination::kNone && completed > 0 && 2 * r.standing_steps <= completed) ++row->eval_walked;
  }
  row->eval_return = sum / config_.eval_episodes;
}

bool Trainer::ScoreEvaluation(size_t first, UpdateRow* row, std::string* error) {
  SumEvaluation(first, row);
  if (row->gait_search) {
    EvaluatedGait gait{row->update, row->eval_return, row->eval_walked, eval_theta_};
    if (RanksAbove(gait, try_best_)) try_best_ = std::move(gait);
  }
  if (row->eval_return > best_eval_return_) {
    best_eval_return_ = row->eval_return;
    best_eval_update_ = row->update;
    best_theta_ = eval_theta_;
    if (!SavePolicyFile(kBestPolicyFile, best_theta_, best_eval_update_, best_eval_return_, error)) return false;
  }
  return true;
}

bool Trainer::FlushEvaluation(std::optional<UpdateRow>* finished, std::string* error) {
  if (!pending_row_) return true;
  workers_->jobs().clear();
  AddEvaluationJobs(pending_row_->gait_search);
  workers_->Run();
  if (!ScoreEvaluation(0, &*pending_row_, error)) return false;
  *finished = std::move(pending_row_);
  pending_row_.reset();
  return true;
}

bool Trainer::RunOneUpdate(UpdateRow* row, std::optional<UpdateRow>* finished, std::string* error) {
  const uint64_t u = updates_done();
  row->gait_search = in_gait_search();
  row->gait_try = gait_try_;
  es::EvolutionStrategy& search = row->gait_search ? *gait_es_ : *es_;
  const std::vector<std::vector<double>>& asked = search.Ask();
  // One batch: the previous theta's evaluation episodes first (they are the longest), then
  // this update's candidates, so the evaluation does not leave a core idle at a barrier of
  // its own. Every result lands at its job's index: the numbers are those of separate runs.
  workers_->jobs().clear();
  const size_t first = pending_row_ ? AddEvaluationJobs(pending_row_->gait_search) : 0;
  if (row->gait_search) {
    FillGaitCandidates(asked);
    const GaitSearchConfig& g = config_.gait_search;
    std::vector<CommandOverride> commands;  // Empty: each episode's drawn.
    if (g.commands == "zero") commands.push_back({0, 0});
    if (g.commands == "stratified") {
      for (int e = 0; e < g.episodes; ++e) commands.push_back(StratifiedCommand(config_.episode, e, g.episodes));
    }
    // A try's episodes are those of the update it is at in its own score's tries.
    const uint64_t episode_update =
        u - static_cast<uint64_t>(gait_try_ - GaitTryOfItsScore(g, gait_try_)) * static_cast<uint64_t>(g.updates);
    // Scored by the steps until (27), an episode may end there; else it runs to a fall.
    AddCandidateJobs(gait_candidates_, episode_update, g.episodes, g.steps, !ScoresStepsWithinTermination(g, gait_try_),
                     g.min_phase, commands);
  } else {
    AddCandidateJobs(asked, u, config_.episodes_per_candidate, 0, false, 0, {});
  }
  workers_->Run();
  io::CrashPoint("rollouts-done");
  if (row->gait_search) {
    const Score score = ScoresStepsWithinTermination(config_.gait_search, gait_try_)
                            ? Score::kStepsToTermination
                            : Score::kStepsToFallAndTermination;
    ScoreCandidates(first, config_.gait_search.episodes, score, row);
  } else {
    ScoreCandidates(first, config_.episodes_per_candidate, Score::kReturn, row);
  }
  if (pending_row_) {
    if (!ScoreEvaluation(0, &*pending_row_, error)) return false;
    *finished = std::move(pending_row_);
    pending_row_.reset();
  }
  std::string es_error;
  if (!search.Tell(fitness_, &es_error)) {
    *error = fmt::format("update {}: {}", u + 1, es_error);
    return false;
  }
  const es::UpdateStats& stats = search.last_stats();
  row->return_mean = stats.mean_fitness;
  row->return_max = stats.max_fitness;
  row->return_min = stats.min_fitness;
  row->sigma = stats.sigma;
  row->learning_rate = stats.learning_rate;
  row->update = updates_done();
  row->episodes = episodes_;
  row->sim_steps = sim_steps_;
  row->policy_queries = policy_queries_;
  return true;
}

bool Trainer::EmitRow(UpdateRow& row, const ProgressCallback& progress, std::string* error) {
  row.wall_seconds = wall_seconds_;
  {
    std::ofstream csv(Path(kProgressFile), std::ios::app);
    const std::string line = FormatProgressRow(row) + "\n";
    csv << line;
    progress_hash_ = Fnv1a(line, progress_hash_);
    csv.flush();
    if (!csv) {
      *error = Path(kProgressFile) + ": cannot append a row";
      return false;
    }
  }
  io::CrashPoint("progress-row");
  const bool evaluated = !std::isnan(row.eval_return);
  Log(fmt::format("{}update {}: return mean {:.2f} max {:.2f} min {:.2f}, eval {}, sigma {:.6g}, "
                  "learning rate {:.6g}, {} sim steps; training episodes: {}; {}{}",
                  !row.gait_search                    ? ""
                  : config_.gait_search.tries == 1 ? "gait search "
                                                   : fmt::format("gait search try {} ", row.gait_try + 1),
                  row.update, row.return_mean, row.return_max, row.return_min,
                  evaluated ? fmt::format("{:.2f}", row.eval_return) : "-", row.sigma, row.learning_rate,
                  row.sim_steps, DescribeEndings(row.endings), DescribeStepEnds(row),
                  evaluated ? "; evaluation: " + DescribeEndings(row.eval_endings) + DescribeStanding(row) : ""));
  // The first updates tell whether the configuration can learn at all.
  if (row.update <= kDiagnosedUpdates) {
    const int episodes =
        config_.es.population * (row.gait_search ? config_.gait_search.episodes : config_.episodes_per_candidate);
    std::string warning = DiagnoseUpdate(row, episodes, asset_.description);
    if (!warning.empty() && warning != last_warning_) {
      last_warning_ = warning;
      row.warning = warning;
      Log("warning: " + warning);
    }
  }
  if (progress) progress(row);
  return true;
}

bool Trainer::RunUpdates(int count, const ProgressCallback& progress, const std::atomic<bool>* stop,
                         std::string* error) {
  const auto start = std::chrono::steady_clock::now();
  const double wall_before = wall_seconds_;
  const auto clock = [&] {
    wall_seconds_ = wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  // An update's row waits for its evaluation, which runs in the next update's batch; the
  // rows still go out in update order, and every checkpoint and stop flushes the wait.
  const auto flush = [&]() -> bool {
    std::optional<UpdateRow> finished;
    if (!FlushEvaluation(&finished, error)) return false;
    clock();
    return !finished || EmitRow(*finished, progress, error);
  };
  bool stopped = false;
  for (int k = 0; k < count; ++k) {
    if (stop != nullptr && stop->load()) {
      stopped = true;
      break;
    }
    UpdateRow row;
    std::optional<UpdateRow> finished;
    if (!RunOneUpdate(&row, &finished, error)) return false;
    clock();
    if (finished && !EmitRow(*finished, progress, error)) return false;
    const bool try_ended =
        row.gait_search && gait_es_->update() == static_cast<uint64_t>(config_.gait_search.updates);
    if (updates_done() % static_cast<uint64_t>(config_.eval_every) == 0) {
      std::copy(theta().begin(), theta().end(), eval_theta_.begin());
      pending_row_ = std::move(row);
    } else if (!EmitRow(row, progress, error)) {
      return false;
    }
    if (try_ended) {
      // Choosing the best gait needs the last gait's evaluation first. The flush moves
      // only when that evaluation runs, not its numbers.
      if (config_.gait_search.keep == "best" && !flush()) return false;
      if (!EndGaitTry(error)) return false;
    }
    if (updates_done() % static_cast<uint64_t>(config_.checkpoint_every) == 0) {
      if (!flush() || !WriteCheckpoint(error)) return false;
    }
  }
  if (!flush()) return false;
  if (stop != nullptr && stop->load()) stopped = true;
  if (checkpoint_update_ != updates_done() && !WriteCheckpoint(error)) return false;
  if (stopped) Log(fmt::format("stopped after update {}", updates_done()));
  return true;
}

bool Trainer::WriteCheckpoint(std::string* error) {
  const es::EsState s = es_->state();
  const uint64_t update = updates_done();
  nlohmann::json j;
  j["format"] = "cascade-checkpoint";
  j["version"] = kCheckpointVersion;
  j["robot"] = asset_.description.name;
  j["parameters"] = es_->dimension();
  j["update"] = update;
  j["episodes"] = episodes_;
  j["sim_steps"] = sim_steps_;
  j["policy_queries"] = policy_queries_;
  j["eval_sim_steps"] = eval_sim_steps_;
  j["wall_seconds"] = wall_seconds_;
  j["best_eval_return"] = FiniteOrNull(best_eval_return_);
  j["best_eval_update"] = best_eval_update_;
  j["best_theta"] = best_theta_;
  j["command"] = command_line_;
  j["config"] = config_text_;
  j["es"] = EsStateJson(s);
  if (gait_es_) {
    j["gait_search"] = EsStateJson(gait_es_->state());
    j["gait_try"] = gait_try_;
    j["gait_search_over"] = gait_search_over_;
    j["gait_try_best"] = GaitJson(try_best_);
    j["gait_pick"] = GaitJson(gait_pick_);
    j["initial_eval_return"] = FiniteOrNull(initial_eval_return_);
  }
  // progress.csv's header and rows up to this update, and then the checkpoint itself: a
  // resume notices a hand-edited checkpoint or a progress.csv from elsewhere.
  j["progress_checksum"] = Hex(progress_hash_);
  j["checksum"] = Hex(Fnv1a(j.dump()));
  if (!io::WriteFileAtomically(Path(kCheckpointFile), j.dump() + "\n", error) ||
      !SavePolicyFile(kLatestPolicyFile, theta(), update, NAN, error)) {
    return false;
  }
  checkpoint_update_ = update;
  Log(fmt::format("checkpoint at update {}", update));
  WriteLearningCurve();
  return true;
}

namespace {

// What the tries' candidates were scored in, briefly, for a curve that marks several tries.
std::string TriesScoreName(const GaitSearchConfig& g) {
  if (g.score == "termination") return "within (27)";
  if (g.score == "alternate") return "survived + within (27), then within (27), alternately";
  return "survived + within (27)";
}

// The gait search's rows score steps, not returns: the curve marks where they end, so their
// band is not read as a return that collapsed when the whole network's ES took over.
// `tries`: the tries begun; `ended`: those over (a try's line is drawn once it has ended).
std::string GaitSearchMarks(const GaitSearchConfig& g, int tries, int ended) {
  if (g.updates == 0) return "";
  std::string marks;
  for (int k = 1; k <= ended; ++k) {
    marks += fmt::format("set arrow from first {0}, graph 0 to first {0}, graph 1 nohead dt 2 lc rgb '#636363'\n",
                         k * g.updates + 0.5);
  }
  const auto label = [](const std::string& text, double y) {
    return fmt::format("set label {} at graph 0.01, graph {} left front boxed tc rgb '#636363' noenhanced\n",
                       io::GnuplotQuote(text), y);
  };
  marks += "set style textbox opaque noborder\n";
  if (ended == 0) {
    return marks + label(fmt::format("every update so far: gait search (sigma {}, learning rate {}), candidates "
                                     "scored in {}",
                                     g.sigma, g.learning_rate, TryScoreName(g, 0)),
                         0.96);
  }
  if (tries == 1) {
    return marks + label(fmt::format("left of the dashed line: gait search (sigma {}, learning rate {}), candidates "
                                     "scored in {}",
                                     g.sigma, g.learning_rate, TryScoreName(g, 0)),
                         0.96);
  }
  // Two lines: the plot is no wider with more tries, and the scores' names are long.
  return marks +
         label(fmt::format("gait search left of the last dashed line, {} tries (sigma {}, learning rate {})", tries,
                           g.sigma, g.learning_rate),
               0.96) +
         label("candidates scored in steps " + TriesScoreName(g), 0.915);
}

}  // namespace

void Trainer::WriteLearningCurve() {
  if (updates_done() == 0) return;  // No rows to plot yet.
  const std::vector<std::string> columns = ProgressColumns();
  auto column = [&](const char* name) {
    return std::find(columns.begin(), columns.end(), name) - columns.begin() + 1;  // gnuplot counts from 1.
  };
  const std::string script = fmt::format(
      "# Written by cascade train: the learning curve of this run folder's progress.csv.\n"
      "# Redraw it with: cd <this folder> && gnuplot learning_curve.gp\n"
      "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {{\n"
      "  set terminal pngcairo size 1000,600 font 'Sans,11'\n"
      "}} else {{\n"
      "  set terminal png size 1000,600\n"
      "}}\n"
      "set output 'learning_curve.png.part'\n"
      "set datafile separator ','\n"
      "# Rows without an evaluation hold nan: skipped, so the evaluation points stay joined.\n"
      "set datafile missing 'nan'\n"
      "set title {} noenhanced\n"  // A robot name like agility_cassie keeps its underscore.
      "set xlabel 'update'\n"
      "set ylabel 'return (sum of the weighted reward (13) over an episode)'\n"
      "set grid\n"
      "set key outside top center horizontal maxrows 1\n"
      "{}"
      "plot 'progress.csv' skip 1 using {}:{}:{} with filledcurves lc rgb '#c6dbef' title 'candidates: min to max', \\\n"
      "     '' skip 1 using {}:{} with lines lw 2 lc rgb '#2171b5' title 'candidates: mean', \\\n"
      "     '' skip 1 using {}:{} with linespoints pt 7 ps 0.6 lw 2 lc rgb '#d94801' title 'theta: evaluation "
      "({} fixed episodes)'\n",
      io::GnuplotQuote(fmt::format("{}: seed {}, population {}, sigma {}, learning rate {}, {} steps per episode",
                               asset_.description.name, config_.seed, config_.es.population, config_.es.sigma,
                               config_.es.learning_rate, config_.episode.steps)),
      GaitSearchMarks(config_.gait_search, gait_try_ + 1, gait_search_over_ ? gait_try_ + 1 : gait_try_), column("update"), column("return_min"), column("return_max"),
      column("update"), column("return_mean"), column("update"), column("eval_return"), config_.eval_episodes);
  std::string error;
  if (!io::WriteFileAtomically(Path(kPlotScriptFile), script, &error)) {
    Log("warning: " + error);
    return;
  }
  if (!io::RunGnuplot(folder_, kPlotScriptFile, {kPlotFile}, &error)) {
    // Once per session: a missing gnuplot must not fill the log or stop training.
    if (!plot_warned_) Log("warning: learning curve not drawn: " + error);
    plot_warned_ = true;
  }
}

}  // namespace cascade::train
