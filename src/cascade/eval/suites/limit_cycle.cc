#include "cascade/eval/suites/limit_cycle.h"

#include <fmt/core.h>

#include <algorithm>
#include <iterator>
#include <nlohmann/json.hpp>

#include "cascade/eval/suites/checks.h"
#include "cascade/io/plot.h"

namespace cascade::eval {

bool ValidateLimitCycle(const LimitCycleOptions& options, std::string* error) {
  if (!suites::CheckDuration("limit cycle", "duration", options.duration, error) ||
      !suites::CheckCommand("limit cycle", options.vx, options.vy, {}, error)) {
    return false;
  }
  if (!(options.skip >= 0 && options.skip < options.duration)) {
    *error =
        fmt::format("limit cycle: skip must be in [0, duration = {:g}) s (got {})", options.duration, options.skip);
    return false;
  }
  return true;
}

Scenario LimitCycleScenario(const LimitCycleOptions& options) {
  Scenario s;
  s.name = "limit_cycle";
  s.source = "suite:limit_cycle";
  s.description = fmt::format("constant v_x = {:g}, v_y = {:g} m/s for {:g} s on flat ground", options.vx, options.vy,
                              options.duration);
  s.duration = options.duration;
  s.command = suites::ConstantCommand(options.vx, options.vy);
  return s;
}

LimitCycleResult CollectLimitCycle(const LimitCycleOptions& options, EvalResult run) {
  LimitCycleResult r;
  r.skip_s = options.skip;
  const size_t joints = run.joints.size();
  const std::vector<Sample>& samples = run.samples;
  std::vector<double> q_min(joints, INFINITY), q_max(joints, -INFINITY), qd_min(joints, INFINITY),
      qd_max(joints, -INFINITY);
  for (const Sample& s : samples) {
    if (s.t < options.skip || s.qd.size() != joints) continue;
    for (size_t j = 0; j < joints; ++j) {
      q_min[j] = std::min(q_min[j], s.q[j]);
      q_max[j] = std::max(q_max[j], s.q[j]);
      qd_min[j] = std::min(qd_min[j], s.qd[j]);
      qd_max[j] = std::max(qd_max[j], s.qd[j]);
    }
  }
  // The Poincare section: the state in the middle of every complete right-stance step
  // after the skip, interpolated between samples. Mid-step rather than at the switch,
  // where the impact makes the velocities jump within a sample period.
  std::vector<std::vector<double>> section_q(joints), section_qd(joints);
  size_t begin = 0;  // First sample of the current right stance; 0: none yet.
  for (size_t i = 1; i < samples.size(); ++i) {
    const bool to_right = samples[i].stance == robot::kRight && samples[i - 1].stance == robot::kLeft;
    const bool to_left = samples[i].stance == robot::kLeft && samples[i - 1].stance == robot::kRight;
    if (to_right) begin = i;
    if (!to_left || begin == 0 || samples[begin].t < options.skip) continue;
    const double mid = 0.5 * (samples[begin].t + samples[i].t);
    size_t k = begin;
    while (k + 1 < i && samples[k + 1].t <= mid) ++k;
    const Sample& a = samples[k];
    const Sample& b = samples[k + 1];
    begin = 0;
    if (a.qd.size() != joints || b.qd.size() != joints) continue;
    const double f = b.t > a.t ? (mid - a.t) / (b.t - a.t) : 0.0;
    for (size_t j = 0; j < joints; ++j) {
      section_q[j].push_back(a.q[j] + f * (b.q[j] - a.q[j]));
      section_qd[j].push_back(a.qd[j] + f * (b.qd[j] - a.qd[j]));
    }
  }
  r.section_crossings = joints > 0 ? static_cast<int>(section_q[0].size()) : 0;
  // Two passes (mean, then deviations): a converged cycle's spread is tiny next to q.
  auto stddev = [](const std::vector<double>& x) {
    if (x.size() < 2) return static_cast<double>(NAN);
    const double n = static_cast<double>(x.size());
    double mean = 0, var = 0;
    for (double v : x) mean += v / n;
    for (double v : x) var += (v - mean) * (v - mean) / n;
    return std::sqrt(var);
  };
  for (size_t j = 0; j < joints; ++j) {
    JointCycle c;
    c.joint = run.joints[j];
    if (q_min[j] <= q_max[j]) {
      c.q_min = q_min[j];
      c.q_max = q_max[j];
      c.qd_min = qd_min[j];
      c.qd_max = qd_max[j];
    }
    c.section_q_std = stddev(section_q[j]);
    c.section_qd_std = stddev(section_qd[j]);
    r.joints.push_back(c);
  }
  r.run = std::move(run);
  return r;
}

bool RunLimitCycle(const robot::RobotAsset& robot, const policy::Policy& policy, const LimitCycleOptions& options,
                   const EvalOptions& eval, LimitCycleResult* out, std::string* error) {
  if (!ValidateLimitCycle(options, error)) return false;
  EvalResult run;
  if (!RunScenario(robot, policy, LimitCycleScenario(options), eval, &run, error)) return false;
  *out = CollectLimitCycle(options, std::move(run));
  return true;
}

double WorstSectionSpread(const LimitCycleResult& c) {
  double worst = NAN;
  for (const JointCycle& j : c.joints) {
    if (std::isfinite(j.section_q_std) && !(j.section_q_std <= worst)) worst = j.section_q_std;
  }
  return worst;
}

// ---- The report's suite --------------------------------------------------------------------

LimitCycleSuite::LimitCycleSuite(const SuiteSettings& settings) : SuiteOf(settings) {
  options_.vx = settings.vx;
  if (settings.quick) options_.duration = 6;
}

std::string LimitCycleSuite::Plan() const {
  return fmt::format("limit cycle: {:g} s at {}", options_.duration, CommandText(options_.vx, options_.vy));
}

void LimitCycleSuite::Collect(std::vector<EvalResult> runs) {
  result_ = CollectLimitCycle(options_, std::move(runs.at(0)));
}

std::string LimitCycleSuite::Glance() const {
  return fmt::format("{:g} s at {}{}; largest Poincare spread of q {} rad", options_.duration,
                     CommandText(options_.vx, options_.vy), FallText(result_.run.summary),
                     Fixed(WorstSectionSpread(result_), 4));
}

nlohmann::ordered_json LimitCycleSuite::Json() const {
  const LimitCycleResult& cy = result_;
  nlohmann::ordered_json joints = nlohmann::ordered_json::array();
  for (const JointCycle& jc : cy.joints) {
    joints.push_back({{"joint", jc.joint},
                      {"q_min", JsonNumber(jc.q_min)},
                      {"q_max", JsonNumber(jc.q_max)},
                      {"qd_min", JsonNumber(jc.qd_min)},
                      {"qd_max", JsonNumber(jc.qd_max)},
                      {"section_q_std", JsonNumber(jc.section_q_std)},
                      {"section_qd_std", JsonNumber(jc.section_qd_std)}});
  }
  return {{"folder", folder()},
          {"command", CommandJson(options_.vx, options_.vy)},
          {"duration_s", options_.duration},
          {"skip_s", cy.skip_s},
          {"section_crossings", cy.section_crossings},
          {"joints", joints},
          {"summary", SummaryJson(cy.run)}};
}

namespace {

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

}  // namespace

bool LimitCycleSuite::WriteFiles(const SuiteFolder& folder) const {
  const LimitCycleResult& c = result_;
  if (!folder.Run(c.run)) return false;
  if (!folder.Text("limit_cycle.csv", LimitCycleCsv(c))) return false;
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
  const std::string title =
      fmt::format("{}: joint limit cycles at {}, t = {:g} to {:g} s (light to dark){}", s.robot,
                  CommandText(options_.vx, options_.vy), c.skip_s, s.time_survived_s, FallText(s));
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
  return folder.Plot("phase_portraits.gp", gp, {"phase_portraits.png"});
}

void LimitCycleSuite::Section(const SuiteFiles& files, Page* page) const {
  const LimitCycleResult& cy = result_;
  page->Note(fmt::format(
      "Walking at a constant command ({}, {:g} s), a stable gait makes every actuated joint trace a "
      "closed orbit in the (q, q&#775;) plane; the paper reads the convergence of the orbits as "
      "stability and the left/right likeness as the symmetry the policy enforces. The first {:g} s "
      "(the start from standing) are left out. The <b>Poincar&eacute; spread</b> is the standard "
      "deviation of q and q&#775; in the middle of each of the {} right-stance steps after that: "
      "near zero for a converged cycle.",
      Page::Escape(CommandText(options_.vx, options_.vy)), options_.duration, cy.skip_s, cy.section_crossings));
  std::vector<std::string> rows;
  SummaryRows(cy.run.summary, &rows);
  page->Table({"quantity", "value"}, rows);
  std::vector<std::string> joints;
  for (const JointCycle& j : cy.joints) {
    joints.push_back(Page::Cell(j.joint) + Page::NumberCell(Fixed(j.q_min, 3) + " .. " + Fixed(j.q_max, 3)) +
                     Page::NumberCell(Fixed(j.qd_min, 2) + " .. " + Fixed(j.qd_max, 2)) +
                     Page::NumberCell(Fixed(j.section_q_std, 4)) + Page::NumberCell(Fixed(j.section_qd_std, 3)));
  }
  page->Table({"joint", "q range (rad)", "qdot range (rad/s)", "spread of q (rad)", "spread of qdot (rad/s)"}, joints);
  page->Figures(files, {"phase portraits of every actuated joint, coloured by time"});
}

std::string LimitCycleSuite::VideoCaption() const {
  return fmt::format("The limit-cycle walk below: {} for {:g} s on flat ground", CommandText(options_.vx, options_.vy),
                     options_.duration);
}

}  // namespace cascade::eval
