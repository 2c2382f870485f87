#include "cascade/eval/suites/push_recovery.h"

#include <fmt/core.h>

#include <algorithm>
#include <iterator>
#include <nlohmann/json.hpp>

#include "cascade/eval/suites/checks.h"
#include "cascade/io/plot.h"
#include "cascade/math/angle.h"

namespace cascade::eval {

std::string DirectionName(double direction_deg) {
  static const char* kNames[] = {"forward",  "forward-left", "left",  "back-left",
                                 "backward", "back-right",   "right", "forward-right"};
  const double d = std::fmod(std::fmod(direction_deg, 360) + 360, 360);
  const double k = d / 45;
  if (std::abs(k - std::round(k)) < 1e-9) return kNames[static_cast<int>(std::lround(k)) % 8];
  return fmt::format("{:g} deg", d);
}

bool ValidatePushSweep(const PushSweepOptions& o, std::string* error) {
  if (!suites::CheckCommand("push sweep", o.vx, o.vy, {}, error)) return false;
  if (!(o.settle > 0) || !(o.push_duration > 0) || !(o.observe > 0) ||
      !(o.settle + o.push_duration + o.observe <= suites::kMaxRunSeconds)) {
    *error = fmt::format(
        "push sweep: settle, push duration and observe must be > 0 s and sum to at most {} s (got "
        "{}, {}, {})",
        suites::kMaxRunSeconds, o.settle, o.push_duration, o.observe);
    return false;
  }
  if (o.directions < 1 || o.directions > 360) {
    *error = fmt::format("push sweep: directions must be in [1, 360] (got {})", o.directions);
    return false;
  }
  if (o.magnitudes.empty()) {
    *error = "push sweep: no force magnitudes";
    return false;
  }
  for (size_t i = 0; i < o.magnitudes.size(); ++i) {
    if (!(std::isfinite(o.magnitudes[i]) && o.magnitudes[i] > 0) ||
        (i > 0 && !(o.magnitudes[i] > o.magnitudes[i - 1]))) {
      *error = fmt::format("push sweep: magnitudes must be positive and increasing (got {} N at index {})",
                           o.magnitudes[i], i);
      return false;
    }
  }
  return true;
}

std::vector<Scenario> PushSweepScenarios(const PushSweepOptions& o) {
  Scenario base;
  base.name = "push_baseline";
  base.source = "suite:push_recovery";
  base.duration = o.settle + o.push_duration + o.observe;
  base.command = suites::ConstantCommand(o.vx, o.vy);
  base.description = fmt::format("walk at v_x = {:g} m/s with no push", o.vx);
  std::vector<Scenario> out = {base};
  for (int d = 0; d < o.directions; ++d) {
    const double deg = 360.0 * d / o.directions;
    const double a = deg * math::kPi / 180;
    for (double magnitude : o.magnitudes) {
      Scenario s = base;
      s.name = fmt::format("push_{:g}deg_{:g}N", deg, magnitude);
      s.description = fmt::format("walk at v_x = {:g} m/s; at {:g} s a {:g} N push {} for {:g} s", o.vx, o.settle,
                                  magnitude, DirectionName(deg), o.push_duration);
      PushSpec p;
      p.start = o.settle;
      p.duration = o.push_duration;
      // Exact zeros on the axes, so a push "forward" has no sideways component at all.
      const double c = std::abs(std::cos(a)) < 1e-12 ? 0.0 : std::cos(a);
      const double sn = std::abs(std::sin(a)) < 1e-12 ? 0.0 : std::sin(a);
      p.force = {magnitude * c, magnitude * sn, 0};
      p.frame = PushFrame::kHeading;
      p.body = o.body;
      s.pushes = {p};
      out.push_back(std::move(s));
    }
  }
  return out;
}

PushSweepResult CollectPushSweep(const PushSweepOptions& o, const std::vector<EvalResult>& runs) {
  PushSweepResult r;
  r.options = o;
  r.baseline = runs.at(0).summary;
  r.body = runs.size() > 1 && !runs[1].scenario.pushes.empty() ? runs[1].scenario.pushes[0].body : o.body;
  size_t k = 1;
  for (int d = 0; d < o.directions; ++d) {
    const double deg = 360.0 * d / o.directions;
    r.directions_deg.push_back(deg);
    std::vector<PushCell> row;
    double max_survived = 0, robust = 0;
    bool unbroken = true;
    for (double magnitude : o.magnitudes) {
      const Summary& s = runs.at(k++).summary;
      PushCell c;
      c.direction_deg = deg;
      c.magnitude_n = magnitude;
      c.impulse_ns = magnitude * o.push_duration;
      c.survived = !s.fell;
      c.fell_before_push = s.fell && s.time_survived_s < o.settle;
      if (s.fell && !c.fell_before_push) c.fall_after_push_s = s.time_survived_s - o.settle;
      c.vx_rmse = s.vx_rmse;
      c.vy_rmse = s.vy_rmse;
      if (c.survived) {
        max_survived = std::max(max_survived, c.impulse_ns);
        ++r.survived;
      }
      unbroken = unbroken && c.survived;
      if (unbroken) robust = c.impulse_ns;
      ++r.cells_total;
      row.push_back(c);
    }
    r.cells.push_back(std::move(row));
    r.max_survived_impulse_ns.push_back(max_survived);
    r.robust_impulse_ns.push_back(robust);
  }
  return r;
}

bool RunPushSweep(const robot::RobotAsset& robot, const policy::Policy& policy, const PushSweepOptions& options,
                  const BatchOptions& batch, PushSweepResult* out, std::string* error) {
  if (!ValidatePushSweep(options, error)) return false;
  std::vector<EvalResult> runs;
  if (!RunBatch(robot, policy, PushSweepScenarios(options), batch, &runs, error)) return false;
  *out = CollectPushSweep(options, runs);
  return true;
}

// ---- The report's suite --------------------------------------------------------------------

PushRecoverySuite::PushRecoverySuite(const SuiteSettings& settings) : SuiteOf(settings) {
  options_.vx = settings.vx;
  if (settings.quick) {
    options_.settle = 3;
    options_.observe = 2;
    options_.magnitudes = {50, 150, 300};
  }
}

std::string PushRecoverySuite::Plan() const {
  return fmt::format("{} push runs ({} directions x {} forces + a baseline)",
                     1 + options_.directions * options_.magnitudes.size(), options_.directions,
                     options_.magnitudes.size());
}

namespace {

double MinOf(const std::vector<double>& v) { return v.empty() ? NAN : *std::min_element(v.begin(), v.end()); }
double MaxOf(const std::vector<double>& v) { return v.empty() ? NAN : *std::max_element(v.begin(), v.end()); }

std::string PushGridCsv(const PushSweepResult& p) {
  std::string out =
      "direction_index,magnitude_index,direction_deg,direction,magnitude_n,impulse_ns,survived,"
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

}  // namespace

std::string PushRecoverySuite::Glance() const {
  const PushSweepResult& p = result_;
  return fmt::format("{}/{} pushes survived; largest impulse survived {}-{} N s over the {} directions{}", p.survived,
                     p.cells_total, Fixed(MinOf(p.max_survived_impulse_ns), 1),
                     Fixed(MaxOf(p.max_survived_impulse_ns), 1), p.directions_deg.size(),
                     p.baseline.fell ? " (the walk without a push fell)" : "");
}

nlohmann::ordered_json PushRecoverySuite::Json() const {
  using Json = nlohmann::ordered_json;
  const PushSweepResult& p = result_;
  const PushSweepOptions& po = p.options;
  Json directions = Json::array();
  for (size_t d = 0; d < p.cells.size(); ++d) {
    Json cells = Json::array();
    for (const PushCell& cell : p.cells[d]) {
      cells.push_back({{"magnitude_n", cell.magnitude_n},
                       {"impulse_ns", cell.impulse_ns},
                       {"survived", cell.survived},
                       {"fell_before_push", cell.fell_before_push},
                       {"fall_after_push_s", JsonNumber(cell.fall_after_push_s)},
                       {"vx_rmse", JsonNumber(cell.vx_rmse)},
                       {"vy_rmse", JsonNumber(cell.vy_rmse)}});
    }
    directions.push_back({{"direction_deg", p.directions_deg[d]},
                          {"direction", DirectionName(p.directions_deg[d])},
                          {"max_survived_impulse_ns", p.max_survived_impulse_ns[d]},
                          {"robust_impulse_ns", p.robust_impulse_ns[d]},
                          {"cells", cells}});
  }
  return {{"folder", folder()},
          {"command", CommandJson(po.vx, po.vy)},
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
}

bool PushRecoverySuite::WriteFiles(const SuiteFolder& folder) const {
  const PushSweepResult& p = result_;
  const PushSweepOptions& o = p.options;
  if (!folder.Text("push_grid.csv", PushGridCsv(p)) || !folder.Text("push_limits.csv", PushLimitsCsv(p))) {
    return false;
  }
  const size_t dirs = p.directions_deg.size(), mags = o.magnitudes.size();
  std::string gp = PlotHeader("push recovery (Figs. 11-12) from push_grid.csv and push_limits.csv");
  gp += io::GnuplotPngTerminal(1400, 640);
  gp += "set output 'push_recovery.png.part'\n";
  std::string title =
      fmt::format("{}: pushes of {:g} s on the {} while walking at {}, {}/{} survived", p.baseline.robot,
                  o.push_duration, p.body, CommandText(o.vx, o.vy), p.survived, p.cells_total);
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
    ytics += fmt::format(
        "{}{} {}", d ? ", " : "",
        io::GnuplotQuote(fmt::format("{} ({:g} deg)", DirectionName(p.directions_deg[d]), p.directions_deg[d])), d);
  }
  gp += fmt::format("set xtics ({})\nset ytics ({})\nunset grid\nset bmargin 7\n", xtics, ytics);
  gp += fmt::format("set xlabel 'force (N) for {:g} s; impulse = force x {:g} s'\n", o.push_duration, o.push_duration);
  gp += "set title 'survival: direction (heading frame) x force'\nset key outside bottom center horizontal\n";
  gp += fmt::format("cell(s, b) = (b != 0) ? 0x{} : ((s != 0) ? 0x{} : 0x{})\n", kPlotGrey + 1, kPlotGreen + 1,
                    kPlotRed + 1);
  gp += fmt::format(
      "plot 'push_grid.csv' skip 1 using 2:1:(0.47):(0.47):(cell($7, $8)) with boxxyerror fs solid 1.0 "
      "noborder lc rgb variable notitle, \\\n"
      "     NaN with boxes fs solid lc rgb '{}' title 'survived', \\\n"
      "     NaN with boxes fs solid lc rgb '{}' title 'fell', \\\n"
      "     NaN with boxes fs solid lc rgb '{}' title 'fell before the push'\n",
      kPlotGreen, kPlotRed, kPlotGrey);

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
    const double a = p.directions_deg[d] * math::kPi / 180;
    gp += fmt::format("set label {} {} at {:.4f},{:.4f} center\n", d + 1,
                      io::GnuplotQuote(DirectionName(p.directions_deg[d])), -1.18 * rmax * std::sin(a),
                      1.18 * rmax * std::cos(a));
  }
  gp += "set title 'largest impulse survived (N s)'\n";
  gp += fmt::format(
      "plot $limits using 1:2 with linespoints lw 2 pt 7 lc rgb '#2171b5' title 'largest survived', \\\n"
      "     $limits using 1:3 with linespoints lw 1.5 dt 2 pt 6 lc rgb '{}' title 'every smaller force "
      "survived'\n",
      kPlotGreen);
  gp += "unset multiplot\n";
  return folder.Plot("plots.gp", gp, {"push_recovery.png"});
}

void PushRecoverySuite::Section(const SuiteFiles& files, Page* page) const {
  const PushSweepResult& p = result_;
  const PushSweepOptions& o = p.options;
  page->Note(
      fmt::format("While walking at {}, after {:g} s a horizontal force acts on the {} for {:g} s, in one of {} "
                  "directions of the robot's heading frame at that moment (0 deg forward, 90 deg to its left) "
                  "and one of {} magnitudes; each cell is a fresh run, pushed at the same moment of the gait. A "
                  "push is <b>survived</b> when the robot does not fall in the {:g} s after it ends. The paper "
                  "pushes Digit backward and forward while walking and shows it recover its speed and limit "
                  "cycle. Impulse = force &times; duration.",
                  Page::Escape(CommandText(o.vx, o.vy)), o.settle, Page::Escape(p.body), o.push_duration, o.directions,
                  o.magnitudes.size(), o.observe));
  if (settings_.planar) {
    page->Warn(settings_.robot +
               " is planar: the part of a push across its plane does nothing, so the sideways directions "
               "measure only their forward or backward component.");
  }
  if (p.baseline.fell) {
    page->Warn(fmt::format("The same walk without any push fell at {:.2f} s, so the grid does not measure the pushes.",
                           p.baseline.time_survived_s));
  }
  std::vector<std::string> header = {"direction"};
  for (double m : o.magnitudes) header.push_back(fmt::format("{:g} N", m));
  header.push_back("largest survived (N s)");
  header.push_back("every smaller survived (N s)");
  std::vector<std::string> rows;
  for (size_t d = 0; d < p.cells.size(); ++d) {
    std::string row = Page::Cell(fmt::format("{} ({:g} deg)", DirectionName(p.directions_deg[d]), p.directions_deg[d]));
    for (const PushCell& cell : p.cells[d]) {
      if (cell.fell_before_push) {
        row += "<td class=\"na\">fell before</td>";
      } else if (cell.survived) {
        row += "<td class=\"ok\">ok</td>";
      } else {
        row += fmt::format("<td class=\"fell\">fell {:.1f} s</td>", cell.fall_after_push_s);
      }
    }
    row += Page::NumberCell(fmt::format("{:g}", p.max_survived_impulse_ns[d])) +
           Page::NumberCell(fmt::format("{:g}", p.robust_impulse_ns[d]));
    rows.push_back(row);
  }
  page->Table(header, rows);
  page->Html(fmt::format(
      "<p>{}/{} pushes survived. \"fell 1.2 s\": the fall came 1.2 s after the push started. "
      "Without a push the walk {}.</p>\n",
      p.survived, p.cells_total,
      p.baseline.fell
          ? fmt::format("fell at {:.2f} s", p.baseline.time_survived_s)
          : fmt::format("lasted all {:g} s (v_x rmse {} m/s)", p.baseline.duration_s, Fixed(p.baseline.vx_rmse, 3))));
  page->Figures(files, {"left: survival per direction and force; right: the largest impulse survived per direction, "
                        "seen from above with the robot facing up"});
}

}  // namespace cascade::eval
