#include "cascade/eval/suites/speed_tracking.h"

#include <fmt/core.h>

#include <nlohmann/json.hpp>

namespace cascade::eval {

bool SpeedTrackingScenario(const SpeedTrackingOptions& options, Scenario* out, std::string* error) {
  Scenario s;
  if (!FindScenario(options.scenario, &s, error)) return false;
  if (options.max_duration < 0 || !std::isfinite(options.max_duration)) {
    *error = fmt::format("speed tracking: max_duration must be >= 0 s (got {})", options.max_duration);
    return false;
  }
  if (options.max_duration > 0 && options.max_duration < s.duration) {
    s.duration = options.max_duration;
    std::erase_if(s.command, [&](const CommandKeyframe& k) { return k.t > s.duration; });
    std::erase_if(s.pushes, [&](const PushSpec& p) { return p.start + p.duration > s.duration; });
  }
  *out = std::move(s);
  return true;
}

SpeedTrackingResult CollectSpeedTracking(EvalResult run) {
  SpeedTrackingResult r;
  r.vx_rmse = run.summary.vx_rmse;
  r.vy_rmse = run.summary.vy_rmse;
  r.run = std::move(run);
  return r;
}

bool RunSpeedTracking(const robot::RobotAsset& robot, const policy::Policy& policy, const SpeedTrackingOptions& options,
                      const BatchOptions& batch, SpeedTrackingResult* out, std::string* error) {
  Scenario s;
  if (!SpeedTrackingScenario(options, &s, error)) return false;
  BatchOptions b = batch;
  b.keep_samples = true;
  std::vector<EvalResult> runs;
  if (!RunBatch(robot, policy, {s}, b, &runs, error)) return false;
  *out = CollectSpeedTracking(std::move(runs[0]));
  return true;
}

// ---- The report's suite --------------------------------------------------------------------

SpeedTrackingSuite::SpeedTrackingSuite(const SuiteSettings& settings) : SuiteOf(settings) {
  if (settings.quick) options_.max_duration = 12;
}

bool SpeedTrackingSuite::Prepare(std::string* error) { return SpeedTrackingScenario(options_, &scenario_, error); }

std::string SpeedTrackingSuite::Plan() const {
  return fmt::format("1 speed-tracking run ({:g} s)", scenario_.duration);
}

void SpeedTrackingSuite::Collect(std::vector<EvalResult> runs) {
  result_ = CollectSpeedTracking(std::move(runs.at(0)));
}

std::string SpeedTrackingSuite::Glance() const {
  return fmt::format("v_x rmse {} m/s, v_y rmse {} m/s{}", Fixed(result_.vx_rmse, 3), Fixed(result_.vy_rmse, 3),
                     FallText(result_.run.summary));
}

nlohmann::ordered_json SpeedTrackingSuite::Json() const {
  const Summary& s = result_.run.summary;
  return {{"folder", folder()},
          {"scenario", s.scenario},
          {"duration_s", s.duration_s},
          {"vx_rmse", JsonNumber(result_.vx_rmse)},
          {"vy_rmse", JsonNumber(result_.vy_rmse)},
          {"summary", SummaryJson(result_.run)}};
}

bool SpeedTrackingSuite::WriteFiles(const SuiteFolder& folder) const {
  if (!folder.Run(result_.run)) return false;
  if (folder.files().plot_error.empty()) folder.files().plots.push_back(folder.sub() + "/" + kVelocityPlot);  // Fig. 7.
  return true;
}

void SpeedTrackingSuite::Section(const SuiteFiles& files, Page* page) const {
  const Summary& s = result_.run.summary;
  page->Note(
      fmt::format("The robot follows the command profile <code>{}</code> ({}){}. The built-in profile makes fast "
                  "changes of v<sub>x</sub> and v<sub>y</sub> in the heading frame: forward, faster, in place, "
                  "backward, to the left, to the right and diagonally, each change a 0.5 s ramp. The paper "
                  "shows Cassie tracking such a profile without significant overshoot.",
                  Page::Escape(s.scenario), Page::Escape(result_.run.scenario.description),
                  options_.max_duration > 0 && options_.max_duration <= s.duration_s
                      ? fmt::format(", here cut to its first {:g} s", s.duration_s)
                      : ""));
  std::vector<std::string> rows;
  SummaryRows(s, &rows);
  page->Table({"quantity", "value"}, rows);
  page->Figures(files, {"commanded velocity (black), running average (light) and per-step average (blue) of v_x "
                        "and v_y"});
}

}  // namespace cascade::eval
