#include "cascade/eval/suites/command_grid.h"

#include <fmt/core.h>
#include <fmt/format.h>

#include <algorithm>
#include <iterator>
#include <nlohmann/json.hpp>

#include "cascade/eval/suites/checks.h"
#include "cascade/io/plot.h"

namespace cascade::eval {

CommandGridOptions PlanarCommandGrid() {
  CommandGridOptions o;
  o.vx = {0.2, 0.5, 0.8};
  o.vy = {0};
  return o;
}

bool ValidateCommandGrid(const CommandGridOptions& o, std::string* error) {
  for (const auto& [axis, values] : {std::pair<const char*, const std::vector<double>*>{"vx", &o.vx}, {"vy", &o.vy}}) {
    if (values->empty()) {
      *error = fmt::format("command grid: no {} commands", axis);
      return false;
    }
    for (size_t i = 0; i < values->size(); ++i) {
      const double v = (*values)[i];
      if (!std::isfinite(v) || (i > 0 && !(v > (*values)[i - 1]))) {
        *error =
            fmt::format("command grid: {} commands must be finite and increasing (got {} m/s at index {})", axis, v, i);
        return false;
      }
    }
  }
  if (!suites::CheckDuration("command grid", "duration", o.duration, error)) return false;
  if (!(std::isfinite(o.tolerance) && o.tolerance >= 0)) {
    *error = fmt::format("command grid: tolerance must be >= 0 m/s (got {})", o.tolerance);
    return false;
  }
  return true;
}

std::vector<Scenario> CommandGridScenarios(const CommandGridOptions& o) {
  std::vector<Scenario> out;
  for (double vx : o.vx) {
    for (double vy : o.vy) {
      Scenario s = suites::Walk(fmt::format("grid_vx{:g}_vy{:g}", vx, vy),
                                fmt::format("walk at v_x = {:g}, v_y = {:g} m/s on flat ground", vx, vy), vx, vy, {},
                                o.duration);
      s.source = "suite:command_grid";
      out.push_back(std::move(s));
    }
  }
  return out;
}

CommandGridResult CollectCommandGrid(const CommandGridOptions& o, const std::vector<EvalResult>& runs) {
  CommandGridResult r;
  r.options = o;
  size_t k = 0;
  for (double vx : o.vx) {
    std::vector<CommandCell> row;
    for (double vy : o.vy) {
      // The errors are the Summary's, so they mean what vx_rmse means everywhere else.
      const Summary& s = runs.at(k++).summary;
      CommandCell c;
      c.vx = vx;
      c.vy = vy;
      c.survived = !s.fell;
      c.time_survived_s = s.time_survived_s;
      c.steps = s.steps;
      c.tracked_steps = s.tracked_steps;
      c.vx_rmse = s.vx_rmse;
      c.vy_rmse = s.vy_rmse;
      c.vx_max_error = s.vx_max_error;
      c.vy_max_error = s.vy_max_error;
      c.gait = s.gait;
      c.within_tolerance =
          c.survived && c.tracked_steps > 0 && c.vx_max_error <= o.tolerance && c.vy_max_error <= o.tolerance;
      ++r.cells_total;
      if (c.within_tolerance) ++r.within_tolerance;
      if (c.survived) {
        ++r.walked;
        for (double e : {c.vx_rmse, c.vy_rmse}) {
          if (std::isfinite(e) && !(e <= r.worst_rmse)) {
            r.worst_rmse = e;
            r.worst_vx = vx;
            r.worst_vy = vy;
          }
        }
      }
      row.push_back(c);
    }
    r.cells.push_back(std::move(row));
  }
  return r;
}

bool RunCommandGrid(const robot::RobotAsset& robot, const policy::Policy& policy, const CommandGridOptions& options,
                    const BatchOptions& batch, CommandGridResult* out, std::string* error) {
  if (!ValidateCommandGrid(options, error)) return false;
  std::vector<EvalResult> runs;
  if (!RunBatch(robot, policy, CommandGridScenarios(options), batch, &runs, error)) return false;
  *out = CollectCommandGrid(options, runs);
  return true;
}

// ---- The report's suite --------------------------------------------------------------------

CommandGridSuite::CommandGridSuite(const SuiteSettings& settings) : SuiteOf(settings) {
  if (settings.quick) {
    options_.vx = {0, 0.3};
    options_.vy = {0, 0.2};
    options_.duration = 6;
  }
  if (settings.planar) {
    // A planar robot cannot walk sideways, and Rabbit's policy learns forward walking only
    // (0.1-0.9 m/s): the default grid's v_y and backward cells would only measure that.
    const CommandGridOptions planar = PlanarCommandGrid();
    options_.vx = settings.quick ? std::vector<double>{planar.vx.front(), planar.vx.back()} : planar.vx;
    options_.vy = planar.vy;
    note_ = fmt::format(
        "{} is planar: the grid commands v_x = {} m/s with v_y = 0 (the default grid for a "
        "planar robot)",
        settings.robot, fmt::join(options_.vx, ", "));
  }
}

std::string CommandGridSuite::Plan() const {
  return fmt::format("{} commands ({} v_x x {} v_y)", options_.vx.size() * options_.vy.size(), options_.vx.size(),
                     options_.vy.size());
}

std::string CommandGridSuite::Glance() const {
  const CommandGridResult& g = result_;
  return fmt::format("{}/{} commands walked {:g} s, {}/{} within {:g} m/s at every step; worst rms {} m/s{}", g.walked,
                     g.cells_total, g.options.duration, g.within_tolerance, g.cells_total, g.options.tolerance,
                     Fixed(g.worst_rmse, 3),
                     std::isfinite(g.worst_rmse) ? " (at " + CommandText(g.worst_vx, g.worst_vy) + ")" : std::string());
}

nlohmann::ordered_json CommandGridSuite::Json() const {
  using Json = nlohmann::ordered_json;
  const CommandGridResult& g = result_;
  Json cells = Json::array();
  for (const std::vector<CommandCell>& row : g.cells) {
    for (const CommandCell& cell : row) {
      cells.push_back({{"vx", cell.vx},
                       {"vy", cell.vy},
                       {"survived", cell.survived},
                       {"time_survived_s", cell.time_survived_s},
                       {"steps", cell.steps},
                       {"tracked_steps", cell.tracked_steps},
                       {"vx_rmse", JsonNumber(cell.vx_rmse)},
                       {"vy_rmse", JsonNumber(cell.vy_rmse)},
                       {"vx_max_error", JsonNumber(cell.vx_max_error)},
                       {"vy_max_error", JsonNumber(cell.vy_max_error)},
                       {"within_tolerance", cell.within_tolerance},
                       {"gait", GaitJson(cell.gait)}});
    }
  }
  return {{"folder", folder()},
          {"vx", g.options.vx},
          {"vy", g.options.vy},
          {"duration_s", g.options.duration},
          {"tolerance_m_s", g.options.tolerance},
          {"note", note_},
          {"cells_total", g.cells_total},
          {"walked", g.walked},
          {"within_tolerance", g.within_tolerance},
          {"worst_rmse", JsonNumber(g.worst_rmse)},
          {"worst_command", std::isfinite(g.worst_rmse) ? CommandJson(g.worst_vx, g.worst_vy) : Json(nullptr)},
          {"cells", cells}};
}

namespace {

std::string GridCsv(const CommandGridResult& g) {
  std::string out =
      "vx_index,vy_index,vx,vy,survived,time_survived_s,steps,tracked_steps,vx_rmse,vy_rmse,"
      "vx_max_error,vy_max_error,within_tolerance,steps_ended_by_guard,mean_step_s,"
      "median_swing_clearance_m,mean_pelvis_height_m\n";
  auto it = std::back_inserter(out);
  for (size_t i = 0; i < g.cells.size(); ++i) {
    for (size_t k = 0; k < g.cells[i].size(); ++k) {
      const CommandCell& c = g.cells[i][k];
      fmt::format_to(it, "{},{},{:g},{:g},{},{:.6g},{},{},{:.5f},{:.5f},{:.5f},{:.5f},{},{:.4f},{:.4f},{:.4f},{:.4f}\n",
                     i, k, c.vx, c.vy, c.survived ? 1 : 0, c.time_survived_s, c.steps, c.tracked_steps, c.vx_rmse,
                     c.vy_rmse, c.vx_max_error, c.vy_max_error, c.within_tolerance ? 1 : 0, c.gait.GuardFraction(),
                     c.gait.mean_step_duration_s, c.gait.median_swing_clearance_m, c.gait.mean_pelvis_height_m);
    }
  }
  return out;
}

}  // namespace

bool CommandGridSuite::WriteFiles(const SuiteFolder& folder) const {
  const CommandGridResult& g = result_;
  const CommandGridOptions& o = g.options;
  if (!folder.Text("command_grid.csv", GridCsv(g))) return false;
  // A heat map per axis: cells coloured by the RMS error (green to red, yellow at the
  // tolerance), labelled with the RMS and the largest error, a thick border when within
  // the tolerance, grey when the run fell. A planar robot has no v_y panel.
  const int panels = settings_.planar ? 1 : 2;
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
                                                 settings_.robot, o.duration, g.walked, g.cells_total,
                                                 g.within_tolerance, g.cells_total, o.tolerance)));
  std::string xtics, ytics;
  for (size_t k = 0; k < ny; ++k) xtics += fmt::format("{}'{:g}' {}", k ? ", " : "", o.vy[k], k);
  for (size_t i = 0; i < nx; ++i) ytics += fmt::format("{}'{:g}' {}", i ? ", " : "", o.vx[i], i);
  gp += fmt::format("set xrange [-0.5:{}]\nset yrange [-0.5:{}]\nset xtics ({})\nset ytics ({})\nunset grid\n",
                    static_cast<double>(ny) - 0.5, static_cast<double>(nx) - 0.5, xtics, ytics);
  gp += "set xlabel 'commanded v_y (m/s, left positive)' noenhanced\nset ylabel 'commanded v_x (m/s)' noenhanced\n";
  gp += fmt::format("set cbrange [0:{}]\nset palette defined (0 '{}', 0.5 '#fee08b', 1 '{}')\n", cbmax, kPlotGreen,
                    kPlotRed);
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
        rmse, max, kPlotGrey, o.tolerance);
  }
  gp += "unset multiplot\n";
  return folder.Plot("plots.gp", gp, {"command_grid.png"});
}

