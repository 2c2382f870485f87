#include "cascade/eval/suites/rough_terrain.h"

#include <fmt/core.h>

#include <algorithm>
#include <iterator>
#include <nlohmann/json.hpp>

#include "cascade/eval/suites/checks.h"
#include "cascade/io/plot.h"

namespace cascade::eval {

namespace {

std::string RoughLabel(double amplitude) {
  return amplitude == 0 ? std::string("flat") : fmt::format("rough {:g} m", amplitude);
}

}  // namespace

bool ValidateRoughSuite(const RoughSuiteOptions& o, std::string* error) {
  if (!suites::CheckDuration("rough terrain", "duration", o.duration, error) ||
      !suites::CheckCommand("rough terrain", o.vx, o.vy, o.command, error)) {
    return false;
  }
  if (o.amplitudes.empty()) {
    *error = "rough terrain: no amplitudes";
    return false;
  }
  for (double a : o.amplitudes) {
    if (!(a >= 0 && a <= 0.5)) {
      *error = fmt::format("rough terrain: amplitudes must be in [0, 0.5] m (got {})", a);
      return false;
    }
  }
  if (!(o.wavelength >= 0.1 && o.wavelength <= 20)) {
    *error = fmt::format("rough terrain: wavelength must be in [0.1, 20] m (got {})", o.wavelength);
    return false;
  }
  return true;
}

std::vector<Scenario> RoughSuiteScenarios(const RoughSuiteOptions& o) {
  std::vector<Scenario> out;
  for (double a : o.amplitudes) {
    Scenario s = suites::Walk(a == 0 ? "rough_flat" : fmt::format("rough_{:g}m", a), "walk on " + RoughLabel(a), o.vx,
                              o.vy, o.command, o.duration);
    s.source = "suite:rough_terrain";
    if (a > 0) {
      s.terrain.kind = sim::TerrainSpec::Kind::kRough;
      s.terrain.amplitude = a;
      s.terrain.wavelength = o.wavelength;
      s.terrain.seed = o.seed;
    }
    out.push_back(std::move(s));
  }
  return out;
}

RoughSuiteResult CollectRoughSuite(const RoughSuiteOptions& o, const std::vector<EvalResult>& runs) {
  RoughSuiteResult r;
  r.options = o;
  for (size_t i = 0; i < o.amplitudes.size(); ++i) {
    r.runs.push_back(suites::MakeTerrainRun(RoughLabel(o.amplitudes[i]), o.amplitudes[i], runs.at(i)));
    if (r.runs.back().survived) ++r.survived;
  }
  return r;
}

bool RunRoughSuite(const robot::RobotAsset& robot, const policy::Policy& policy, const RoughSuiteOptions& options,
                   const BatchOptions& batch, RoughSuiteResult* out, std::string* error) {
  if (!ValidateRoughSuite(options, error)) return false;
  std::vector<EvalResult> runs;
  if (!RunBatch(robot, policy, RoughSuiteScenarios(options), batch, &runs, error)) return false;
  *out = CollectRoughSuite(options, runs);
  return true;
}

// ---- The report's suite --------------------------------------------------------------------

RoughTerrainSuite::RoughTerrainSuite(const SuiteSettings& settings) : SuiteOf(settings) {
  options_.vx = settings.vx;
  if (settings.quick) {
    options_.amplitudes = {0, 0.02, 0.05};
    options_.duration = 6;
  }
}

std::string RoughTerrainSuite::Plan() const { return fmt::format("{} rough terrains", options_.amplitudes.size()); }

std::string RoughTerrainSuite::Glance() const {
  std::string rough;
  for (const TerrainRun& t : result_.runs) {
    rough += fmt::format("{}{} {}", rough.empty() ? "" : "; ", t.label,
                         t.survived ? "v_x rmse " + Fixed(t.summary.vx_rmse, 3) + " m/s" : "fell");
  }
  return fmt::format("{}/{} walked: {}", result_.survived, result_.runs.size(), rough);
}

nlohmann::ordered_json RoughTerrainSuite::Json() const {
  const RoughSuiteResult& ro = result_;
  return {{"folder", folder()},
          {"command", CommandJson(ro.options.vx, ro.options.vy, ro.options.command)},
          {"duration_s", ro.options.duration},
          {"wavelength_m", ro.options.wavelength},
          {"seed", ro.options.seed},
          {"survived", ro.survived},
          {"runs_total", ro.runs.size()},
          {"runs", suites::TerrainRunsJson(ro.runs, "amplitude_m")}};
}

namespace {

std::string TerrainStepsCsv(const TerrainRun& t) {
  std::string out = "t,step,vx,vy,vx_cmd,vy_cmd,tracked\n";
  auto it = std::back_inserter(out);
  for (const StepSample& p : t.steps) {
    fmt::format_to(it, "{:.4f},{},{:.6g},{:.6g},{:.6g},{:.6g},{}\n", p.t, p.step, p.vx, p.vy, p.command.vx,
                   p.command.vy, p.tracked ? 1 : 0);
  }
  return out;
}

}  // namespace

bool RoughTerrainSuite::WriteFiles(const SuiteFolder& folder) const {
  const RoughSuiteResult& ro = result_;
  if (!folder.Text("rough_terrain.csv", suites::TerrainCsv(ro.runs, "amplitude_m"))) return false;
  for (size_t k = 0; k < ro.runs.size(); ++k) {
    if (!folder.Text(fmt::format("steps_{}.csv", k), TerrainStepsCsv(ro.runs[k]))) return false;
  }
  // Fig. 14: per-step average v_x against the command on each terrain.
  const size_t n = std::max<size_t>(1, ro.runs.size());
  std::string gp = PlotHeader("speed tracking on each rough terrain (Fig. 14) from steps_<k>.csv");
  gp += io::GnuplotPngTerminal(1200, static_cast<int>(80 + 210 * n));
  gp += "set output 'rough_terrain.png.part'\n";
  gp += fmt::format("set multiplot layout {},1 title {} noenhanced\n", n,
                    io::GnuplotQuote(fmt::format("{}: speed tracking on rough ground (wavelength {:g} m, seed {}), "
                                                 "{}/{} walked",
                                                 settings_.robot, ro.options.wavelength, ro.options.seed, ro.survived,
                                                 ro.runs.size())));
  gp += fmt::format(
      "set xrange [0:{}]\nset key outside right top vertical\nset lmargin 10\nset rmargin 26\n"
      "set ylabel 'v_x (m/s)'\n",
      ro.options.duration);
  for (size_t k = 0; k < ro.runs.size(); ++k) {
    const TerrainRun& t = ro.runs[k];
    // The range from the data, as gnuplot cannot autoscale an empty panel (an early fall).
    double lo = 0, hi = 0;
    for (const StepSample& p : t.steps) {
      for (double v : {p.vx, p.command.vx}) {
        if (std::isfinite(v)) {
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
      }
    }
    const double pad = std::max(0.05, 0.1 * (hi - lo));
    gp += fmt::format("set yrange [{}:{}]\n", lo - (lo < 0 ? pad : 0), hi + pad);
    gp += fmt::format("set title {} noenhanced\n",
                      io::GnuplotQuote(fmt::format("{}: v_x rmse {} m/s{}", t.label, Fixed(t.summary.vx_rmse, 3),
                                                   FallText(t.summary))));
    gp += k + 1 == ro.runs.size() ? "set xlabel 'time (s)'\n" : "unset xlabel\n";
    gp += fmt::format(
        "plot 'steps_{0}.csv' skip 1 using 1:5 with steps lw 2 lc rgb '#252525' title 'commanded', "
        "'steps_{0}.csv' skip 1 using 1:3 with linespoints pt 7 ps 0.5 lw 1.5 lc rgb '#2171b5' title "
        "'per-step average'\n",
        k);
  }
  gp += "unset multiplot\n";
  return folder.Plot("plots.gp", gp, {"rough_terrain.png"});
}

void RoughTerrainSuite::Section(const SuiteFiles& files, Page* page) const {
  const RoughSuiteResult& ro = result_;
  page->Note(
      fmt::format("The robot walks blind ({} for {:g} s) over a height field whose bumps reach the given "
                  "amplitude above and below the mean, about {:g} m apart (seed {}, the same bumps scaled). The "
                  "paper shows Digit tracking its speed on concrete, rubber, grass and pavement with one policy "
                  "and no terrain in training. {}/{} walked.",
                  Page::Escape(CommandText(ro.options.vx, ro.options.vy, ro.options.command)), ro.options.duration,
                  ro.options.wavelength, ro.options.seed, ro.survived, ro.runs.size()));
  suites::TerrainTable(ro.runs, "terrain", page);
  page->Figures(files, {"commanded and per-step average v_x on each terrain"});
}

}  // namespace cascade::eval
