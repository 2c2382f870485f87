// One experiment of the evaluation report as a plugin (docs/architecture.md, "The report"):
// a Suite says which runs it needs, turns their results into its numbers, and presents
// them as its folder of files, its section of report.html, its entry of report.json and
// its line in the page's "At a glance" table. The report (report.h) runs every suite of
// the registry (suites/registry.h) and keeps only the page skeleton.
//
// Adding a suite: a file pair under eval/suites/ with a class deriving from Suite, one
// line in suites/registry.cc, and its tests.
//
// This header also holds what suites share to write: SuiteFolder (files written
// atomically, gnuplot plots drawn, a failed plot a warning) and Page (the HTML builder).
// Page's one escaping rule: an argument named `text` (or a table's header) is plain text
// and is escaped; an argument named `html` is markup and is inserted as is, so whoever
// builds it escapes what it interpolates (with Escape).
#pragma once

#include <cmath>
#include <cstddef>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "cascade/eval/evaluation.h"

namespace cascade::eval {

/// What every suite's defaults may depend on.
struct SuiteSettings {
  bool quick = false;        ///< Shrunk sweeps and short runs (tests, CI).
  double vx = 0.3;           ///< The constant command of the walks at one speed (m/s).
  std::string robot;         ///< The robot's name.
  bool planar = false;       ///< It moves in its sagittal plane only (Rabbit).
  std::string policy_path;   ///< The policy evaluated.
  std::string progress_csv;  ///< An explicit training progress.csv; empty: found from the policy.
};

/// What one suite left in the report folder (paths relative to it).
struct SuiteFiles {
  std::vector<std::string> plots;  ///< PNGs to embed, in order.
  std::vector<std::string> files;  ///< Everything written.
  std::string plot_error;          ///< Why the plots are missing, if they are.
};

/// A suite's sub-folder of the report folder, created on the first file written to it.
class SuiteFolder {
 public:
  /// `report_folder` must exist; `warnings` collects the plots that could not be drawn,
  /// `error` receives the file that could not be written.
  SuiteFolder(std::string report_folder, std::string sub, std::vector<std::string>* warnings, std::string* error,
              SuiteFiles* files);

  const std::string& sub() const { return sub_; }
  /// The sub-folder's path (created if missing); empty with the error set when it cannot be.
  std::string Path() const;
  /// Writes `name` atomically and lists it.
  bool Text(const std::string& name, const std::string& content) const;
  /// Writes a gnuplot script and draws its PNGs, listing them as plots; a plot that cannot
  /// be drawn (no gnuplot) is a warning, not a failure.
  bool Plot(const std::string& script_name, const std::string& script, const std::vector<std::string>& outputs) const;
  /// A whole evaluation folder (evaluation.h: summary, time series, steps and their plots)
  /// of one run.
  bool Run(const EvalResult& run) const;
  SuiteFiles& files() const { return *files_; }

 private:
  std::string dir_, sub_;
  std::vector<std::string>* warnings_;
  std::string* error_;
  SuiteFiles* files_;
};

/// A section of report.html being built. See the escaping rule at the top of this file.
class Page {
 public:
  explicit Page(std::string report_folder) : dir_(std::move(report_folder)) {}

  static std::string Escape(const std::string& text);
  /// Table cells: plain text, a right-aligned number, "walked" or "fell" coloured.
  static std::string Cell(const std::string& text);
  static std::string NumberCell(const std::string& text);
  static std::string SurvivedCell(bool survived);

  void Html(const std::string& html) { html_ += html; }
  /// An explanation box.
  void Note(const std::string& html) { html_ += "<div class=\"note\">" + html + "</div>\n"; }
  void Warn(const std::string& text) { html_ += "<p class=\"warn\">" + Escape(text) + "</p>\n"; }
  /// A table: the header row (plain text), then rows of cells (markup, e.g. Cell()s).
  void Table(const std::vector<std::string>& header, const std::vector<std::string>& rows_html);
  /// The suite's plots embedded as data URIs with their captions, or a warning for each
  /// that is missing.
  void Figures(const SuiteFiles& files, const std::vector<std::string>& captions);

  const std::string& html() const { return html_; }

