#include "cascade/eval/suites/terrain.h"

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "cascade/eval/suite.h"

namespace cascade::eval::suites {

TerrainRun MakeTerrainRun(const std::string& label, double parameter, const EvalResult& r) {
  TerrainRun t;
  t.label = label;
  t.parameter = parameter;
  t.survived = !r.summary.fell;
  t.summary = r.summary;
  t.steps = r.step_samples;
  return t;
}

std::string TerrainCsv(const std::vector<TerrainRun>& runs, const char* parameter) {
  std::string out =
      fmt::format("{},label,survived,time_survived_s,steps,vx_rmse,vy_rmse,yaw_rmse,distance_m\n", parameter);
  for (const TerrainRun& t : runs) {
    const Summary& s = t.summary;
    out += fmt::format("{:g},{},{},{:.6g},{},{:.5f},{:.5f},{:.5f},{:.4f}\n", t.parameter, t.label, t.survived ? 1 : 0,
                       s.time_survived_s, s.steps, s.vx_rmse, s.vy_rmse, s.yaw_rmse, s.distance_m);
  }
  return out;
}

nlohmann::ordered_json TerrainRunsJson(const std::vector<TerrainRun>& runs, const char* parameter) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const TerrainRun& t : runs) {
    nlohmann::ordered_json j = {{parameter, t.parameter}, {"label", t.label}, {"survived", t.survived}};
    const nlohmann::ordered_json numbers = SummaryNumbers(t.summary);
    for (auto it = numbers.begin(); it != numbers.end(); ++it) j[it.key()] = it.value();
    out.push_back(std::move(j));
  }
  return out;
}

void TerrainTable(const std::vector<TerrainRun>& runs, const char* parameter_header, Page* page) {
  std::vector<std::string> rows;
  for (const TerrainRun& t : runs) {
    const Summary& s = t.summary;
    rows.push_back(Page::Cell(t.label) + Page::SurvivedCell(t.survived) +
                   Page::NumberCell(fmt::format("{:.2f}", s.time_survived_s)) +
                   Page::NumberCell(std::to_string(s.steps)) + Page::NumberCell(Fixed(s.vx_rmse, 3)) +
                   Page::NumberCell(Fixed(s.vy_rmse, 3)) + Page::NumberCell(Fixed(s.yaw_rmse, 3)) +
                   Page::NumberCell(Fixed(s.distance_m, 2)));
  }
  page->Table({parameter_header, "result", "time walked (s)", "steps", "v_x rmse (m/s)", "v_y rmse (m/s)",
               "yaw rmse (rad)", "distance (m)"},
              rows);
}

}  // namespace cascade::eval::suites
