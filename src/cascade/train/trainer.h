// The training loop (III-D, V-C): Evolution Strategies over the motion policy's parameters,
// candidates evaluated by parallel episode rollouts, and the run folder that makes a run
// reproducible, resumable and inspectable (README, "Training").
//
// A run folder holds:
//   config.toml         the full resolved TrainConfig (written at the start)
//   robot.toml          the robot description the run uses (a copy, via WriteDescription)
//   robot.xml           the robot's MJCF (a copy, so the run does not depend on models/)
//   pool.json           the pool of balanced initial states, built at the start
//   progress.csv        one row per update (UpdateRow; columns from ProgressColumns())
//   checkpoint.json     the whole optimizer state and counters, written atomically
//   best.json           policy of the mean theta with the highest evaluation return so far
//   latest.json         policy of the current theta (at the last checkpoint)
//   learning_curve.gp   gnuplot script; learning_curve.png its plot of progress.csv
//   train.log           plain text log lines
//   .lock               flock-ed by the process running the folder (its PID inside)
//
// A run has up to two stages. With gait_search.updates = G > 0 the first updates search
// the output biases alone (a gait: what the network plans when the features barely
// matter) by their own small ES, in up to gait_search.tries tries of G updates; the whole
// network's ES then starts from the first accepted gait, or from the initial network when
// no try found one. progress.csv's `stage` column says which stage each row belongs to
// ("gait" or "es").
//
// The best policy is chosen by evaluation, not by the candidates' returns: after every
// eval_every-th update the mean theta runs the same eval_episodes fixed episodes, and
// best.json is the theta with the highest mean return there (progress.csv's eval_return).
// A candidate's return is one noisy draw of a perturbed theta, so the largest of them
// mostly measures luck.
//
// Reproducibility: every random draw is a pure function of the run seed and counters:
// the ES noise of (seed, update, member), the episode of (seed, update, antithetic pair,
// episode index), and the evaluation episodes of (seed, k). Results are stored by index
// and reduced in index order, so a run gives the same bits with 1 or N threads, and a
// resumed run the same bits as an uninterrupted one.
#pragma once

#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "cascade/control/motion_policy.h"
#include "cascade/rollout/pool.h"
#include "cascade/es/evolution_strategy.h"
#include "cascade/io/files.h"
#include "cascade/robot/robot_model.h"
#include "cascade/sim/simulation.h"
#include "cascade/train/episode.h"
#include "cascade/train/train_config.h"

