#include "cascade/eval/suites/slopes.h"

#include <fmt/core.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "cascade/eval/suites/checks.h"
#include "cascade/io/plot.h"

namespace cascade::eval {

namespace {

std::string SlopeLabel(double degrees) {
  if (degrees == 0) return "flat";
  return fmt::format("{} {:g} deg", degrees > 0 ? "up" : "down", std::abs(degrees));
}

std::string SlopeName(double degrees) {
  if (degrees == 0) return "slope_flat";
  return fmt::format("slope_{}_{:g}deg", degrees > 0 ? "up" : "down", std::abs(degrees));
}

}  // namespace

bool ValidateSlopeSuite(const SlopeSuiteOptions& o, std::string* error) {
  if (!suites::CheckDuration("slopes", "duration", o.duration, error) ||
      !suites::CheckCommand("slopes", o.vx, o.vy, o.command, error)) {
    return false;
  }
  if (o.degrees.empty()) {
    *error = "slopes: no angles";
    return false;
  }
  for (double d : o.degrees) {
    if (!(std::abs(d) < 45)) {
      *error = fmt::format("slopes: angles must be within (-45, 45) degrees (got {})", d);
      return false;
    }
  }
  return true;
}

std::vector<Scenario> SlopeSuiteScenarios(const SlopeSuiteOptions& o) {
  std::vector<Scenario> out;
  for (double d : o.degrees) {
    Scenario s = suites::Walk(SlopeName(d), "walk on " + SlopeLabel(d), o.vx, o.vy, o.command, o.duration);
    s.source = "suite:slopes";
    if (d != 0) {
      s.terrain.kind = sim::TerrainSpec::Kind::kSlope;
      s.terrain.slope_deg = d;
      s.terrain.slope_heading = CommandAt(s, 0).heading;  // Rises along the walking direction.
    }
    out.push_back(std::move(s));
  }
  return out;
}

SlopeSuiteResult CollectSlopeSuite(const SlopeSuiteOptions& o, const std::vector<EvalResult>& runs) {
  SlopeSuiteResult r;
  r.options = o;
  for (size_t i = 0; i < o.degrees.size(); ++i) {
    r.runs.push_back(suites::MakeTerrainRun(SlopeLabel(o.degrees[i]), o.degrees[i], runs.at(i)));
    if (r.runs.back().survived) ++r.survived;
  }
  // The steepest angle walked with every gentler listed angle (and flat) walked too.
  bool flat_failed = false;
  for (const TerrainRun& t : r.runs) flat_failed = flat_failed || (t.parameter == 0 && !t.survived);
  for (const int sign : {1, -1}) {
    std::vector<const TerrainRun*> side;
    for (const TerrainRun& t : r.runs) {
      if (t.parameter * sign > 0) side.push_back(&t);
    }
    std::sort(side.begin(), side.end(),
              [](const TerrainRun* a, const TerrainRun* b) { return std::abs(a->parameter) < std::abs(b->parameter); });
    double limit = 0;
    for (const TerrainRun* t : side) {
      if (flat_failed || !t->survived) break;
      limit = std::abs(t->parameter);
    }
    (sign > 0 ? r.max_up_deg : r.max_down_deg) = limit;
  }
  return r;
}

bool RunSlopeSuite(const robot::RobotAsset& robot, const policy::Policy& policy, const SlopeSuiteOptions& options,
                   const BatchOptions& batch, SlopeSuiteResult* out, std::string* error) {
  if (!ValidateSlopeSuite(options, error)) return false;
  std::vector<EvalResult> runs;
  if (!RunBatch(robot, policy, SlopeSuiteScenarios(options), batch, &runs, error)) return false;
  *out = CollectSlopeSuite(options, runs);
  return true;
}

// ---- The report's suite --------------------------------------------------------------------

SlopeSuite::SlopeSuite(const SuiteSettings& settings) : SuiteOf(settings) {
  options_.vx = settings.vx;
  if (settings.quick) {
    options_.degrees = {0, 5, 10, -5, -10};
    options_.duration = 6;
  }
}

std::string SlopeSuite::Plan() const { return fmt::format("{} slopes", options_.degrees.size()); }

std::string SlopeSuite::Glance() const {
  const SlopeSuiteResult& sl = result_;
  return fmt::format("{}/{} walked; every angle up to {:g} deg up and {:g} deg down", sl.survived, sl.runs.size(),
                     sl.max_up_deg, sl.max_down_deg);
}

nlohmann::ordered_json SlopeSuite::Json() const {
  const SlopeSuiteResult& sl = result_;
  return {{"folder", folder()},
          {"command", CommandJson(sl.options.vx, sl.options.vy, sl.options.command)},
          {"duration_s", sl.options.duration},
          {"survived", sl.survived},
          {"runs_total", sl.runs.size()},
          {"max_up_deg", sl.max_up_deg},
          {"max_down_deg", sl.max_down_deg},
          {"runs", suites::TerrainRunsJson(sl.runs, "degrees")}};
}

bool SlopeSuite::WriteFiles(const SuiteFolder& folder) const {
  const SlopeSuiteResult& sl = result_;
  if (!folder.Text("slopes.csv", suites::TerrainCsv(sl.runs, "degrees"))) return false;
  double lo = 0, hi = 0;
  for (double d : sl.options.degrees) {
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  std::string gp = PlotHeader("slopes (VI-B-3) from slopes.csv");
  gp += io::GnuplotPngTerminal(1200, 760);
  gp += "set output 'slopes.png.part'\n";
  gp += fmt::format(
      "set multiplot layout 2,1 title {} noenhanced\n",
      io::GnuplotQuote(fmt::format("{}: slopes at {}, {:g} s each: {}/{} walked; up to {:g} deg up, "
                                   "{:g} deg down",
                                   settings_.robot, CommandText(sl.options.vx, sl.options.vy, sl.options.command),
                                   sl.options.duration, sl.survived, sl.runs.size(), sl.max_up_deg, sl.max_down_deg)));
  gp += fmt::format(
      "set xrange [{}:{}]\nset xtics 1\nset key outside right top vertical\nset lmargin 10\n"
      "set rmargin 26\n",
      lo - 1, hi + 1);
  // Ranges from the data: gnuplot refuses to autoscale a plot with no defined point (runs
  // too short to track, or every one fell at once).
  double top = 0;
  for (const TerrainRun& t : sl.runs) {
    for (double e : {t.summary.vx_rmse, t.summary.vy_rmse}) {
      if (std::isfinite(e)) top = std::max(top, e);
    }
  }
  gp += fmt::format("set ylabel 'per-step rmse (m/s)'\nset yrange [0:{}]\nunset xlabel\n", top > 0 ? 1.1 * top : 1.0);
  gp += fmt::format(
      "plot 'slopes.csv' skip 1 using 1:($3 == 1 ? $6 : NaN) with points pt 7 ps 1.3 lc rgb '#2171b5' "
      "title 'v_x rmse, walked', \\\n"
      "     '' skip 1 using 1:($3 == 1 ? $7 : NaN) with points pt 5 ps 0.9 lc rgb '#6baed6' title 'v_y "
      "rmse, walked', \\\n"
      "     '' skip 1 using 1:($3 == 0 ? $6 : NaN) with points pt 2 ps 1.5 lw 2 lc rgb '{}' title "
      "'v_x rmse until the fall'\n",
      kPlotRed);
  gp += fmt::format("set ylabel 'time walked (s)'\nset yrange [0:{}]\n", sl.options.duration * 1.05);
  gp += "set xlabel 'slope (deg): positive uphill, negative downhill along the walking direction'\n";
  gp += fmt::format(
      "set style fill solid 0.8 noborder\nset boxwidth 0.7\n"
      "plot 'slopes.csv' skip 1 using 1:4:($3 == 1 ? 0x{} : 0x{}) with boxes lc rgb variable notitle, "
      "\\\n     NaN with boxes lc rgb '{}' title 'walked', NaN with boxes lc rgb '{}' title 'fell'\n",
      kPlotGreen + 1, kPlotRed + 1, kPlotGreen, kPlotRed);
  gp += "unset multiplot\n";
  return folder.Plot("plots.gp", gp, {"slopes.png"});
}

void SlopeSuite::Section(const SuiteFiles& files, Page* page) const {
  const SlopeSuiteResult& sl = result_;
  page->Note(
      fmt::format("The ground is a plane inclined along the walking direction (positive angles uphill, "
                  "negative downhill); the robot walks {} for {:g} s on each. The paper walks Digit on a "
                  "treadmill from 0 to 11 degrees. The controller is not told the slope: the swing foot "
                  "regulator estimates it from the stance foot. {}/{} walked; every listed angle up to {:g} deg "
                  "uphill and {:g} deg downhill was walked.",
                  Page::Escape(CommandText(sl.options.vx, sl.options.vy, sl.options.command)), sl.options.duration,
                  sl.survived, sl.runs.size(), sl.max_up_deg, sl.max_down_deg));
  suites::TerrainTable(sl.runs, "slope", page);
  page->Figures(files, {"per-step velocity errors (top) and time walked (bottom) on each slope"});
}

}  // namespace cascade::eval
