#include "cascade/eval/suite.h"

#include <fmt/core.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cascade/io/files.h"
#include "cascade/io/html.h"
#include "cascade/io/plot.h"

namespace cascade::eval {

using Json = nlohmann::ordered_json;

// ---- SuiteFolder ---------------------------------------------------------------------------

SuiteFolder::SuiteFolder(std::string report_folder, std::string sub, std::vector<std::string>* warnings,
                         std::string* error, SuiteFiles* files)
    : dir_(std::move(report_folder)), sub_(std::move(sub)), warnings_(warnings), error_(error), files_(files) {}

std::string SuiteFolder::Path() const {
  namespace fs = std::filesystem;
  const std::string path = dir_ + "/" + sub_;
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec || !fs::is_directory(path, ec)) {
    *error_ = path + ": cannot create the folder (" + (ec ? ec.message() : std::string("not a folder")) + ")";
    return "";
  }
  return path;
}

bool SuiteFolder::Text(const std::string& name, const std::string& content) const {
  const std::string path = Path();
  if (path.empty() || !io::WriteFileAtomically(path + "/" + name, content, error_)) return false;
  files_->files.push_back(sub_ + "/" + name);
  return true;
}

bool SuiteFolder::Plot(const std::string& script_name, const std::string& script,
                       const std::vector<std::string>& outputs) const {
  if (!Text(script_name, script)) return false;
  std::string problem;
  if (io::RunGnuplot(dir_ + "/" + sub_, script_name, outputs, &problem)) {
    for (const std::string& o : outputs) {
      files_->plots.push_back(sub_ + "/" + o);
      files_->files.push_back(sub_ + "/" + o);
    }
  } else {
    files_->plot_error = problem;
    warnings_->push_back("plots not drawn: " + problem);
  }
  return true;
}

bool SuiteFolder::Run(const EvalResult& run) const {
  const std::string path = Path();
  if (path.empty() || !WriteEvaluation(run, path, error_)) return false;
  for (const char* file : {kSummaryFile, kTimeseriesFile, kStepsFile}) files_->files.push_back(sub_ + "/" + file);
  std::string problem;
  if (WritePlots(run, path, &problem)) {
    for (const char* file : {kPlotScriptFile, kVelocityPlot, kJointsPlot, kBasePlot}) {
      files_->files.push_back(sub_ + "/" + file);
    }
  } else {
    files_->plot_error = problem;
    warnings_->push_back("plots not drawn: " + problem);
  }
  return true;
}

// ---- Page ----------------------------------------------------------------------------------

std::string Page::Escape(const std::string& text) { return io::HtmlEscape(text); }
std::string Page::Cell(const std::string& text) { return "<td>" + Escape(text) + "</td>"; }
std::string Page::NumberCell(const std::string& text) { return "<td class=\"num\">" + Escape(text) + "</td>"; }
std::string Page::SurvivedCell(bool survived) {
  return survived ? "<td class=\"ok\">walked</td>" : "<td class=\"fell\">fell</td>";
}

void Page::Table(const std::vector<std::string>& header, const std::vector<std::string>& rows_html) {
  html_ += "<table>\n<tr>";
  for (const std::string& h : header) html_ += "<th>" + Escape(h) + "</th>";
  html_ += "</tr>\n";
  for (const std::string& r : rows_html) html_ += "<tr>" + r + "</tr>\n";
  html_ += "</table>\n";
}

void Page::Figure(const std::string& relative, const std::string& caption) {
  std::string bytes, problem;
  if (!io::ReadFile(dir_ + "/" + relative, &bytes, &problem)) {
    Warn("plot missing: " + problem);
    return;
  }
  html_ += fmt::format(
      "<figure><img alt=\"{0}\" src=\"{1}\"><figcaption>{2} (<code>{0}</code>)</figcaption>"
      "</figure>\n",
      Escape(relative), io::DataUri("image/png", bytes), Escape(caption));
}

void Page::Figures(const SuiteFiles& files, const std::vector<std::string>& captions) {
  if (!files.plot_error.empty()) Warn("plots not drawn: " + files.plot_error);
  for (size_t i = 0; i < files.plots.size(); ++i) Figure(files.plots[i], i < captions.size() ? captions[i] : "");
}

// ---- Formatting ----------------------------------------------------------------------------

std::string Fixed(double x, int digits, const char* unit) {
  if (!std::isfinite(x)) return "n/a";
  return fmt::format("{:.{}f}{}{}", x, digits, *unit ? " " : "", unit);
}

Json JsonNumber(double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); }

std::string CommandText(double vx, double vy, const std::vector<CommandKeyframe>& command) {
  if (!command.empty()) return fmt::format("a command profile of {} keyframes", command.size());
  return vy == 0 ? fmt::format("v_x = {:g} m/s", vx) : fmt::format("v_x = {:g}, v_y = {:g} m/s", vx, vy);
}

Json CommandJson(double vx, double vy, const std::vector<CommandKeyframe>& command) {
  if (command.empty()) return {{"vx", vx}, {"vy", vy}};
  Json keys = Json::array();
  for (const CommandKeyframe& k : command) {
    keys.push_back({{"t", k.t}, {"vx", k.vx}, {"vy", k.vy}, {"heading", k.heading}});
  }
  return {{"keyframes", keys}};
}

std::string FallText(const Summary& s) { return s.fell ? fmt::format(", FELL at {:.2f} s", s.time_survived_s) : ""; }

Json SummaryNumbers(const Summary& s) {
  return {{"fell", s.fell},
          {"time_survived_s", s.time_survived_s},
          {"steps", s.steps},
          {"vx_rmse", JsonNumber(s.vx_rmse)},
          {"vy_rmse", JsonNumber(s.vy_rmse)},
          {"yaw_rmse", JsonNumber(s.yaw_rmse)},
          {"distance_m", s.distance_m},
          {"terrain", s.terrain}};
}

void SummaryRows(const Summary& s, std::vector<std::string>* rows) {
  using P = Page;
  rows->push_back(P::Cell("walked") +
                  P::Cell(s.fell ? fmt::format("no: fell at {:.2f} s of {:g} s", s.time_survived_s, s.duration_s)
                                 : fmt::format("{:g} s, all of it", s.time_survived_s)));
  rows->push_back(P::Cell("steps (mean duration)") +
                  P::NumberCell(fmt::format("{} ({})", s.steps, Fixed(s.mean_step_duration_s, 3, "s"))));
  rows->push_back(P::Cell("v_x rmse (per-step average, after 2 s)") + P::NumberCell(Fixed(s.vx_rmse, 3, "m/s")));
  rows->push_back(P::Cell("v_y rmse") + P::NumberCell(Fixed(s.vy_rmse, 3, "m/s")));
  rows->push_back(P::Cell("yaw rmse") + P::NumberCell(Fixed(s.yaw_rmse, 3, "rad")));
  rows->push_back(P::Cell("largest v_x, v_y error") +
                  P::NumberCell(Fixed(s.vx_max_error, 3, "m/s") + ", " + Fixed(s.vy_max_error, 3, "m/s")));
  rows->push_back(P::Cell("distance from the start") + P::NumberCell(Fixed(s.distance_m, 2, "m")));
}

std::string PlotHeader(const std::string& what) {
  return "# Written by cascade report: " + what +
         ".\n# Redraw with: cd <this folder> && gnuplot <this file>  (then rename the .png.part files)\n"
         "set datafile separator ','\nset grid\n";
}

}  // namespace cascade::eval