namespace cascade::train {

/// File names inside a run folder.
inline constexpr const char* kConfigFile = "config.toml";
inline constexpr const char* kRobotFile = "robot.toml";
inline constexpr const char* kRobotModelFile = "robot.xml";
inline constexpr const char* kPoolFile = "pool.json";
inline constexpr const char* kInitGaitFile = "init_gait.json";
inline constexpr const char* kInitPolicyFile = "init_policy.json";
inline constexpr const char* kProgressFile = "progress.csv";
inline constexpr const char* kCheckpointFile = "checkpoint.json";
inline constexpr const char* kBestPolicyFile = "best.json";
inline constexpr const char* kLatestPolicyFile = "latest.json";
inline constexpr const char* kPlotScriptFile = "learning_curve.gp";
inline constexpr const char* kPlotFile = "learning_curve.png";
inline constexpr const char* kLogFile = "train.log";
/// Locked (flock) by the process that runs the folder; records its PID.
inline constexpr const char* kLockFile = ".lock";

/// Version of checkpoint.json's layout; Resume rejects any other.
inline constexpr int kCheckpointVersion = 1;

/// One row of progress.csv, written after each update. Columns, in order:
///   update, episodes, sim_steps, policy_queries, wall_seconds,
///   return_mean, return_max, return_min,
///   r_vx, r_vy, r_h, r_u, r_com, r_ang, r_angvel, r_fd, r_stf,
///   mean_velocity_error, sigma, learning_rate, eval_return, stage
struct UpdateRow {
  uint64_t update = 0;        ///< Updates completed, this one included (the first row is 1).
  long episodes = 0;          ///< Training episodes so far (cumulative; evaluation excluded).
  long sim_steps = 0;         ///< Simulation steps of those episodes (cumulative).
  long policy_queries = 0;    ///< Motion policy queries of those episodes (cumulative).
  double wall_seconds = 0;    ///< Wall time spent in updates so far, summed across resumes.
  double return_mean = 0;     ///< Mean of the candidates' fitness (a fitness is the mean
                              ///< return of the candidate's episodes).
  double return_max = 0;      ///< Largest candidate fitness.
  double return_min = 0;      ///< Smallest candidate fitness.
  RewardVector terms{};       ///< Per weighted reward term (reward.h order): mean over this
                              ///< update's episodes of the term's sum over the episode.
  double mean_velocity_error = NAN;  ///< Mean over this update's episodes of
                                     ///< EpisodeResult::mean_velocity_error, NaNs ignored.
  double sigma = 0;           ///< Perturbation scale of this update (before decay).
  double learning_rate = 0;   ///< Step size of this update (before decay).
  /// Mean return of theta after this update on the config's evaluation episodes; NaN for
  /// updates without evaluation (see TrainConfig::eval_every).
  double eval_return = NAN;
  bool gait_search = false;   ///< A gait-search update (stage "gait"), else "es".
  int gait_try = 0;           ///< Its gait-search try (0-based). Logged, not in the CSV.
  /// This update's training episodes that ended early, by cause (Termination order; the
  /// kNone slot counts the episodes that ran to the end). Logged, not in the CSV.
  std::array<int, kTerminationKinds> endings{};
  std::array<int, kTerminationKinds> eval_endings{};  ///< The same for the evaluation.
  /// The evaluation episodes that ran to their end with at most half of their steps
  /// standing (EpisodeResult::standing_steps): walked, not stood. Logged, not in the CSV.
  int eval_walked = 0;
  /// This update's training episodes: their completed steps by what ended them
  /// (control::StepEnd order), the steps that never lifted the swing foot, and the episodes
  /// that (27) ended within their first two steps. Logged, not in the CSV.
  std::array<long, control::kStepEndKinds> step_ends{};
  double step_seconds = 0;  ///< Those steps' durations, summed (s).
  long dragged_steps = 0;
  int ended_within_two_steps = 0;
  /// A diagnosis when the update shows a configuration that cannot learn (see
  /// DiagnoseUpdate); empty otherwise.
  std::string warning;
};

/// "steps: mean 0.200 s, 2% ended by the ground reaction, 98% by the min_phase guard, 0% by
/// max_phase".
std::string DescribeStepEnds(const UpdateRow& row);

/// What the first updates of a run say about a configuration that cannot learn, as one
/// line naming the cause and the robot.toml values to look at; empty when nothing is
/// wrong. `episodes` is the number of training episodes of the update. Checks: every
/// episode ended within its first two steps; (nearly) every step ended by the
/// max_phase guard (the swing foot never loads to gait.grf_threshold); (nearly) every
/// step dragged the swing foot (never unloaded below the threshold).
std::string DiagnoseUpdate(const UpdateRow& row, int episodes, const robot::RobotDescription& description);

/// A gait-search gait as its evaluation scored it: the evaluation episodes it walked to
/// their end (UpdateRow::eval_walked) and its evaluation return.
struct GaitScore {
  int walked = 0;
  double eval_return = 0;
};

/// Whether a gait-search try accepts a gait: with `needed` = 0 any gait; else it walked at
/// least `needed` evaluation episodes to their end and its return beats `floor` (the
/// initial network's evaluation return).
bool AcceptsGait(const GaitScore& gait, int needed, double floor);

/// The gait search's order: accepted gaits first, then the most evaluation episodes walked
/// to their end, then the highest evaluation return.
bool GaitRanksAbove(const GaitScore& a, const GaitScore& b, int needed, double floor);

/// "24 of 24 ran to the end" or "9 of 24 ended early (feet_distance 6, roll_rate 3)".
std::string DescribeEndings(const std::array<int, kTerminationKinds>& endings);

/// Names of progress.csv's columns, in order (the header line).
std::vector<std::string> ProgressColumns();

/// One CSV line (no newline) for `row`; doubles in their shortest exact form.
std::string FormatProgressRow(const UpdateRow& row);

/// The antithetic pair of `member`: member / 2 with antithetic sampling, else member.
/// Both members of a pair get the same episodes (common random numbers), so their return
/// difference measures the perturbation rather than the luck of the draw.
int CandidatePair(const es::EsOptions& options, int member);

/// Seed of training episode `episode` (0 .. episodes_per_candidate - 1) of antithetic pair
/// `pair` at update `update` (0-based): a pure function of these four numbers.
uint64_t EpisodeSeed(uint64_t run_seed, uint64_t update, int pair, int episode);

/// Seed of evaluation episode k: the same at every update, so evaluation returns compare
/// across updates, and apart from every training episode's stream.
uint64_t EvaluationSeed(uint64_t run_seed, int k);

/// What Trainer::Resume may change without changing the run's results.
struct ResumeOptions {
  std::optional<int> threads;  ///< Rollout threads (0: one per hardware thread); default: the config's.
  /// New total number of updates (to extend a finished run); rewrites config.toml.
  std::optional<int> updates;
  std::string command_line;    ///< Logged in train.log.
  /// Resume even when checkpoint.json's checksum does not match its content, or
  /// progress.csv's rows or config.toml's settings are not the ones the checkpoint
  /// recorded (a deliberate edit).
  bool accept_edited = false;
};

class RolloutWorkers;
struct ClusterTraffic;

/// Where rollout time went, summed over every episode (training and evaluation) since
/// Trainer::SetTiming(true): each episode's wall time on its thread, and the part of it
/// inside mj_step. For `cascade bench --training`; not part of a run's results.
struct RolloutTiming {
  double episode_seconds = 0;
  double physics_seconds = 0;
};

/// Runs Evolution Strategies on one robot's motion policy and keeps the run folder.
///
///   auto trainer = Trainer::Create("runs/rabbit-1", config, asset, "cascade train ...", &error);
///   trainer->RunUpdates(trainer->remaining_updates(), on_row, &stop_flag, &error);
class Trainer {
 public:
  /// Called after each update with its progress.csv row.
  using ProgressCallback = std::function<void(const UpdateRow& row)>;

