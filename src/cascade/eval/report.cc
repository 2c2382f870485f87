#include "cascade/eval/report.h"

#include <fmt/core.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <nlohmann/json.hpp>

#include "cascade/io/files.h"
#include "cascade/io/html.h"
#include "cascade/io/plot.h"
#include "cascade/math/angle.h"
#include "cascade/parallel/worker_pool.h"

namespace cascade::eval {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

using math::kPi;

// The sub-folders of a report, one per suite.
constexpr const char* kSpeedFolder = "speed_tracking";
constexpr const char* kCycleFolder = "limit_cycle";
constexpr const char* kPushFolder = "push_recovery";
constexpr const char* kSlopesFolder = "slopes";
constexpr const char* kRoughFolder = "rough_terrain";
constexpr const char* kGridFolder = "command_grid";
constexpr const char* kCurveFolder = "learning_curve";

// Colours shared by the plots and the page.
constexpr const char* kGreen = "#31a354";
constexpr const char* kRed = "#de2d26";
constexpr const char* kGrey = "#969696";

// NaN (no tracked steps, no evaluation) is null in JSON and "n/a" on the page.
Json Number(double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); }

std::string Fixed(double x, int digits, const char* unit = "") {
  if (!std::isfinite(x)) return "n/a";
  return fmt::format("{:.{}f}{}{}", x, digits, *unit ? " " : "", unit);
}

bool MakeFolder(const std::string& folder, std::string* error) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec || !fs::is_directory(folder, ec)) {
    *error = folder + ": cannot create the folder (" + (ec ? ec.message() : std::string("not a folder")) + ")";
    return false;
  }
  return true;
}

std::string CommandText(double vx, double vy, const std::vector<CommandKeyframe>& command) {
  if (!command.empty()) return fmt::format("a command profile of {} keyframes", command.size());
  return vy == 0 ? fmt::format("v_x = {:g} m/s", vx) : fmt::format("v_x = {:g}, v_y = {:g} m/s", vx, vy);
}

std::string FallText(const Summary& s) { return s.fell ? fmt::format(", FELL at {:.2f} s", s.time_survived_s) : ""; }

// What one suite left in the report folder (paths relative to it).
struct SuiteFiles {
  std::vector<std::string> plots;  // PNGs to embed, in order.
  std::vector<std::string> files;  // Everything written.
  std::string plot_error;          // Why the plots are missing, if they are.
};

struct Writer {
  std::string dir;                     // The report folder.
  std::vector<std::string>* warnings;  // Plot problems.
  std::string* error;                  // A file that could not be written.

  bool Text(const std::string& sub, const std::string& name, const std::string& content, SuiteFiles* f) const {
    if (!io::WriteFileAtomically(dir + "/" + sub + "/" + name, content, error)) return false;
    f->files.push_back(sub + "/" + name);
    return true;
  }

  // Writes a gnuplot script into `sub` and draws its PNGs; a failed plot is a warning.
  bool Plot(const std::string& sub, const std::string& script_name, const std::string& script,
            const std::vector<std::string>& outputs, SuiteFiles* f) const {
    if (!Text(sub, script_name, script, f)) return false;
    std::string problem;
    if (io::RunGnuplot(dir + "/" + sub, script_name, outputs, &problem)) {
      for (const std::string& o : outputs) {
        f->plots.push_back(sub + "/" + o);
        f->files.push_back(sub + "/" + o);
      }
    } else {
      f->plot_error = problem;
      warnings->push_back("plots not drawn: " + problem);
    }
    return true;
  }
};

std::string PlotHeader(const std::string& what) {
  return "# Written by cascade report: " + what +
         ".\n# Redraw with: cd <this folder> && gnuplot <this file>  (then rename the .png.part files)\n"
         "set datafile separator ','\nset grid\n";
}

// ---- Suite folders -------------------------------------------------------------------------

// A full evaluation folder (evaluation.h) for a single run.
bool WriteRunFolder(const Writer& w, const char* sub, const EvalResult& run, SuiteFiles* f) {
  if (!WriteEvaluation(run, w.dir + "/" + sub, w.error)) return false;
  for (const char* file : {kSummaryFile, kTimeseriesFile, kStepsFile}) {
    f->files.push_back(std::string(sub) + "/" + file);
  }
  std::string problem;
  if (WritePlots(run, w.dir + "/" + sub, &problem)) {
    for (const char* file : {kPlotScriptFile, kVelocityPlot, kJointsPlot, kBasePlot}) {
      f->files.push_back(std::string(sub) + "/" + file);
    }
  } else {
    f->plot_error = problem;
    w.warnings->push_back("plots not drawn: " + problem);
  }
  return true;
}

bool WriteSpeedFolder(const Writer& w, const ReportResults& r, SuiteFiles* f) {
  if (!WriteRunFolder(w, kSpeedFolder, r.speed.run, f)) return false;
  if (f->plot_error.empty()) f->plots.push_back(std::string(kSpeedFolder) + "/" + kVelocityPlot);  // Fig. 7.
  return true;
}

std::string LimitCycleCsv(const LimitCycleResult& c) {
  std::string out = "t,stance";
  for (const std::string& j : c.run.joints) out += ",q_" + j + ",qd_" + j;
  out += "\n";
  auto it = std::back_inserter(out);
  for (const Sample& s : c.run.samples) {
    if (s.t < c.skip_s || s.qd.size() != s.q.size()) continue;
    fmt::format_to(it, "{:.4f},{}", s.t, s.stance == robot::kRight ? "R" : "L");
    for (size_t a = 0; a < s.q.size(); ++a) fmt::format_to(it, ",{:.5f},{:.4f}", s.q[a], s.qd[a]);
    out += '\n';
  }
  return out;
}

bool WriteCycleFolder(const Writer& w, const ReportResults& r, SuiteFiles* f) {
  const LimitCycleResult& c = r.cycle;
  if (!WriteRunFolder(w, kCycleFolder, c.run, f)) return false;
  if (!w.Text(kCycleFolder, "limit_cycle.csv", LimitCycleCsv(c), f)) return false;
  // Fig. 8: one (q, qdot) panel per actuated joint, coloured by time (light to dark), so
  // a converged orbit shows as one dark closed curve over the lighter start.
  const size_t n = c.run.joints.size();
  const size_t cols = std::min<size_t>(5, std::max<size_t>(1, n));
  const size_t rows = std::max<size_t>(1, (n + cols - 1) / cols);
  const Summary& s = c.run.summary;
  std::string gp = PlotHeader("limit cycles (Fig. 8) from limit_cycle.csv");
  gp += "set key off\nunset colorbox\nset palette defined (0 '#c6dbef', 1 '#08306b')\n";
  gp += fmt::format("set cbrange [{}:{}]\n", c.skip_s, std::max(c.skip_s + 1e-3, s.time_survived_s));
  gp += io::GnuplotPngTerminal(static_cast<int>(320 * cols), static_cast<int>(70 + 270 * rows));
  gp += "set output 'phase_portraits.png.part'\n";
  gp += "set xtics rotate by -35 font ',8'\nset ytics font ',8'\n";
  const std::string title = fmt::format("{}: joint limit cycles at {}, t = {:g} to {:g} s (light to dark){}", s.robot,
                                        CommandText(r.config.cycle.vx, r.config.cycle.vy, {}), c.skip_s,
                                        s.time_survived_s, FallText(s));
  gp += fmt::format("set multiplot layout {},{} title {} noenhanced\n", rows, cols, io::GnuplotQuote(title));
  gp += "set xlabel 'q (rad)'\nset ylabel 'qdot (rad/s)'\n";
  auto range = [](double lo, double hi) {
    if (!(std::isfinite(lo) && std::isfinite(hi))) return std::string("[-1:1]");  // No data: a fall before the skip.
    const double pad = std::max(1e-3, 0.05 * (hi - lo));
    return fmt::format("[{}:{}]", lo - pad, hi + pad);
  };
  for (size_t j = 0; j < n; ++j) {
    const JointCycle& jc = c.joints[j];
    gp += fmt::format("set xrange {}\nset yrange {}\n", range(jc.q_min, jc.q_max), range(jc.qd_min, jc.qd_max));
    gp += fmt::format("set title {} noenhanced\n", io::GnuplotQuote(c.run.joints[j]));
    // limit_cycle.csv's columns: t, stance, then q and qd of each joint.
    gp += fmt::format("plot 'limit_cycle.csv' skip 1 using {}:{}:1 with lines lw 1 lc palette\n", 3 + 2 * j, 4 + 2 * j);
  }
  gp += "unset multiplot\n";
  return w.Plot(kCycleFolder, "phase_portraits.gp", gp, {"phase_portraits.png"}, f);
}

