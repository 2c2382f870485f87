// What the terrain suites (slopes, rough terrain) share: one walk on one terrain, and its
// CSV, JSON and table forms.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "cascade/eval/evaluation.h"

namespace cascade::eval {

class Page;

/// One walk on one terrain.
struct TerrainRun {
  std::string label;     ///< e.g. "up 5 deg", "rough 0.02 m".
  double parameter = 0;  ///< Signed slope (deg; positive uphill) or rough amplitude (m).
  bool survived = false;
  Summary summary;
  std::vector<StepSample> steps;  ///< For the tracking plots.
};

namespace suites {

TerrainRun MakeTerrainRun(const std::string& label, double parameter, const EvalResult& run);
/// One row per run: `parameter` (the first column's name), label, survival and errors.
std::string TerrainCsv(const std::vector<TerrainRun>& runs, const char* parameter);
nlohmann::ordered_json TerrainRunsJson(const std::vector<TerrainRun>& runs, const char* parameter);
/// The runs as a table of the page, `parameter_header` heading the first column.
void TerrainTable(const std::vector<TerrainRun>& runs, const char* parameter_header, Page* page);

}  // namespace suites
}  // namespace cascade::eval
