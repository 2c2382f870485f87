// The command grid: every command (v_x, v_y) of a grid held constant on flat ground, each
// a fresh run from standing; which ones the robot walks within a tolerance.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "cascade/eval/batch.h"
#include "cascade/eval/suite.h"

namespace cascade::eval {

/// Every command (vx, vy) of a grid, each held constant on flat ground from standing.
struct CommandGridOptions {
  std::vector<double> vx = {-0.3, 0, 0.3, 0.5};  ///< m/s, heading frame; increasing.
  std::vector<double> vy = {-0.2, 0, 0.2};       ///< m/s, left positive; increasing.
  double duration = 20;                          ///< s per cell.
  /// A cell is within tolerance when every tracked per-step average lies within this of
  /// the command on both axes (m/s).
  double tolerance = 0.1;
};

/// The default grid of a planar robot (Rabbit: forward only, 0.1-0.9 m/s in training):
/// vx {0.2, 0.5, 0.8} x vy {0}.
CommandGridOptions PlanarCommandGrid();

/// One cell: one fresh run at one constant command. The errors are the run's Summary's
/// (the per-step averages after the tracking start against the command); NaN when no step
/// was tracked.
struct CommandCell {
  double vx = 0, vy = 0;  ///< The command (m/s).
  bool survived = false;  ///< Walked the whole duration.
  double time_survived_s = 0;
  long steps = 0;
  long tracked_steps = 0;                         ///< Per-step samples the errors are over.
  double vx_rmse = NAN, vy_rmse = NAN;            ///< m/s.
  double vx_max_error = NAN, vy_max_error = NAN;  ///< Largest |per-step average - command| (m/s).
  /// Survived, with at least one tracked step, and every one within the tolerance on both axes.
  bool within_tolerance = false;
  control::GaitStats gait;  ///< What ended the steps, step length, clearance, pelvis height.
};

struct CommandGridResult {
  CommandGridOptions options;
  std::vector<std::vector<CommandCell>> cells;  ///< [vx][vy], in option order.
  int cells_total = 0;
  int walked = 0;            ///< Cells survived.
  int within_tolerance = 0;  ///< Cells within tolerance.
  /// The largest vx or vy RMS error over the cells walked (m/s), and its cell's command;
  /// NaN when no walked cell has a tracked step.
  double worst_rmse = NAN;
  double worst_vx = NAN, worst_vy = NAN;
};

/// Checks the options (one line naming the field on failure).
bool ValidateCommandGrid(const CommandGridOptions& options, std::string* error);
/// One run per cell, vx-major: index i * vy.size() + j is (vx[i], vy[j]).
std::vector<Scenario> CommandGridScenarios(const CommandGridOptions& options);
/// `runs` as CommandGridScenarios ordered them.
CommandGridResult CollectCommandGrid(const CommandGridOptions& options, const std::vector<EvalResult>& runs);
bool RunCommandGrid(const robot::RobotAsset& robot, const policy::Policy& policy, const CommandGridOptions& options,
                    const BatchOptions& batch, CommandGridResult* out, std::string* error);

/// The report's suite: the default grid of 20 s cells (a planar robot's forward grid for
/// a planar robot, with a note saying so); 2 x 2 cells of 6 s when quick.
class CommandGridSuite : public SuiteOf<CommandGridOptions, CommandGridResult> {
 public:
  explicit CommandGridSuite(const SuiteSettings& settings);

  /// How the grid was chosen when not the default (e.g. a planar robot's grid), shown
  /// with it; empty: the default.
  std::string& note() { return note_; }
  const std::string& note() const { return note_; }

  std::string folder() const override { return "command_grid"; }
  std::string anchor() const override { return "grid"; }
  std::string title() const override { return "Command grid"; }
  bool Prepare(std::string* error) override { return ValidateCommandGrid(options_, error); }
  std::string Plan() const override;
  std::vector<Scenario> Scenarios() const override { return CommandGridScenarios(options_); }
  void Collect(std::vector<EvalResult> runs) override { result_ = CollectCommandGrid(options_, runs); }
  std::string Glance() const override;
  nlohmann::ordered_json Json() const override;
  bool WriteFiles(const SuiteFolder& folder) const override;
  void Section(const SuiteFiles& files, Page* page) const override;

 private:
  std::string note_;
};

}  // namespace cascade::eval