  /// Starts a run in `folder` (created; it must not exist or be empty): validates the
  /// config, resolves episode.steps, writes config.toml and the robot copies, builds and
  /// saves the pool, and writes an initial checkpoint (update 0). The run then uses the
  /// folder's copies of the robot and pool, exactly as a resumed run does. `robot` is the
  /// loaded config.robot; `command_line` is stored in the policies' metadata. Returns null
  /// with a one-line error on failure (and removes the folder if it created it).
  static std::unique_ptr<Trainer> Create(const std::string& folder, const TrainConfig& config,
                                         const robot::RobotAsset& robot, const std::string& command_line,
                                         std::string* error);

  /// Continues the run in `folder` from its checkpoint.json: reads config.toml, robot.toml,
  /// pool.json and the checkpoint, and truncates progress.csv to the checkpoint's update
  /// (later rows are recomputed, identically). Returns null with a one-line error naming
  /// the file when something is missing, truncated or inconsistent.
  static std::unique_ptr<Trainer> Resume(const std::string& folder, const ResumeOptions& options,
                                         std::string* error);

  ~Trainer();
  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;

  /// Runs up to `count` updates. After each: appends its row to progress.csv and train.log,
  /// calls `progress` (may be empty), checkpoints every config().checkpoint_every updates,
  /// and stops early once `*stop` (may be null) is true. Before returning, it writes a
  /// checkpoint, latest.json and the learning curve, so a stopped run resumes from where
  /// it stopped. Returns false with a one-line error when a file cannot be written.
  bool RunUpdates(int count, const ProgressCallback& progress, const std::atomic<bool>* stop, std::string* error);

