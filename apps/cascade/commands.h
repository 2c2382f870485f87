// The CLI's subcommands. Each Register* adds one subcommand to the app; its callback
// returns the process exit code through `exit_code`.
#pragma once

#include <mujoco/mujoco.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "cascade/eval/evaluation.h"
#include "cascade/render/video_recorder.h"

namespace cascade::app {

/// Exit codes shared by all subcommands.
enum ExitCode { kOk = 0, kError = 1, kFailedCheck = 3, kUnstable = 4 };

void RegisterInfo(CLI::App& app, int* exit_code);
void RegisterStand(CLI::App& app, int* exit_code);
void RegisterPool(CLI::App& app, int* exit_code);
void RegisterBench(CLI::App& app, int* exit_code);
void RegisterRun(CLI::App& app, int* exit_code);
void RegisterPolicy(CLI::App& app, int* exit_code);
void RegisterTrain(CLI::App& app, int* exit_code);
void RegisterEval(CLI::App& app, int* exit_code);
void RegisterReport(CLI::App& app, int* exit_code);
void RegisterRender(CLI::App& app, int* exit_code);
void RegisterPlay(CLI::App& app, int* exit_code);
void RegisterRobot(CLI::App& app, int* exit_code);

/// The process's own command line, kept so a subcommand can re-run itself under xvfb-run.
void SetCommandLine(int argc, char** argv);
/// That command line as shell text (arguments quoted where needed), for run metadata.
std::string CommandLineText();
/// Ensures a display for offscreen rendering (re-executes under xvfb-run when there is none).
bool EnsureDisplayForVideo();

/// Opens an offscreen MP4 recording that follows `track_body`; prints the error and
/// returns null on failure.
std::unique_ptr<render::VideoRecorder> OpenVideo(const mjModel* model, const std::string& path,
                                                 const std::string& track_body);
/// The same, with the one-line error returned instead of printed.
std::unique_ptr<render::VideoRecorder> OpenVideo(const mjModel* model, const std::string& path,
                                                 const std::string& track_body, std::string* error);
/// Finishes a recording (atomically in place) and prints its path; prints the error and
/// returns false on failure.
bool FinishVideo(render::VideoRecorder* video);

/// Records a scenario run (eval::RunScenario's observer) from a camera that follows the
/// base, with the command, the measured per-step velocity and any push overlaid: the one
/// recording path behind `cascade eval --video` and `cascade render`. An empty
/// options.track_body means the robot's base body.
class VideoObserver : public rollout::Observer {
 public:
  /// `hint` is added to the error when the recording cannot start (what to do instead).
  explicit VideoObserver(render::VideoOptions options, std::string hint = "");
  bool OnStart(rollout::Rollout& run, std::string* error) override;
  void OnStep(rollout::Rollout& run) override;
  /// Null until OnStart() succeeded.
  render::VideoRecorder* video() { return video_.get(); }

 private:
  render::VideoOptions options_;
  std::string hint_;
  std::unique_ptr<render::VideoRecorder> video_;
};

/// A CLI check for a number: finite (NaN and infinities are refused, which CLI::Range lets
/// through) and in [lo, hi]; the message names the range.
CLI::Validator FiniteIn(double lo, double hi);

/// An output file written as "<path>.part" and renamed over <path> by Commit(): an error
/// or an exception on the way (a full disk) leaves any old <path> as it was and no .part.
class PartialFile {
 public:
  PartialFile() = default;
  ~PartialFile();
  PartialFile(const PartialFile&) = delete;
  PartialFile& operator=(const PartialFile&) = delete;
  bool Open(const std::string& path, std::string* error);
  std::FILE* get() const { return file_; }
  /// Flushes, closes and renames; on failure removes the .part and names the file.
  bool Commit(std::string* error);

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

/// Creates the output folder `out` of eval or report. An earlier run's output in it (its
/// `marker` file, e.g. summary.json) is replaced only with `force`; other files are left
/// alone. One-line error naming the folder and the way out.
bool PrepareOutputFolder(const std::string& out, const char* marker, bool force, std::string* error);

/// Removes `path` if an earlier run left it there (an output this run does not write, such
/// as a video recorded before, would otherwise pass for this run's); says so on stderr.
void RemoveStaleOutput(const std::string& path);

/// Prints "cascade: error: <message>" to stderr.
void PrintError(const std::string& message);

/// --robot and --no-robot-set, for a command that runs a policy.
void AddPolicyRobotOptions(CLI::App* cmd, std::string* robot, bool* no_robot_set);

/// Loads the robot for a policy: `robot_arg` when given; else the run folder's own copy
/// (robot.toml next to the policy, when it describes the policy's robot); else the policy's
/// robot by name. Unless `no_robot_set`, with the [robot_set] of the training config the
/// policy records (the robot.toml values it was trained with; a run folder's copy already
/// has them), said on stderr; asset->set has the values applied. Errors name the file (the
/// policy's, when it or its recorded config cannot be read).
bool LoadRobotForPolicy(const std::string& robot_arg, bool no_robot_set, const std::string& policy_path,
                        robot::RobotAsset* asset, std::string* error);

/// Loads the robot (LoadRobotForPolicy) and the policy, checked against it.
bool LoadRobotAndPolicy(const std::string& robot_arg, bool no_robot_set, const std::string& policy_path,
                        robot::RobotAsset* asset, policy::Policy* policy, std::string* error);

}  // namespace cascade::app