void CommandGridSuite::Section(const SuiteFiles& files, Page* page) const {
  const CommandGridResult& g = result_;
  const CommandGridOptions& o = g.options;
  page->Note(fmt::format(
      "The robot walks each command (v<sub>x</sub>, v<sub>y</sub>) of the grid, held constant for "
      "{:g} s on flat ground, each a fresh run from standing. Per cell: the RMS and the largest "
      "error of the per-step average v<sub>x</sub> and v<sub>y</sub> against the command after 2 s "
      "(as everywhere in this report); a cell is <b>within tolerance</b> when it was walked and "
      "every per-step sample lies within &plusmn;{:g} m/s of the command on both axes. {}/{} "
      "walked, {}/{} within tolerance; the worst RMS error of a walked cell is {} m/s{}.",
      o.duration, o.tolerance, g.walked, g.cells_total, g.within_tolerance, g.cells_total, Fixed(g.worst_rmse, 3),
      std::isfinite(g.worst_rmse) ? " (at " + Page::Escape(CommandText(g.worst_vx, g.worst_vy)) + ")" : std::string()));
  if (!note_.empty()) page->Warn(note_ + ".");
  std::vector<std::string> header = {"v_x \\ v_y"};
  for (double vy : o.vy) header.push_back(fmt::format("v_y = {:g} m/s", vy));
  std::vector<std::string> rows;
  for (size_t i = 0; i < g.cells.size(); ++i) {
    std::string row = Page::Cell(fmt::format("v_x = {:g} m/s", o.vx[i]));
    for (const CommandCell& cell : g.cells[i]) {
      if (!cell.survived) {
        row += fmt::format("<td class=\"fell\">fell at {:.2f} s<br>{} steps</td>", cell.time_survived_s, cell.steps);
        continue;
      }
      row += fmt::format(
          "<td class=\"{}\">{}<br>rms {} / {}<br>max {} / {}<br>step {} s, guard {:.0f}%<br>"
          "clearance {} m, pelvis {} m</td>",
          cell.within_tolerance ? "ok" : "off", cell.within_tolerance ? "walked, within tolerance" : "walked",
          Fixed(cell.vx_rmse, 3), Fixed(cell.vy_rmse, 3), Fixed(cell.vx_max_error, 3), Fixed(cell.vy_max_error, 3),
          Fixed(cell.gait.mean_step_duration_s, 3), 100 * cell.gait.GuardFraction(),
          Fixed(cell.gait.median_swing_clearance_m, 3), Fixed(cell.gait.mean_pelvis_height_m, 3));
    }
    rows.push_back(row);
  }
  page->Table(header, rows);
  page->Html(
      fmt::format("<p>Each cell: rms and largest error of v<sub>x</sub> / v<sub>y</sub> (m/s); the mean step "
                  "duration and the share of steps a phase guard ended rather than the swing foot's ground "
                  "reaction (III-C); the median swing-foot clearance and the mean pelvis height. Green: walked "
                  "with every per-step sample within &plusmn;{:g} m/s; orange: walked, but outside it; red: "
                  "fell.</p>\n",
                  o.tolerance));
  page->Figures(files, {settings_.planar ? "rms error of v_x per command; thick border: within tolerance"
                                         : "rms error of v_x (left) and v_y (right) per command; thick border: within "
                                           "tolerance"});
}

}  // namespace cascade::eval