  /// Writes checkpoint.json (atomically), latest.json and the learning curve now.
  bool WriteCheckpoint(std::string* error);

  /// Appends a time-stamped line to train.log.
  void Log(const std::string& line);

  /// The resolved config (episode.steps filled in).
  const TrainConfig& config() const { return config_; }
  /// The run folder.
  const std::string& folder() const { return folder_; }
  /// The robot as loaded from the run folder.
  const robot::RobotDescription& description() const { return asset_.description; }
  /// Updates completed so far, both stages (the next update's 0-based index).
  uint64_t updates_done() const { return gait_updates_done() + es_->update(); }
  /// Gait-search updates completed so far, every try's.
  uint64_t gait_updates_done() const {
    return gait_es_ ? static_cast<uint64_t>(gait_try_) * static_cast<uint64_t>(config_.gait_search.updates) +
                          gait_es_->update()
                    : 0;
  }
  /// True while the run is in its gait-search stage: until the whole network's ES starts
  /// (so the last gait of the search is the one its last evaluation scores).
  bool in_gait_search() const { return gait_es_ && !gait_search_over_; }
  /// The gait search's try in progress or last run (0-based; GaitSearchConfig::tries).
  int gait_try() const { return gait_try_; }
  /// config().updates minus updates_done(), at least 0.
  int remaining_updates() const;
  /// Current mean parameters theta (in the gait search: the initial weights with the
  /// searched biases).
  const std::vector<double>& theta() const;
  /// Current perturbation scale of the stage the run is in.
  double sigma() const { return in_gait_search() ? gait_es_->sigma() : es_->sigma(); }
  /// Number of policy parameters.
  int parameter_count() const { return es_->dimension(); }
  /// Rollout threads in use.
  int threads() const { return threads_; }
  /// Training episodes so far (evaluation excluded), as in progress.csv.
  long episodes() const { return episodes_; }
  /// Simulation steps of the training episodes so far, as in progress.csv.
  long sim_steps() const { return sim_steps_; }
  /// Motion policy queries of the training episodes so far, as in progress.csv.
  long policy_queries() const { return policy_queries_; }
  /// In an MPI job, what the leader exchanged with the other ranks this session.
  const ClusterTraffic& cluster_traffic() const;
  /// Simulation steps of evaluation episodes (not in progress.csv's sim_steps).
  long eval_sim_steps() const { return eval_sim_steps_; }
  /// Times every episode from now on (RolloutTiming); changes no result. `recorder` (not
  /// owned; may be null) sees the state before every step, on the episodes' threads.
  void SetTiming(bool on, StateRecorder* recorder = nullptr);
  /// The episode times summed since SetTiming(true).
  const RolloutTiming& timing() const { return timing_; }
  /// Rows of progress.csv after the checkpoint that Resume dropped (to recompute them).
  size_t dropped_rows() const { return dropped_rows_; }
  /// Wall time spent in updates, summed across resumes (s).
  double wall_seconds() const { return wall_seconds_; }
  /// Highest evaluation return of theta so far; -infinity before the first evaluation.
  /// best.json holds the theta that scored it.
  double best_eval_return() const { return best_eval_return_; }
  /// The update after which theta scored best_eval_return() (0 before any evaluation).
  uint64_t best_eval_update() const { return best_eval_update_; }
  /// The parameters in best.json (empty before any evaluation).
  const std::vector<double>& best_theta() const { return best_theta_; }
  /// Path of a file in the run folder.
  std::string Path(const char* file) const { return folder_ + "/" + file; }