std::string PushGridCsv(const PushSweepResult& p) {
  std::string out = "direction_index,magnitude_index,direction_deg,direction,magnitude_n,impulse_ns,survived,"
                    "fell_before_push,fall_after_push_s,vx_rmse,vy_rmse\n";
  auto it = std::back_inserter(out);
  for (size_t d = 0; d < p.cells.size(); ++d) {
    for (size_t m = 0; m < p.cells[d].size(); ++m) {
      const PushCell& c = p.cells[d][m];
      fmt::format_to(it, "{},{},{:g},{},{:g},{:g},{},{},{:.4f},{:.5f},{:.5f}\n", d, m, c.direction_deg,
                     DirectionName(c.direction_deg), c.magnitude_n, c.impulse_ns, c.survived ? 1 : 0,
                     c.fell_before_push ? 1 : 0, c.fall_after_push_s, c.vx_rmse, c.vy_rmse);
    }
  }
  return out;
}

std::string PushLimitsCsv(const PushSweepResult& p) {
  std::string out = "direction_deg,direction,max_survived_impulse_ns,robust_impulse_ns\n";
  for (size_t d = 0; d < p.directions_deg.size(); ++d) {
    out += fmt::format("{:g},{},{:g},{:g}\n", p.directions_deg[d], DirectionName(p.directions_deg[d]),
                       p.max_survived_impulse_ns[d], p.robust_impulse_ns[d]);
  }
  return out;
}

bool WritePushFolder(const Writer& w, const ReportResults& r, SuiteFiles* f) {
  const PushSweepResult& p = r.push;
  const PushSweepOptions& o = p.options;
  if (!w.Text(kPushFolder, "push_grid.csv", PushGridCsv(p), f) ||
      !w.Text(kPushFolder, "push_limits.csv", PushLimitsCsv(p), f)) {
    return false;
  }
  const size_t dirs = p.directions_deg.size(), mags = o.magnitudes.size();
  std::string gp = PlotHeader("push recovery (Figs. 11-12) from push_grid.csv and push_limits.csv");
  gp += io::GnuplotPngTerminal(1400, 640);
  gp += "set output 'push_recovery.png.part'\n";
  std::string title = fmt::format("{}: pushes of {:g} s on the {} while walking at {}, {}/{} survived",
                                  p.baseline.robot, o.push_duration, p.body, CommandText(o.vx, o.vy, {}), p.survived,
                                  p.cells_total);
  if (p.baseline.fell) title += fmt::format(" (the walk without a push FELL at {:.2f} s)", p.baseline.time_survived_s);
  gp += fmt::format("set multiplot layout 1,2 title {} noenhanced\n", io::GnuplotQuote(title));

  // Left: the grid, one cell per run.
  gp += fmt::format("set xrange [-0.5:{}]\nset yrange [-0.5:{}]\n", static_cast<double>(mags) - 0.5,
                    static_cast<double>(dirs) - 0.5);
  std::string xtics, ytics;
  for (size_t m = 0; m < mags; ++m) {
    xtics += fmt::format("{}'{:g}' {}", m ? ", " : "", o.magnitudes[m], m);
  }
  for (size_t d = 0; d < dirs; ++d) {
    ytics += fmt::format("{}{} {}", d ? ", " : "", io::GnuplotQuote(fmt::format("{} ({:g} deg)",
                                                                   DirectionName(p.directions_deg[d]),
                                                                   p.directions_deg[d])), d);
  }
  gp += fmt::format("set xtics ({})\nset ytics ({})\nunset grid\nset bmargin 7\n", xtics, ytics);
  gp += fmt::format("set xlabel 'force (N) for {:g} s; impulse = force x {:g} s'\n", o.push_duration, o.push_duration);
  gp += "set title 'survival: direction (heading frame) x force'\nset key outside bottom center horizontal\n";
  gp += fmt::format("cell(s, b) = (b != 0) ? 0x{} : ((s != 0) ? 0x{} : 0x{})\n", kGrey + 1, kGreen + 1, kRed + 1);
  gp += fmt::format("plot 'push_grid.csv' skip 1 using 2:1:(0.47):(0.47):(cell($7, $8)) with boxxyerror fs solid 1.0 "
                    "noborder lc rgb variable notitle, \\\n"
                    "     NaN with boxes fs solid lc rgb '{}' title 'survived', \\\n"
                    "     NaN with boxes fs solid lc rgb '{}' title 'fell', \\\n"
                    "     NaN with boxes fs solid lc rgb '{}' title 'fell before the push'\n",
                    kGreen, kRed, kGrey);

  // Right: the largest survived impulse per direction, seen from above with the robot
  // facing up (forward at the top, its left to the left).
  const double rmax = std::max(1e-3, o.magnitudes.back() * o.push_duration) * 1.05;
  gp += "$limits << EOD\n";
  for (size_t d = 0; d <= dirs; ++d) {
    const size_t k = d % dirs;  // The first direction again closes the curve.
    gp += fmt::format("{:g} {:g} {:g}\n", p.directions_deg[k] + (d == dirs ? 360 : 0), p.max_survived_impulse_ns[k],
                      p.robust_impulse_ns[k]);
  }
  gp += "EOD\n";
  gp += "set datafile separator whitespace\nunset xtics\nunset ytics\nunset xlabel\nunset border\n";
  gp += "set polar\nset angles degrees\nset theta top ccw\nset size ratio -1\nset grid polar 45\n";
  gp += fmt::format("set rrange [0:{0}]\nset xrange [-{1}:{1}]\nset yrange [-{1}:{1}]\nset border polar\n", rmax,
                    rmax * 1.3);
  for (size_t d = 0; d < dirs; ++d) {
    const double a = p.directions_deg[d] * kPi / 180;
    gp += fmt::format("set label {} {} at {:.4f},{:.4f} center\n", d + 1,
                      io::GnuplotQuote(DirectionName(p.directions_deg[d])), -1.18 * rmax * std::sin(a),
                      1.18 * rmax * std::cos(a));
  }
  gp += "set title 'largest impulse survived (N s)'\n";
  gp += fmt::format("plot $limits using 1:2 with linespoints lw 2 pt 7 lc rgb '#2171b5' title 'largest survived', \\\n"
                    "     $limits using 1:3 with linespoints lw 1.5 dt 2 pt 6 lc rgb '{}' title 'every smaller force "
                    "survived'\n",
                    kGreen);
  gp += "unset multiplot\n";
  return w.Plot(kPushFolder, "plots.gp", gp, {"push_recovery.png"}, f);
}

std::string TerrainCsv(const std::vector<TerrainRun>& runs, const char* parameter) {
  std::string out = fmt::format("{},label,survived,time_survived_s,steps,vx_rmse,vy_rmse,yaw_rmse,distance_m\n",
                                parameter);
  for (const TerrainRun& t : runs) {
    const Summary& s = t.summary;
    out += fmt::format("{:g},{},{},{:.6g},{},{:.5f},{:.5f},{:.5f},{:.4f}\n", t.parameter, t.label, t.survived ? 1 : 0,
                       s.time_survived_s, s.steps, s.vx_rmse, s.vy_rmse, s.yaw_rmse, s.distance_m);
  }
  return out;
}

std::string TerrainStepsCsv(const TerrainRun& t) {
  std::string out = "t,step,vx,vy,vx_cmd,vy_cmd,tracked\n";
  auto it = std::back_inserter(out);
  for (const StepSample& p : t.steps) {
    fmt::format_to(it, "{:.4f},{},{:.6g},{:.6g},{:.6g},{:.6g},{}\n", p.t, p.step, p.vx, p.vy, p.command.vx,
                   p.command.vy, p.tracked ? 1 : 0);
  }
  return out;
}

