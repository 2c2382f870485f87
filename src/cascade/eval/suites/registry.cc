#include "cascade/eval/suites/registry.h"

#include "cascade/eval/suites/command_grid.h"
#include "cascade/eval/suites/learning_curve.h"
#include "cascade/eval/suites/limit_cycle.h"
#include "cascade/eval/suites/push_recovery.h"
#include "cascade/eval/suites/rough_terrain.h"
#include "cascade/eval/suites/slopes.h"
#include "cascade/eval/suites/speed_tracking.h"

namespace cascade::eval {

std::vector<std::unique_ptr<Suite>> ReportSuites(const SuiteSettings& settings) {
  std::vector<std::unique_ptr<Suite>> suites;
  suites.push_back(std::make_unique<SpeedTrackingSuite>(settings));
  suites.push_back(std::make_unique<LimitCycleSuite>(settings));
  suites.push_back(std::make_unique<PushRecoverySuite>(settings));
  suites.push_back(std::make_unique<SlopeSuite>(settings));
  suites.push_back(std::make_unique<RoughTerrainSuite>(settings));
  suites.push_back(std::make_unique<CommandGridSuite>(settings));
  suites.push_back(std::make_unique<LearningCurveSuite>(settings));
  return suites;
}

}  // namespace cascade::eval