 private:
  Trainer() = default;

  // Builds world, policy structure, optimizer and workers from the folder's files.
  bool Open(const std::string& folder, const TrainConfig& config, std::string* error);
  bool LoadCheckpoint(std::string* error);
  bool TruncateProgress(std::string* error);
  bool SavePolicyFile(const char* file, const std::vector<double>& params, uint64_t update, double eval_return,
                      std::string* error) const;
  void WriteLearningCurve();
  // Runs one update's batch: the pending row's evaluation (if any, then moved to
  // `finished`) and the candidates' training episodes; fills `row` but its evaluation.
  bool RunOneUpdate(UpdateRow* row, std::optional<UpdateRow>* finished, std::string* error);
  // Appends the candidates' training episodes to the workers' jobs, drawn as update
  // `update`'s (0 first). `steps` 0: the training episode's length. `commands`: none (each episode's drawn), one
  // (every episode's), or one per episode index (each candidate's e-th episode has the e-th).
  // `min_phase` > 0: the episodes' min_phase guard (gait_search.min_phase).
  void AddCandidateJobs(const std::vector<std::vector<double>>& candidates, uint64_t update, int episodes, int steps,
                        bool fall_only, double min_phase, std::span<const CommandOverride> commands);
  // How a candidate's episode scores: its return (13), or (gait search) steps.
  enum class Score { kReturn, kStepsToFallAndTermination, kStepsToTermination };
  // Fills the row's statistics and fitness_ from the results from index `first` on.
  void ScoreCandidates(size_t first, int episodes, Score score, UpdateRow* row);
  // Appends the evaluation episodes of eval_theta_ to the workers' jobs; returns how many.
  // `gait_search`: they evaluate a gait-search row's gait, under gait_search.min_phase.
  size_t AddEvaluationJobs(bool gait_search);
  // Fills the row's evaluation fields from the results from index `first` on.
  void SumEvaluation(size_t first, UpdateRow* row);
  // SumEvaluation, then the gait search's bookkeeping and best.json.
  bool ScoreEvaluation(size_t first, UpdateRow* row, std::string* error);
  // Evaluates the pending row's theta on its own (before a checkpoint or a stop).
  bool FlushEvaluation(std::optional<UpdateRow>* finished, std::string* error);
  // Appends a finished row to progress.csv and train.log and reports it.
  bool EmitRow(UpdateRow& row, const ProgressCallback& progress, std::string* error);
  // The gait search's candidates as whole parameter vectors (theta0_ with their biases).
  void FillGaitCandidates(const std::vector<std::vector<double>>& biases);
  // The whole network's ES starts from `start`; `why` goes to the log.
  void StartFullSearch(std::vector<double> start, const std::string& why);
  // With keep = "best": best.json starts again from the gait the whole network's ES starts
  // from (update 0 and the initial network's return for theta0), so that it is never a gait
  // the search refused or left behind.
  bool RestartBest(const std::vector<double>& theta, uint64_t update, double eval_return, std::string* error);
  // The evaluation return the whole network's ES must beat to replace best.json after the
  // search: the search's own, or -inf when the search stepped under a guard of its own.
  double ReturnToBeatAfterSearch(double search_return) const;
  // The gait search's ES of try `k` (its own noise) from theta0_'s biases.
  std::unique_ptr<es::EvolutionStrategy> MakeGaitSearch(int k, std::string* error) const;
  // After a try's last update (its evaluation scored): the next try, or the whole
  // network's ES.
  bool EndGaitTry(std::string* error);