bool WriteSlopesFolder(const Writer& w, const ReportResults& r, SuiteFiles* f) {
  const SlopeSuiteResult& sl = r.slopes;
  if (!w.Text(kSlopesFolder, "slopes.csv", TerrainCsv(sl.runs, "degrees"), f)) return false;
  double lo = 0, hi = 0;
  for (double d : sl.options.degrees) {
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  std::string gp = PlotHeader("slopes (VI-B-3) from slopes.csv");
  gp += io::GnuplotPngTerminal(1200, 760);
  gp += "set output 'slopes.png.part'\n";
  gp += fmt::format("set multiplot layout 2,1 title {} noenhanced\n",
                    io::GnuplotQuote(fmt::format("{}: slopes at {}, {:g} s each: {}/{} walked; up to {:g} deg up, "
                                                 "{:g} deg down",
                                                 r.robot, CommandText(sl.options.vx, sl.options.vy, sl.options.command),
                                                 sl.options.duration, sl.survived, sl.runs.size(), sl.max_up_deg,
                                                 sl.max_down_deg)));
  gp += fmt::format("set xrange [{}:{}]\nset xtics 1\nset key outside right top vertical\nset lmargin 10\n"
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
  gp += fmt::format("plot 'slopes.csv' skip 1 using 1:($3 == 1 ? $6 : NaN) with points pt 7 ps 1.3 lc rgb '#2171b5' "
                    "title 'v_x rmse, walked', \\\n"
                    "     '' skip 1 using 1:($3 == 1 ? $7 : NaN) with points pt 5 ps 0.9 lc rgb '#6baed6' title 'v_y "
                    "rmse, walked', \\\n"
                    "     '' skip 1 using 1:($3 == 0 ? $6 : NaN) with points pt 2 ps 1.5 lw 2 lc rgb '{}' title "
                    "'v_x rmse until the fall'\n",
                    kRed);
  gp += fmt::format("set ylabel 'time walked (s)'\nset yrange [0:{}]\n", sl.options.duration * 1.05);
  gp += "set xlabel 'slope (deg): positive uphill, negative downhill along the walking direction'\n";
  gp += fmt::format("set style fill solid 0.8 noborder\nset boxwidth 0.7\n"
                    "plot 'slopes.csv' skip 1 using 1:4:($3 == 1 ? 0x{} : 0x{}) with boxes lc rgb variable notitle, "
                    "\\\n     NaN with boxes lc rgb '{}' title 'walked', NaN with boxes lc rgb '{}' title 'fell'\n",
                    kGreen + 1, kRed + 1, kGreen, kRed);
  gp += "unset multiplot\n";
  return w.Plot(kSlopesFolder, "plots.gp", gp, {"slopes.png"}, f);
}

bool WriteRoughFolder(const Writer& w, const ReportResults& r, SuiteFiles* f) {
  const RoughSuiteResult& ro = r.rough;
  if (!w.Text(kRoughFolder, "rough_terrain.csv", TerrainCsv(ro.runs, "amplitude_m"), f)) return false;
  for (size_t k = 0; k < ro.runs.size(); ++k) {
    if (!w.Text(kRoughFolder, fmt::format("steps_{}.csv", k), TerrainStepsCsv(ro.runs[k]), f)) return false;
  }
  // Fig. 14: per-step average v_x against the command on each terrain.
  const size_t n = std::max<size_t>(1, ro.runs.size());
  std::string gp = PlotHeader("speed tracking on each rough terrain (Fig. 14) from steps_<k>.csv");
  gp += io::GnuplotPngTerminal(1200, static_cast<int>(80 + 210 * n));
  gp += "set output 'rough_terrain.png.part'\n";
  gp += fmt::format("set multiplot layout {},1 title {} noenhanced\n", n,
                    io::GnuplotQuote(fmt::format("{}: speed tracking on rough ground (wavelength {:g} m, seed {}), "
                                                 "{}/{} walked",
                                                 r.robot, ro.options.wavelength, ro.options.seed, ro.survived,
                                                 ro.runs.size())));
  gp += fmt::format("set xrange [0:{}]\nset key outside right top vertical\nset lmargin 10\nset rmargin 26\n"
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
    gp += fmt::format("plot 'steps_{0}.csv' skip 1 using 1:5 with steps lw 2 lc rgb '#252525' title 'commanded', "
                      "'steps_{0}.csv' skip 1 using 1:3 with linespoints pt 7 ps 0.5 lw 1.5 lc rgb '#2171b5' title "
                      "'per-step average'\n",
                      k);
  }
  gp += "unset multiplot\n";
  return w.Plot(kRoughFolder, "plots.gp", gp, {"rough_terrain.png"}, f);
}

std::string GridCsv(const CommandGridResult& g) {
  std::string out = "vx_index,vy_index,vx,vy,survived,time_survived_s,steps,tracked_steps,vx_rmse,vy_rmse,"
                    "vx_max_error,vy_max_error,within_tolerance,steps_ended_by_guard,mean_step_s,"
                    "median_swing_clearance_m,mean_pelvis_height_m\n";
  auto it = std::back_inserter(out);
  for (size_t i = 0; i < g.cells.size(); ++i) {
    for (size_t k = 0; k < g.cells[i].size(); ++k) {
      const CommandCell& c = g.cells[i][k];
      fmt::format_to(it, "{},{},{:g},{:g},{},{:.6g},{},{},{:.5f},{:.5f},{:.5f},{:.5f},{},{:.4f},{:.4f},{:.4f},{:.4f}\n", i,
                     k, c.vx, c.vy, c.survived ? 1 : 0, c.time_survived_s, c.steps, c.tracked_steps, c.vx_rmse,
                     c.vy_rmse, c.vx_max_error, c.vy_max_error, c.within_tolerance ? 1 : 0, c.gait.GuardFraction(),
                     c.gait.mean_step_duration_s, c.gait.median_swing_clearance_m, c.gait.mean_pelvis_height_m);
    }
  }
  return out;
}

bool WriteGridFolder(const Writer& w, const ReportResults& r, SuiteFiles* f) {
  const CommandGridResult& g = r.grid;
  const CommandGridOptions& o = g.options;
  if (!w.Text(kGridFolder, "command_grid.csv", GridCsv(g), f)) return false;
  // A heat map per axis: cells coloured by the RMS error (green to red, yellow at the
  // tolerance), labelled with the RMS and the largest error, a thick border when within
  // the tolerance, grey when the run fell. A planar robot has no v_y panel.
  const int panels = r.planar ? 1 : 2;
  const size_t nx = o.vx.size(), ny = o.vy.size();
  double top = 0;
  for (const std::vector<CommandCell>& row : g.cells) {
    for (const CommandCell& c : row) {
      for (double e : {c.vx_rmse, c.vy_rmse}) {
        if (std::isfinite(e)) top = std::max(top, e);
      }
    }
  }
  const double cbmax = o.tolerance > 0 ? 2 * o.tolerance : (top > 0 ? 1.1 * top : 0.1);
  std::string gp = PlotHeader("the command grid from command_grid.csv");
  gp += io::GnuplotPngTerminal(std::max(480, 80 + panels * static_cast<int>(std::max<size_t>(3, ny) * 150 + 170)),
                               static_cast<int>(200 + 90 * std::max<size_t>(2, nx)));
  gp += "set output 'command_grid.png.part'\n";
  gp += fmt::format("set multiplot layout 1,{} title {} noenhanced\n", panels,
                    io::GnuplotQuote(fmt::format("{}: every command for {:g} s on flat ground: {}/{} walked, {}/{} "
                                                 "within +-{:g} m/s at every step",
                                                 r.robot, o.duration, g.walked, g.cells_total, g.within_tolerance,
                                                 g.cells_total, o.tolerance)));
  std::string xtics, ytics;
  for (size_t k = 0; k < ny; ++k) xtics += fmt::format("{}'{:g}' {}", k ? ", " : "", o.vy[k], k);
  for (size_t i = 0; i < nx; ++i) ytics += fmt::format("{}'{:g}' {}", i ? ", " : "", o.vx[i], i);
  gp += fmt::format("set xrange [-0.5:{}]\nset yrange [-0.5:{}]\nset xtics ({})\nset ytics ({})\nunset grid\n",
                    static_cast<double>(ny) - 0.5, static_cast<double>(nx) - 0.5, xtics, ytics);
  gp += "set xlabel 'commanded v_y (m/s, left positive)' noenhanced\nset ylabel 'commanded v_x (m/s)' noenhanced\n";
  gp += fmt::format("set cbrange [0:{}]\nset palette defined (0 '{}', 0.5 '#fee08b', 1 '{}')\n", cbmax, kGreen, kRed);
  gp += "set cblabel 'rms error (m/s)'\nset bmargin 7\nset key outside bottom center horizontal\n";
  // command_grid.csv's columns: 1 vx_index, 2 vy_index, 5 survived, 6 time, 9-10 rmse,
  // 11-12 max error, 13 within tolerance. An rmse of nan (no tracked step) is x != x.
  for (int p = 0; p < panels; ++p) {
    const int rmse = 9 + p, max = 11 + p;
    const char* axis = p == 0 ? "v_x" : "v_y";
    gp += fmt::format("set title '{} rms error of the per-step average (largest error below)' noenhanced\n", axis);
    gp += fmt::format(
        "plot 'command_grid.csv' skip 1 using 2:1:(0.48):(0.48):($5 == 1 ? ${0} : NaN) with boxxyerror fs solid 1.0 "
        "noborder lc palette notitle, \\\n"
        "     '' skip 1 using 2:1:($5 == 0 ? 0.48 : NaN):(0.48) with boxxyerror fs solid 1.0 noborder lc rgb '{2}' "
        "title 'fell', \\\n"
        "     '' skip 1 using 2:1:($13 == 1 ? 0.45 : NaN):(0.45) with boxxyerror lw 3 lc rgb '#000000' fs empty "
        "title 'within +-{3:g} m/s at every step', \\\n"
        "     '' skip 1 using 2:1:($5 == 0 ? sprintf('fell at %.1f s', $6) : ${0} == ${0} ? "
        "sprintf(\"%.3f\\nmax %.3f\", ${0}, ${1}) : 'no step after 2 s') with labels font ',11' notitle\n",
        rmse, max, kGrey, o.tolerance);
  }
  gp += "unset multiplot\n";
  return w.Plot(kGridFolder, "plots.gp", gp, {"command_grid.png"}, f);
}

std::string CurveCsv(const LearningCurve& c) {
  std::string out = "update,wall_minutes,episodes,return_mean,return_max,return_min,eval_return\n";
  auto it = std::back_inserter(out);
  for (size_t i = 0; i < c.update.size(); ++i) {
    fmt::format_to(it, "{:g},{:.4f},{:g},{:.6g},{:.6g},{:.6g},{:.6g}\n", c.update[i], c.wall_seconds[i] / 60,
                   c.episodes[i], c.return_mean[i], c.return_max[i], c.return_min[i], c.eval_return[i]);
  }
  return out;
}

bool WriteCurveFolder(const Writer& w, const ReportResults& r, SuiteFiles* f) {
  if (!w.Text(kCurveFolder, "learning_curve.csv", CurveCsv(r.curve), f)) return false;
  // Fig. 6: return against updates and against wall time, side by side.
  std::string gp = PlotHeader("the learning curve (Fig. 6) from learning_curve.csv");
  gp += io::GnuplotPngTerminal(1400, 520);
  gp += "set output 'learning_curve.png.part'\n";
  gp += fmt::format("set multiplot layout 1,2 title {} noenhanced\n",
                    io::GnuplotQuote(fmt::format("{}: Evolution Strategies training, {}", r.robot,
                                                 fs::path(r.curve.path).filename().string())));
  gp += "set key top left\nset ylabel 'return'\nset style fill transparent solid 0.25 noborder\n";
  // Rows without an evaluation (eval_every > 1) hold nan: skipped, so the evaluation line
  // stays joined instead of breaking at every other point.
  gp += "set datafile missing 'nan'\n";
  for (const auto& [x, label] : {std::pair<int, const char*>{1, "update"}, {2, "wall time (min)"}}) {
    gp += fmt::format("set xlabel '{}'\n", label);
    gp += fmt::format("plot 'learning_curve.csv' skip 1 using {0}:6:5 with filledcurves lc rgb '#9ecae1' title "
                      "'candidates min-max', \\\n"
                      "     '' skip 1 using {0}:4 with lines lw 1.5 lc rgb '#2171b5' title 'candidates mean', \\\n"
                      "     '' skip 1 using {0}:7 with lines lw 2 lc rgb '#d94801' title 'evaluation return'\n",
                      x);
  }
  gp += "unset multiplot\n";
  return w.Plot(kCurveFolder, "plots.gp", gp, {"learning_curve.png"}, f);
}

// ---- JSON --------------------------------------------------------------------------------

Json SummaryNumbers(const Summary& s) {
  return {{"fell", s.fell},
          {"time_survived_s", s.time_survived_s},
          {"steps", s.steps},
          {"vx_rmse", Number(s.vx_rmse)},
          {"vy_rmse", Number(s.vy_rmse)},
          {"yaw_rmse", Number(s.yaw_rmse)},
          {"distance_m", s.distance_m},
          {"terrain", s.terrain}};
}

Json CommandJson(double vx, double vy, const std::vector<CommandKeyframe>& command) {
  if (command.empty()) return {{"vx", vx}, {"vy", vy}};
  Json keys = Json::array();
  for (const CommandKeyframe& k : command) {
    keys.push_back({{"t", k.t}, {"vx", k.vx}, {"vy", k.vy}, {"heading", k.heading}});
  }
  return {{"keyframes", keys}};
}

Json TerrainRunsJson(const std::vector<TerrainRun>& runs, const char* parameter) {
  Json out = Json::array();
  for (const TerrainRun& t : runs) {
    Json j = {{parameter, t.parameter}, {"label", t.label}, {"survived", t.survived}};
    const Json numbers = SummaryNumbers(t.summary);
    for (auto it = numbers.begin(); it != numbers.end(); ++it) j[it.key()] = it.value();
    out.push_back(std::move(j));
  }
  return out;
}

// ---- HTML --------------------------------------------------------------------------------

constexpr const char* kStyle = R"(
body { font-family: -apple-system, "Segoe UI", Roboto, Helvetica, Arial, sans-serif; color: #222; max-width: 1180px;
       margin: 2em auto; padding: 0 1.5em; line-height: 1.45; }
h1 { font-size: 1.7em; margin-bottom: 0.2em; }
h2 { border-bottom: 2px solid #ddd; padding-bottom: 0.2em; margin-top: 2.2em; }
.sub { color: #555; margin-top: 0; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.95em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; }
th { background: #f3f3f3; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
td.ok { background: #c7e9c0; text-align: center; }
td.fell { background: #fcbba1; text-align: center; }
td.na { background: #e0e0e0; text-align: center; }
td.off { background: #fdd49e; text-align: center; }
.note { background: #f7f9fc; border-left: 4px solid #6baed6; padding: 0.5em 0.9em; margin: 0.8em 0; }
.warn { background: #fff5eb; border-left: 4px solid #fd8d3c; padding: 0.5em 0.9em; }
figure { margin: 1em 0; }
figure img, video { max-width: 100%; border: 1px solid #ddd; }
figcaption { color: #555; font-size: 0.9em; }
nav ol { columns: 2; }
code { background: #f3f3f3; padding: 0 0.2em; }
footer { margin-top: 3em; color: #777; font-size: 0.85em; border-top: 1px solid #ddd; padding-top: 0.6em; }
)";

std::string Esc(const std::string& s) { return io::HtmlEscape(s); }

struct Html {
  std::string text;
  const std::string& dir;

  void Add(const std::string& s) { text += s; }
  void Note(const std::string& html) { text += "<div class=\"note\">" + html + "</div>\n"; }
  void Warn(const std::string& plain) { text += "<p class=\"warn\">" + Esc(plain) + "</p>\n"; }

  // A table: the header row, then rows of already-escaped cells ("<td...>" included).
  void Table(const std::vector<std::string>& header, const std::vector<std::string>& rows) {
    text += "<table>\n<tr>";
    for (const std::string& h : header) text += "<th>" + Esc(h) + "</th>";
    text += "</tr>\n";
    for (const std::string& r : rows) text += "<tr>" + r + "</tr>\n";
    text += "</table>\n";
  }

  // An embedded PNG, or a warning when the plot is missing.
  void Figure(const std::string& relative, const std::string& caption) {
    std::string bytes, problem;
    if (!io::ReadFile(dir + "/" + relative, &bytes, &problem)) {
      Warn("plot missing: " + problem);
      return;
    }
    text += fmt::format("<figure><img alt=\"{0}\" src=\"{1}\"><figcaption>{2} (<code>{0}</code>)</figcaption>"
                        "</figure>\n",
                        Esc(relative), io::DataUri("image/png", bytes), Esc(caption));
  }

  void Figures(const SuiteFiles& f, const std::vector<std::string>& captions) {
    if (!f.plot_error.empty()) Warn("plots not drawn: " + f.plot_error);
    for (size_t i = 0; i < f.plots.size(); ++i) Figure(f.plots[i], i < captions.size() ? captions[i] : "");
  }
};

std::string Td(const std::string& plain) { return "<td>" + Esc(plain) + "</td>"; }
std::string TdNum(const std::string& plain) { return "<td class=\"num\">" + Esc(plain) + "</td>"; }
std::string TdSurvived(bool survived) {
  return survived ? "<td class=\"ok\">walked</td>" : "<td class=\"fell\">fell</td>";
}

void SummaryRows(const Summary& s, std::vector<std::string>* rows) {
  rows->push_back(Td("walked") + Td(s.fell ? fmt::format("no: fell at {:.2f} s of {:g} s", s.time_survived_s,
                                                         s.duration_s)
                                           : fmt::format("{:g} s, all of it", s.time_survived_s)));
  rows->push_back(Td("steps (mean duration)") + TdNum(fmt::format("{} ({})", s.steps, Fixed(s.mean_step_duration_s, 3,
                                                                                               "s"))));
  rows->push_back(Td("v_x rmse (per-step average, after 2 s)") + TdNum(Fixed(s.vx_rmse, 3, "m/s")));
  rows->push_back(Td("v_y rmse") + TdNum(Fixed(s.vy_rmse, 3, "m/s")));
  rows->push_back(Td("yaw rmse") + TdNum(Fixed(s.yaw_rmse, 3, "rad")));
  rows->push_back(Td("largest v_x, v_y error") + TdNum(Fixed(s.vx_max_error, 3, "m/s") + ", " +
                                                      Fixed(s.vy_max_error, 3, "m/s")));
  rows->push_back(Td("distance from the start") + TdNum(Fixed(s.distance_m, 2, "m")));
}

void TerrainTable(Html* h, const std::vector<TerrainRun>& runs, const char* parameter_header) {
  std::vector<std::string> rows;
  for (const TerrainRun& t : runs) {
    const Summary& s = t.summary;
    rows.push_back(Td(t.label) + TdSurvived(t.survived) + TdNum(fmt::format("{:.2f}", s.time_survived_s)) +
                   TdNum(std::to_string(s.steps)) + TdNum(Fixed(s.vx_rmse, 3)) + TdNum(Fixed(s.vy_rmse, 3)) +
                   TdNum(Fixed(s.yaw_rmse, 3)) + TdNum(Fixed(s.distance_m, 2)));
  }
  h->Table({parameter_header, "result", "time walked (s)", "steps", "v_x rmse (m/s)", "v_y rmse (m/s)",
            "yaw rmse (rad)", "distance (m)"},
           rows);
}

double MinOf(const std::vector<double>& v) { return v.empty() ? NAN : *std::min_element(v.begin(), v.end()); }
double MaxOf(const std::vector<double>& v) { return v.empty() ? NAN : *std::max_element(v.begin(), v.end()); }

double WorstSectionSpread(const LimitCycleResult& c) {
  double worst = NAN;
  for (const JointCycle& j : c.joints) {
    if (std::isfinite(j.section_q_std) && !(j.section_q_std <= worst)) worst = j.section_q_std;
  }
  return worst;
}

struct AllFiles {
  SuiteFiles speed, cycle, push, slopes, rough, grid, curve;
};

std::string ReportHtml(const ReportResults& r, const ReportExtras& extras, const AllFiles& files,
                       const std::string& dir, std::vector<std::string>* warnings) {
  const ReportConfig& c = r.config;
  Html h{"", dir};
  const std::string robot = r.robot;
  h.Add("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
  h.Add("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
  h.Add(fmt::format("<title>cascade report: {} ({})</title>\n", Esc(robot), Esc(c.policy_path)));
  h.Add(std::string("<style>") + kStyle + "</style>\n</head>\n<body>\n");
  h.Add(fmt::format("<h1>Evaluation report: {}</h1>\n", Esc(robot)));
  h.Add(fmt::format("<p class=\"sub\">policy <code>{}</code> &middot; {} &middot; the experiments of Section VI of "
                    "Castillo et al., <i>Reinforcement Learning based Cascade Motion Policy Design for Robust 3D "
                    "Bipedal Locomotion</i></p>\n",
                    Esc(c.policy_path), c.quick ? "quick report (shrunk sweeps, short runs)" : "full report"));

  // At a glance.
  const PushSweepResult& p = r.push;
  std::vector<std::string> glance;
  glance.push_back(Td("Speed tracking (Fig. 7)") +
                   Td(fmt::format("v_x rmse {} m/s, v_y rmse {} m/s{}", Fixed(r.speed.vx_rmse, 3),
                                  Fixed(r.speed.vy_rmse, 3), FallText(r.speed.run.summary))));
  glance.push_back(Td("Limit cycles (Fig. 8)") +
                   Td(fmt::format("{:g} s at {}{}; largest Poincare spread of q {} rad", c.cycle.duration,
                                  CommandText(c.cycle.vx, c.cycle.vy, {}), FallText(r.cycle.run.summary),
                                  Fixed(WorstSectionSpread(r.cycle), 4))));
  glance.push_back(Td("Push recovery (Figs. 11-12)") +
                   Td(fmt::format("{}/{} pushes survived; largest impulse survived {}-{} N s over the {} directions{}",
                                  p.survived, p.cells_total, Fixed(MinOf(p.max_survived_impulse_ns), 1),
                                  Fixed(MaxOf(p.max_survived_impulse_ns), 1), p.directions_deg.size(),
                                  p.baseline.fell ? " (the walk without a push fell)" : "")));
  glance.push_back(Td("Slopes (VI-B-3)") +
                   Td(fmt::format("{}/{} walked; every angle up to {:g} deg up and {:g} deg down", r.slopes.survived,
                                  r.slopes.runs.size(), r.slopes.max_up_deg, r.slopes.max_down_deg)));
  std::string rough;
  for (const TerrainRun& t : r.rough.runs) {
    rough += fmt::format("{}{} {}", rough.empty() ? "" : "; ", t.label,
                         t.survived ? "v_x rmse " + Fixed(t.summary.vx_rmse, 3) + " m/s" : "fell");
  }
  glance.push_back(Td("Rough terrain (Fig. 14)") +
                   Td(fmt::format("{}/{} walked: {}", r.rough.survived, r.rough.runs.size(), rough)));
  const CommandGridResult& g = r.grid;
  glance.push_back(Td("Command grid") +
                   Td(fmt::format("{}/{} commands walked {:g} s, {}/{} within {:g} m/s at every step; worst rms {} "
                                  "m/s{}",
                                  g.walked, g.cells_total, g.options.duration, g.within_tolerance, g.cells_total,
                                  g.options.tolerance, Fixed(g.worst_rmse, 3),
                                  std::isfinite(g.worst_rmse)
                                      ? " (at " + CommandText(g.worst_vx, g.worst_vy, {}) + ")"
                                      : std::string())));
  if (r.have_curve) {
    const LearningCurveSummary s = SummarizeLearningCurve(r.curve);
    glance.push_back(Td("Learning curve (Fig. 6)") +
                     Td(fmt::format("{} updates, {:.3g} simulation steps, {:.1f} min; best evaluation return {} "
                                    "(update {:g})",
                                    s.updates, s.sim_steps, s.wall_seconds / 60, Fixed(s.best_eval_return, 1),
                                    s.best_eval_update)));
  } else {
    glance.push_back(Td("Learning curve (Fig. 6)") + Td("skipped: " + r.curve_note));
  }
  h.Add("<h2 id=\"glance\">At a glance</h2>\n");
  h.Table({"experiment", "result"}, glance);

  h.Add("<nav><h2 id=\"contents\">Contents</h2><ol>\n");
  for (const auto& [id, name] : std::vector<std::pair<const char*, const char*>>{
           {"video", "Walking video"},
           {"speed", "Speed tracking (Fig. 7)"},
           {"cycle", "Limit cycles (Fig. 8)"},
           {"push", "Push recovery (Figs. 11-12)"},
           {"slopes", "Slopes (VI-B-3)"},
           {"rough", "Rough terrain (Fig. 14)"},
           {"grid", "Command grid"},
           {"curve", "Learning curve (Fig. 6)"},
           {"files", "Files"}}) {
    h.Add(fmt::format("<li><a href=\"#{}\">{}</a></li>\n", id, name));
  }
  h.Add("</ol></nav>\n");
  h.Note("Every run starts from the robot's standing keyframe on flat ground at the origin unless the terrain says "
         "otherwise. The <b>per-step average velocity</b> is the pelvis velocity averaged over one walking step "
         "in the heading (yaw) frame, read at each stance switch; tracking errors compare it with the command at "
         "that moment and count from 2 s on. A run <b>falls</b> when the base drops below 0.75 of the robot's "
         "termination height above the ground, |roll| or |pitch| exceeds 1 rad, or the simulation goes unstable; "
         "it then ends. Everything here is deterministic: the same policy and options give the same numbers.");

  // The video.
  h.Add("<h2 id=\"video\">Walking video</h2>\n");
  std::string video, problem;
  if (!extras.video_path.empty() && io::ReadFile(extras.video_path, &video, &problem)) {
    h.Add(fmt::format("<video controls loop muted playsinline width=\"960\"><source type=\"video/mp4\" src=\"{}\">"
                      "Your browser cannot play embedded MP4 video; open <code>{}</code>.</video>\n",
                      io::DataUri("video/mp4", video), kWalkVideo));
    h.Add(fmt::format("<p class=\"sub\">The limit-cycle walk below: {} for {:g} s on flat ground, the camera "
                      "following the base (also <code>{}</code>).</p>\n",
                      Esc(CommandText(c.cycle.vx, c.cycle.vy, {})), c.cycle.duration, kWalkVideo));
  } else {
    const std::string why = !problem.empty() ? problem : extras.video_note.empty() ? "not recorded" : extras.video_note;
    h.Warn("no video: " + why);
    if (!problem.empty()) warnings->push_back("video not embedded: " + problem);
  }

  // Speed tracking.
  {
    const Summary& s = r.speed.run.summary;
    h.Add("<h2 id=\"speed\">Speed tracking (Fig. 7)</h2>\n");
    h.Note(fmt::format("The robot follows the command profile <code>{}</code> ({}){}. The built-in profile makes fast "
                       "changes of v<sub>x</sub> and v<sub>y</sub> in the heading frame: forward, faster, in place, "
                       "backward, to the left, to the right and diagonally, each change a 0.5 s ramp. The paper shows "
                       "Cassie tracking such a profile without significant overshoot.",
                       Esc(s.scenario), Esc(r.speed.run.scenario.description),
                       c.speed.max_duration > 0 && c.speed.max_duration <= s.duration_s
                           ? fmt::format(", here cut to its first {:g} s", s.duration_s)
                           : ""));
    std::vector<std::string> rows;
    SummaryRows(s, &rows);
    h.Table({"quantity", "value"}, rows);
    h.Figures(files.speed, {"commanded velocity (black), running average (light) and per-step average (blue) of v_x "
                            "and v_y"});
  }

  // Limit cycles.
  {
    const LimitCycleResult& cy = r.cycle;
    h.Add("<h2 id=\"cycle\">Limit cycles (Fig. 8)</h2>\n");
    h.Note(fmt::format("Walking at a constant command ({}, {:g} s), a stable gait makes every actuated joint trace a "
                       "closed orbit in the (q, q&#775;) plane; the paper reads the convergence of the orbits as "
                       "stability and the left/right likeness as the symmetry the policy enforces. The first {:g} s "
                       "(the start from standing) are left out. The <b>Poincar&eacute; spread</b> is the standard "
                       "deviation of q and q&#775; in the middle of each of the {} right-stance steps after that: "
                       "near zero for a converged cycle.",
                       Esc(CommandText(c.cycle.vx, c.cycle.vy, {})), c.cycle.duration, cy.skip_s,
                       cy.section_crossings));
    std::vector<std::string> rows;
    SummaryRows(cy.run.summary, &rows);
    h.Table({"quantity", "value"}, rows);
    std::vector<std::string> joints;
    for (const JointCycle& j : cy.joints) {
      joints.push_back(Td(j.joint) + TdNum(Fixed(j.q_min, 3) + " .. " + Fixed(j.q_max, 3)) +
                       TdNum(Fixed(j.qd_min, 2) + " .. " + Fixed(j.qd_max, 2)) + TdNum(Fixed(j.section_q_std, 4)) +
                       TdNum(Fixed(j.section_qd_std, 3)));
    }
    h.Table({"joint", "q range (rad)", "qdot range (rad/s)", "spread of q (rad)", "spread of qdot (rad/s)"}, joints);
    h.Figures(files.cycle, {"phase portraits of every actuated joint, coloured by time"});
  }

  // Pushes.
  {
    const PushSweepOptions& o = p.options;
    h.Add("<h2 id=\"push\">Push recovery (Figs. 11-12)</h2>\n");
    h.Note(fmt::format("While walking at {}, after {:g} s a horizontal force acts on the {} for {:g} s, in one of {} "
                       "directions of the robot's heading frame at that moment (0 deg forward, 90 deg to its left) "
                       "and one of {} magnitudes; each cell is a fresh run, pushed at the same moment of the gait. A "
                       "push is <b>survived</b> when the robot does not fall in the {:g} s after it ends. The paper "
                       "pushes Digit backward and forward while walking and shows it recover its speed and limit "
                       "cycle. Impulse = force &times; duration.",
                       Esc(CommandText(o.vx, o.vy, {})), o.settle, Esc(p.body),
                       o.push_duration, o.directions, o.magnitudes.size(), o.observe));
    if (r.planar) {
      h.Warn(r.robot + " is planar: the part of a push across its plane does nothing, so the sideways directions "
             "measure only their forward or backward component.");
    }
    if (p.baseline.fell) {
      h.Warn(fmt::format("The same walk without any push fell at {:.2f} s, so the grid does not measure the pushes.",
                         p.baseline.time_survived_s));
    }
    std::vector<std::string> header = {"direction"};
    for (double m : o.magnitudes) header.push_back(fmt::format("{:g} N", m));
    header.push_back("largest survived (N s)");
    header.push_back("every smaller survived (N s)");
    std::vector<std::string> rows;
    for (size_t d = 0; d < p.cells.size(); ++d) {
      std::string row = Td(fmt::format("{} ({:g} deg)", DirectionName(p.directions_deg[d]), p.directions_deg[d]));
      for (const PushCell& cell : p.cells[d]) {
        if (cell.fell_before_push) {
          row += "<td class=\"na\">fell before</td>";
        } else if (cell.survived) {
          row += "<td class=\"ok\">ok</td>";
        } else {
          row += fmt::format("<td class=\"fell\">fell {:.1f} s</td>", cell.fall_after_push_s);
        }
      }
      row += TdNum(fmt::format("{:g}", p.max_survived_impulse_ns[d])) + TdNum(fmt::format("{:g}",
                                                                                            p.robust_impulse_ns[d]));
      rows.push_back(row);
    }
    h.Table(header, rows);
    h.Add(fmt::format("<p>{}/{} pushes survived. \"fell 1.2 s\": the fall came 1.2 s after the push started. Without a "
                      "push the walk {}.</p>\n",
                      p.survived, p.cells_total,
                      p.baseline.fell ? fmt::format("fell at {:.2f} s", p.baseline.time_survived_s)
                                      : fmt::format("lasted all {:g} s (v_x rmse {} m/s)", p.baseline.duration_s,
                                                    Fixed(p.baseline.vx_rmse, 3))));
    h.Figures(files.push, {"left: survival per direction and force; right: the largest impulse survived per direction, "
                           "seen from above with the robot facing up"});
  }

  // Slopes.
  {
    const SlopeSuiteResult& sl = r.slopes;
    h.Add("<h2 id=\"slopes\">Slopes (VI-B-3)</h2>\n");
    h.Note(fmt::format("The ground is a plane inclined along the walking direction (positive angles uphill, negative "
                       "downhill); the robot walks {} for {:g} s on each. The paper walks Digit on a treadmill from 0 "
                       "to 11 degrees. The controller is not told the slope: the swing foot regulator estimates it "
                       "from the stance foot. {}/{} walked; every listed angle up to {:g} deg uphill and {:g} deg downhill "
                       "was walked.",
                       Esc(CommandText(sl.options.vx, sl.options.vy, sl.options.command)), sl.options.duration,
                       sl.survived, sl.runs.size(), sl.max_up_deg, sl.max_down_deg));
    TerrainTable(&h, sl.runs, "slope");
    h.Figures(files.slopes, {"per-step velocity errors (top) and time walked (bottom) on each slope"});
  }

  // Rough terrain.
  {
    const RoughSuiteResult& ro = r.rough;
    h.Add("<h2 id=\"rough\">Rough terrain (Fig. 14)</h2>\n");
    h.Note(fmt::format("The robot walks blind ({} for {:g} s) over a height field whose bumps reach the given "
                       "amplitude above and below the mean, about {:g} m apart (seed {}, the same bumps scaled). The "
                       "paper shows Digit tracking its speed on concrete, rubber, grass and pavement with one policy "
                       "and no terrain in training. {}/{} walked.",
                       Esc(CommandText(ro.options.vx, ro.options.vy, ro.options.command)), ro.options.duration,
                       ro.options.wavelength, ro.options.seed, ro.survived, ro.runs.size()));
    TerrainTable(&h, ro.runs, "terrain");
    h.Figures(files.rough, {"commanded and per-step average v_x on each terrain"});
  }

  // Command grid.
  {
    const CommandGridOptions& o = g.options;
    h.Add("<h2 id=\"grid\">Command grid</h2>\n");
    h.Note(fmt::format("The robot walks each command (v<sub>x</sub>, v<sub>y</sub>) of the grid, held constant for "
                       "{:g} s on flat ground, each a fresh run from standing. Per cell: the RMS and the largest "
                       "error of the per-step average v<sub>x</sub> and v<sub>y</sub> against the command after 2 s "
                       "(as everywhere in this report); a cell is <b>within tolerance</b> when it was walked and "
                       "every per-step sample lies within &plusmn;{:g} m/s of the command on both axes. {}/{} walked, "
                       "{}/{} within tolerance; the worst RMS error of a walked cell is {} m/s{}.",
                       o.duration, o.tolerance, g.walked, g.cells_total, g.within_tolerance, g.cells_total,
                       Fixed(g.worst_rmse, 3),
                       std::isfinite(g.worst_rmse) ? " (at " + Esc(CommandText(g.worst_vx, g.worst_vy, {})) + ")"
                                                   : std::string()));
    if (!c.grid_note.empty()) h.Warn(c.grid_note + ".");
    std::vector<std::string> header = {"v_x \\ v_y"};
    for (double vy : o.vy) header.push_back(fmt::format("v_y = {:g} m/s", vy));
    std::vector<std::string> rows;
    for (size_t i = 0; i < g.cells.size(); ++i) {
      std::string row = Td(fmt::format("v_x = {:g} m/s", o.vx[i]));
      for (const CommandCell& cell : g.cells[i]) {
        if (!cell.survived) {
          row += fmt::format("<td class=\"fell\">fell at {:.2f} s<br>{} steps</td>", cell.time_survived_s,
                             cell.steps);
          continue;
        }
        row += fmt::format("<td class=\"{}\">{}<br>rms {} / {}<br>max {} / {}<br>step {} s, guard {:.0f}%<br>"
                           "clearance {} m, pelvis {} m</td>",
                           cell.within_tolerance ? "ok" : "off",
                           cell.within_tolerance ? "walked, within tolerance" : "walked",
                           Fixed(cell.vx_rmse, 3), Fixed(cell.vy_rmse, 3), Fixed(cell.vx_max_error, 3),
                           Fixed(cell.vy_max_error, 3), Fixed(cell.gait.mean_step_duration_s, 3),
                           100 * cell.gait.GuardFraction(), Fixed(cell.gait.median_swing_clearance_m, 3),
                           Fixed(cell.gait.mean_pelvis_height_m, 3));
      }
      rows.push_back(row);
    }
    h.Table(header, rows);
    h.Add(fmt::format("<p>Each cell: rms and largest error of v<sub>x</sub> / v<sub>y</sub> (m/s); the mean step "
                      "duration and the share of steps a phase guard ended rather than the swing foot's ground "
                      "reaction (III-C); the median swing-foot clearance and the mean pelvis height. Green: walked "
                      "with every per-step sample within &plusmn;{:g} m/s; orange: walked, but outside it; red: "
                      "fell.</p>\n",
                      o.tolerance));
    h.Figures(files.grid, {r.planar ? "rms error of v_x per command; thick border: within tolerance"
                                    : "rms error of v_x (left) and v_y (right) per command; thick border: within "
                                      "tolerance"});
  }

  // Learning curve.
  h.Add("<h2 id=\"curve\">Learning curve (Fig. 6)</h2>\n");
  if (r.have_curve) {
    const LearningCurveSummary s = SummarizeLearningCurve(r.curve);
    h.Note(fmt::format("From <code>{}</code>, the training log of <code>cascade train</code>: per Evolution Strategies "
                       "update, the mean, smallest and largest return of the perturbed candidates, and the evaluation "
                       "return of the mean parameters on fixed episodes (what chooses best.json). The paper plots the "
                       "normalized mean reward of Cassie and Digit.",
                       Esc(r.curve.path)));
    if (!r.curve_note.empty()) h.Warn(r.curve_note);
    h.Table({"quantity", "value"},
            {Td("updates") + TdNum(std::to_string(s.updates)), Td("episodes") + TdNum(fmt::format("{:g}", s.episodes)),
             Td("simulation steps") + TdNum(fmt::format("{:.4g}", s.sim_steps)),
             Td("wall time") + TdNum(fmt::format("{:.1f} min", s.wall_seconds / 60)),
             Td("best evaluation return (update)") +
                 TdNum(fmt::format("{} ({:g})", Fixed(s.best_eval_return, 1), s.best_eval_update)),
             Td("last candidates' mean return") + TdNum(Fixed(s.final_return_mean, 1))});
    h.Figures(files.curve, {"return against updates (left) and wall time (right)"});
  } else {
    h.Warn("skipped: " + r.curve_note);
  }

  // Files.
  h.Add("<h2 id=\"files\">Files</h2>\n<p>Next to this page (every number is also in <code>report.json</code>):</p>\n"
        "<ul>\n");
  if (!extras.video_path.empty() && !video.empty()) h.Add(fmt::format("<li><code>{}</code></li>\n", kWalkVideo));
  for (const SuiteFiles* f :
       {&files.speed, &files.cycle, &files.push, &files.slopes, &files.rough, &files.grid, &files.curve}) {
    if (f->files.empty()) continue;
    const std::string sub = f->files.front().substr(0, f->files.front().find('/') + 1);
    std::string names;
    for (const std::string& file : f->files) names += (names.empty() ? "" : ", ") + Esc(file.substr(sub.size()));
    h.Add(fmt::format("<li><code>{}</code>: {}</li>\n", Esc(sub), names));
  }
  h.Add("</ul>\n");
  h.Add(fmt::format("<footer>Written by {} (<code>cascade report</code>).</footer>\n</body>\n</html>\n",
                    Esc(extras.generator.empty() ? "cascade" : extras.generator)));
  return h.text;
}

}  // namespace

// ---- Config --------------------------------------------------------------------------------

ReportConfig FullReportConfig(double vx) {
  ReportConfig c;
  c.cycle.vx = c.push.vx = c.slopes.vx = c.rough.vx = vx;
  return c;
}

ReportConfig QuickReportConfig(double vx) {
  ReportConfig c = FullReportConfig(vx);
  c.quick = true;
  c.speed.max_duration = 12;
  c.cycle.duration = 6;
  c.push.settle = 3;
  c.push.observe = 2;
  c.push.magnitudes = {50, 150, 300};
  c.slopes.degrees = {0, 5, 10, -5, -10};
  c.slopes.duration = 6;
  c.rough.amplitudes = {0, 0.02, 0.05};
  c.rough.duration = 6;
  c.grid.vx = {0, 0.3};
  c.grid.vy = {0, 0.2};
  c.grid.duration = 6;
  return c;
}

void CompleteReportConfig(const robot::RobotDescription& robot, ReportConfig* config) {
  if (!robot.planar) return;
  // A planar robot cannot walk sideways, and Rabbit's policy learns forward walking only
  // (0.1-0.9 m/s): the default grid's v_y and backward cells would only measure that.
  const CommandGridOptions planar = PlanarCommandGrid();
  config->grid.vx = config->quick ? std::vector<double>{planar.vx.front(), planar.vx.back()} : planar.vx;
  config->grid.vy = planar.vy;
  config->grid_note = fmt::format("{} is planar: the grid commands v_x = {} m/s with v_y = 0 (the default grid for a "
                                  "planar robot)",
                                  robot.name, fmt::join(config->grid.vx, ", "));
}

// ---- Running -------------------------------------------------------------------------------

bool RunReport(const robot::RobotAsset& robot, const policy::Policy& policy, const ReportConfig& config, int threads,
               const ReportHooks& hooks, ReportResults* out, std::string* error) {
  auto log = [&](const std::string& line) {
    if (hooks.log) hooks.log(line);
  };
  // Every option is checked before the first simulation.
  Scenario speed;
  if (!SpeedTrackingScenario(config.speed, &speed, error) || !ValidatePushSweep(config.push, error) ||
      !ValidateSlopeSuite(config.slopes, error) || !ValidateRoughSuite(config.rough, error) ||
      !ValidateCommandGrid(config.grid, error)) {
    return false;
  }
  ReportResults r;
  r.config = config;
  r.robot = robot.description.name;
  r.planar = robot.description.planar;

  // The learning curve: an explicit file must be right; one found by convention that is
  // broken is only noted.
  std::string searched;
  const std::string csv = !config.progress_csv.empty() ? config.progress_csv
                                                        : FindProgressCsv(config.policy_path, &searched);
  if (csv.empty()) {
    r.curve_note = "no training progress.csv found for this policy (looked for " + searched +
                   "; pass --progress FILE)";
  } else {
    std::string problem;
    if (ReadLearningCurve(csv, &r.curve, &problem)) {
      r.have_curve = true;
    } else if (!config.progress_csv.empty()) {
      *error = problem;
      return false;
    } else {
      r.curve_note = "the progress file next to the policy cannot be read: " + problem;
    }
  }
  log(r.have_curve ? "learning curve: " + csv + fmt::format(" ({} updates)", r.curve.update.size())
                   : "learning curve: skipped (" + r.curve_note + ")");

  // The limit-cycle walk first, on this thread: it may be recorded.
  log(fmt::format("limit cycle: {:g} s at {}{}", config.cycle.duration,
                  CommandText(config.cycle.vx, config.cycle.vy, {}), hooks.walk_observer ? ", with video" : ""));
  EvalOptions walk;
  walk.policy_path = config.policy_path;
  if (hooks.walk_observer) walk.observers = {hooks.walk_observer};
  if (!RunLimitCycle(robot, policy, config.cycle, walk, &r.cycle, error)) return false;

  // Everything else in one batch, in suite order.
  std::vector<Scenario> batch = {speed};
  const std::vector<Scenario> push = PushSweepScenarios(config.push);
  const std::vector<Scenario> slopes = SlopeSuiteScenarios(config.slopes);
  const std::vector<Scenario> rough = RoughSuiteScenarios(config.rough);
  const std::vector<Scenario> grid = CommandGridScenarios(config.grid);
  for (const std::vector<Scenario>* part : {&push, &slopes, &rough, &grid}) {
    batch.insert(batch.end(), part->begin(), part->end());
  }
  double seconds = 0;
  for (const Scenario& s : batch) seconds += s.duration;
  log(fmt::format("sweeps: 1 speed-tracking run ({:g} s), {} push runs ({} directions x {} forces + a baseline), {} "
                  "slopes, {} rough terrains, {} commands ({} v_x x {} v_y): {} runs, {:.0f} simulated seconds on {} "
                  "threads",
                  speed.duration, push.size(), config.push.directions, config.push.magnitudes.size(), slopes.size(),
                  rough.size(), grid.size(), config.grid.vx.size(), config.grid.vy.size(), batch.size(), seconds,
                  parallel::ThreadsFor(threads, batch.size())));
  BatchOptions options;
  options.threads = threads;
  options.eval.policy_path = config.policy_path;
  options.progress = hooks.progress;
  options.keep_samples_of = {0};  // The speed-tracking run's time series is plotted (Fig. 7).
  std::vector<EvalResult> runs;
  if (!RunBatch(robot, policy, batch, options, &runs, error)) return false;
  auto slice = [&](size_t begin, size_t count) {
    return std::vector<EvalResult>(std::make_move_iterator(runs.begin() + static_cast<long>(begin)),
                                   std::make_move_iterator(runs.begin() + static_cast<long>(begin + count)));
  };
  r.speed = CollectSpeedTracking(std::move(runs[0]));
  r.push = CollectPushSweep(config.push, slice(1, push.size()));
  r.slopes = CollectSlopeSuite(config.slopes, slice(1 + push.size(), slopes.size()));
  r.rough = CollectRoughSuite(config.rough, slice(1 + push.size() + slopes.size(), rough.size()));
  r.grid = CollectCommandGrid(config.grid, slice(1 + push.size() + slopes.size() + rough.size(), grid.size()));
  *out = std::move(r);
  return true;
}

// ---- Writing -------------------------------------------------------------------------------

Json ReportJson(const ReportResults& r, const ReportExtras& extras) {
  const ReportConfig& c = r.config;
  Json j;
  j["format"] = "cascade-report";
  j["version"] = 1;
  j["robot"] = r.robot;
  j["planar"] = r.planar;
  j["policy"] = c.policy_path;
  j["quick"] = c.quick;

  const SpeedTrackingResult& sp = r.speed;
  j["speed_tracking"] = {{"folder", kSpeedFolder},
                         {"scenario", sp.run.summary.scenario},
                         {"duration_s", sp.run.summary.duration_s},
                         {"vx_rmse", Number(sp.vx_rmse)},
                         {"vy_rmse", Number(sp.vy_rmse)},
                         {"summary", SummaryJson(sp.run)}};

  const LimitCycleResult& cy = r.cycle;
  Json joints = Json::array();
  for (const JointCycle& jc : cy.joints) {
    joints.push_back({{"joint", jc.joint},
                      {"q_min", Number(jc.q_min)},
                      {"q_max", Number(jc.q_max)},
                      {"qd_min", Number(jc.qd_min)},
                      {"qd_max", Number(jc.qd_max)},
                      {"section_q_std", Number(jc.section_q_std)},
                      {"section_qd_std", Number(jc.section_qd_std)}});
  }
  j["limit_cycle"] = {{"folder", kCycleFolder},
                      {"command", CommandJson(c.cycle.vx, c.cycle.vy, {})},
                      {"duration_s", c.cycle.duration},
                      {"skip_s", cy.skip_s},
                      {"section_crossings", cy.section_crossings},
                      {"joints", joints},
                      {"summary", SummaryJson(cy.run)}};

  const PushSweepResult& p = r.push;
  const PushSweepOptions& po = p.options;
  Json directions = Json::array();
  for (size_t d = 0; d < p.cells.size(); ++d) {
    Json cells = Json::array();
    for (const PushCell& cell : p.cells[d]) {
      cells.push_back({{"magnitude_n", cell.magnitude_n},
                       {"impulse_ns", cell.impulse_ns},
                       {"survived", cell.survived},
                       {"fell_before_push", cell.fell_before_push},
                       {"fall_after_push_s", Number(cell.fall_after_push_s)},
                       {"vx_rmse", Number(cell.vx_rmse)},
                       {"vy_rmse", Number(cell.vy_rmse)}});
    }
    directions.push_back({{"direction_deg", p.directions_deg[d]},
                          {"direction", DirectionName(p.directions_deg[d])},
                          {"max_survived_impulse_ns", p.max_survived_impulse_ns[d]},
                          {"robust_impulse_ns", p.robust_impulse_ns[d]},
                          {"cells", cells}});
  }
  j["push_recovery"] = {{"folder", kPushFolder},
                        {"command", CommandJson(po.vx, po.vy, {})},
                        {"settle_s", po.settle},
                        {"push_duration_s", po.push_duration},
                        {"observe_s", po.observe},
                        {"body", p.body},
                        {"frame", "heading"},
                        {"magnitudes_n", po.magnitudes},
                        {"survived", p.survived},
                        {"cells", p.cells_total},
                        {"baseline", SummaryNumbers(p.baseline)},
                        {"directions", directions}};

  const SlopeSuiteResult& sl = r.slopes;
  j["slopes"] = {{"folder", kSlopesFolder},
                 {"command", CommandJson(sl.options.vx, sl.options.vy, sl.options.command)},
                 {"duration_s", sl.options.duration},
                 {"survived", sl.survived},
                 {"runs_total", sl.runs.size()},
                 {"max_up_deg", sl.max_up_deg},
                 {"max_down_deg", sl.max_down_deg},
                 {"runs", TerrainRunsJson(sl.runs, "degrees")}};

  const RoughSuiteResult& ro = r.rough;
  j["rough_terrain"] = {{"folder", kRoughFolder},
                        {"command", CommandJson(ro.options.vx, ro.options.vy, ro.options.command)},
                        {"duration_s", ro.options.duration},
                        {"wavelength_m", ro.options.wavelength},
                        {"seed", ro.options.seed},
                        {"survived", ro.survived},
                        {"runs_total", ro.runs.size()},
                        {"runs", TerrainRunsJson(ro.runs, "amplitude_m")}};

  const CommandGridResult& g = r.grid;
  Json cells = Json::array();
  for (const std::vector<CommandCell>& row : g.cells) {
    for (const CommandCell& cell : row) {
      cells.push_back({{"vx", cell.vx},
                       {"vy", cell.vy},
                       {"survived", cell.survived},
                       {"time_survived_s", cell.time_survived_s},
                       {"steps", cell.steps},
                       {"tracked_steps", cell.tracked_steps},
                       {"vx_rmse", Number(cell.vx_rmse)},
                       {"vy_rmse", Number(cell.vy_rmse)},
                       {"vx_max_error", Number(cell.vx_max_error)},
                       {"vy_max_error", Number(cell.vy_max_error)},
                       {"within_tolerance", cell.within_tolerance},
                       {"gait", GaitJson(cell.gait)}});
    }
  }
  j["command_grid"] = {{"folder", kGridFolder},
                       {"vx", g.options.vx},
                       {"vy", g.options.vy},
                       {"duration_s", g.options.duration},
                       {"tolerance_m_s", g.options.tolerance},
                       {"note", c.grid_note},
                       {"cells_total", g.cells_total},
                       {"walked", g.walked},
                       {"within_tolerance", g.within_tolerance},
                       {"worst_rmse", Number(g.worst_rmse)},
                       {"worst_command", std::isfinite(g.worst_rmse) ? CommandJson(g.worst_vx, g.worst_vy, {})
                                                                     : Json(nullptr)},
                       {"cells", cells}};

  if (r.have_curve) {
    const LearningCurveSummary s = SummarizeLearningCurve(r.curve);
    j["learning_curve"] = {{"folder", kCurveFolder},
                           {"progress_csv", r.curve.path},
                           {"updates", s.updates},
                           {"episodes", s.episodes},
                           {"sim_steps", s.sim_steps},
                           {"wall_seconds", s.wall_seconds},
                           {"best_eval_return", Number(s.best_eval_return)},
                           {"best_eval_update", Number(s.best_eval_update)},
                           {"final_return_mean", Number(s.final_return_mean)}};
  } else {
    j["learning_curve"] = {{"skipped", true}, {"note", r.curve_note}};
  }
  if (!extras.video_path.empty()) {
    j["video"] = {{"file", kWalkVideo}};
  } else {
    j["video"] = {{"skipped", true}, {"note", extras.video_note}};
  }
  return j;
}

bool WriteReport(const ReportResults& r, const std::string& folder, const ReportExtras& extras,
                 std::vector<std::string>* warnings, std::string* error) {
  if (!MakeFolder(folder, error)) return false;
  for (const char* sub : {kSpeedFolder, kCycleFolder, kPushFolder, kSlopesFolder, kRoughFolder, kGridFolder}) {
    if (!MakeFolder(folder + "/" + sub, error)) return false;
  }
  if (r.have_curve && !MakeFolder(folder + "/" + kCurveFolder, error)) return false;
  const Writer w{folder, warnings, error};
  AllFiles files;
  if (!WriteSpeedFolder(w, r, &files.speed) || !WriteCycleFolder(w, r, &files.cycle) ||
      !WritePushFolder(w, r, &files.push) || !WriteSlopesFolder(w, r, &files.slopes) ||
      !WriteRoughFolder(w, r, &files.rough) || !WriteGridFolder(w, r, &files.grid) || (r.have_curve && !WriteCurveFolder(w, r, &files.curve))) {
    return false;
  }
  return io::WriteFileAtomically(folder + "/" + kReportJson, ReportJson(r, extras).dump(2) + "\n", error) &&
         io::WriteFileAtomically(folder + "/" + kReportHtml, ReportHtml(r, extras, files, folder, warnings), error);
}

}  // namespace cascade::eval