 private:
  void Figure(const std::string& relative, const std::string& caption);

  std::string dir_;
  std::string html_;
};

/// One experiment of the report. A suite holds its options (set by its constructor from
/// SuiteSettings, then adjustable) and, once collected, its results.
class Suite {
 public:
  virtual ~Suite() = default;
  Suite(const Suite&) = delete;
  Suite& operator=(const Suite&) = delete;

  /// Its sub-folder and its key in report.json, e.g. "push_recovery".
  virtual std::string folder() const = 0;
  /// Its anchor on the page, e.g. "push".
  virtual std::string anchor() const = 0;
  /// Its heading, in the table of contents and at a glance, e.g. "Push recovery (Figs. 11-12)".
  virtual std::string title() const = 0;

  /// Checks the options and loads what the suite needs, before any simulation of the
  /// report; false with one line naming the option.
  virtual bool Prepare(std::string* error) = 0;
  /// What it will run, for the log: e.g. "25 push runs (8 directions x 3 forces + a baseline)".
  virtual std::string Plan() const = 0;
  /// The runs it needs (after Prepare). Each is a fresh simulation.
  virtual std::vector<Scenario> Scenarios() const { return {}; }
  /// Whether its runs happen on the calling thread, watched by the report's observer (the
  /// walk video); the others run on the thread pool without one.
  virtual bool watched() const { return false; }
  /// Whether run `index` of Scenarios() keeps its whole time series (a plot needs it).
  virtual bool KeepsTimeSeries(size_t /*index*/) const { return false; }
  /// The results of Scenarios(), in that order.
  virtual void Collect(std::vector<EvalResult> runs) = 0;

  /// Its headline in one line of plain text (the page's "At a glance" and the CLI).
  virtual std::string Glance() const = 0;
  /// Its entry of report.json.
  virtual nlohmann::ordered_json Json() const = 0;
  /// Writes its CSVs, scripts and plots (false: a file could not be written).
  virtual bool WriteFiles(const SuiteFolder& folder) const = 0;
  /// Its section of report.html after its heading, given what WriteFiles left.
  virtual void Section(const SuiteFiles& files, Page* page) const = 0;
  /// A watched suite: what the walk video shows, e.g. "The limit-cycle walk below: v_x =
  /// 0.3 m/s for 20 s on flat ground"; empty: none.
  virtual std::string VideoCaption() const { return ""; }

 protected:
  Suite() = default;
};

/// A suite of options and results: their accessors, and the settings it was made with.
template <class Options, class Result>
class SuiteOf : public Suite {
 public:
  Options& options() { return options_; }
  const Options& options() const { return options_; }
  const Result& result() const { return result_; }

 protected:
  explicit SuiteOf(const SuiteSettings& settings) : settings_(settings) {}

  SuiteSettings settings_;
  Options options_;
  Result result_;
};

// ---- Formatting shared by the suites ---------------------------------------------------

/// Colours shared by the plots and the page.
inline constexpr const char* kPlotGreen = "#31a354";
inline constexpr const char* kPlotRed = "#de2d26";
inline constexpr const char* kPlotGrey = "#969696";

/// `x` with `digits` decimals and a unit ("0.123 m/s"); "n/a" when not finite.
std::string Fixed(double x, int digits, const char* unit = "");
/// A number for report.json: null when not finite (no tracked steps, no evaluation).
nlohmann::ordered_json JsonNumber(double x);
/// "v_x = 0.3 m/s", "v_x = 0.3, v_y = 0.1 m/s", or "a command profile of N keyframes".
std::string CommandText(double vx, double vy, const std::vector<CommandKeyframe>& command = {});
nlohmann::ordered_json CommandJson(double vx, double vy, const std::vector<CommandKeyframe>& command = {});
/// ", FELL at 1.23 s" when the run fell; else empty.
std::string FallText(const Summary& s);
/// A run's headline numbers for report.json.
nlohmann::ordered_json SummaryNumbers(const Summary& s);
/// A run's headline numbers as rows of a {quantity, value} table.
void SummaryRows(const Summary& s, std::vector<std::string>* rows_html);
/// The first lines of every gnuplot script of the report.
std::string PlotHeader(const std::string& what);

}  // namespace cascade::eval