  std::string folder_;
  TrainConfig config_;
  std::string config_text_;
  std::string command_line_;
  robot::RobotAsset asset_;
  std::unique_ptr<sim::World> world_;
  rollout::StatePool pool_;
  policy::Policy structure_;
  std::unique_ptr<es::EvolutionStrategy> es_;
  // The gait search (null when gait_search.updates is 0): an ES over the output biases,
  // the last bias_count_ entries of the parameter vector, around theta0_.
  std::unique_ptr<es::EvolutionStrategy> gait_es_;
  std::vector<double> theta0_;
  size_t bias_offset_ = 0;
  std::vector<std::vector<double>> gait_candidates_;
  // A gait an evaluation scored: the whole parameter vector, and how many of the
  // evaluation episodes it walked to their end (UpdateRow::eval_walked; -1: not recorded,
  // a checkpoint from before it was counted).
  struct EvaluatedGait {
    uint64_t update = 0;
    double eval_return = -INFINITY;
    int walked = -1;
    std::vector<double> theta;
  };
  // Whether a try accepts `gait`: it walked at least gait_search.accept of the evaluation
  // episodes to their end, and its evaluation return beats the initial network's.
  bool Acceptable(const EvaluatedGait& gait) const;
  // The gait search's order (keep = "best"): acceptable gaits first, then the most
  // evaluation episodes walked to their end, then the highest evaluation return. Any gait
  // ranks above none.
  bool RanksAbove(const EvaluatedGait& a, const EvaluatedGait& b) const;
  // The evaluation of theta0_ a fresh run with a gait search starts with: its return is the
  // floor an accepted gait must beat (-inf: from a checkpoint written before it existed).
  void EvaluateInitialNetwork();
  int EpisodesToAccept() const;  // ceil(gait_search.accept x eval_episodes).
  std::string DescribeGait(const EvaluatedGait& gait) const;
  double initial_eval_return_ = -INFINITY;
  int gait_try_ = 0;
  bool gait_search_over_ = false;
  EvaluatedGait try_best_;   // The best-evaluated gait of the try in progress.
  EvaluatedGait gait_pick_;  // The gait the finished tries chose so far.
  mutable std::vector<double> gait_theta_;  // theta() during the gait search.
  int threads_ = 1;

  long episodes_ = 0;
  long sim_steps_ = 0;
  long policy_queries_ = 0;
  long eval_sim_steps_ = 0;
  RolloutTiming timing_;
  double wall_seconds_ = 0;
  double best_eval_return_ = -INFINITY;
  uint64_t best_eval_update_ = 0;
  std::vector<double> best_theta_;
  uint64_t checkpoint_update_ = 0;  // Update of the last checkpoint written or loaded.
  uint64_t progress_hash_ = 0;      // FNV-1a of progress.csv as written so far.
  std::string expected_progress_checksum_;  // What the loaded checkpoint recorded ("" if none).
  bool accept_edited_ = false;
  size_t dropped_rows_ = 0;         // Rows after the checkpoint that Resume dropped.
  bool plot_warned_ = false;
  std::string last_warning_;  // DiagnoseUpdate's last warning, logged once.
  // Updates at the start of a run that DiagnoseUpdate looks at.
  static constexpr uint64_t kDiagnosedUpdates = 10;

  // Per-update scratch, sized once: candidate fitness and the copy of theta evaluated.
  std::vector<double> fitness_;
  std::vector<double> eval_theta_;
  // The last update's row while its evaluation (of eval_theta_) waits for the next batch.
  std::optional<UpdateRow> pending_row_;

  // Declared last so its threads stop before the world and pool they read are destroyed.
  std::unique_ptr<RolloutWorkers> workers_;
  io::FileLock lock_;  // Held for the Trainer's life (LockRunFolder).

  // The second half of a start: the pool from the folder's robot copy, the trainer, and
  // checkpoint 0. Create runs it after writing the folder; Resume when that is all a
  // stopped run had. `note`, when not empty, goes to the log after the start line.
  static std::unique_ptr<Trainer> FinishStart(const std::string& folder, const TrainConfig& config,
                                              io::FileLock lock, const std::string& command_line,
                                              const std::string& log_prefix, const std::string& note,
                                              std::string* error);
};

}  // namespace cascade::train
