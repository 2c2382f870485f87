#include "cascade/eval/report.h"

#include <fmt/core.h>
#include <fmt/ranges.h>

#include <filesystem>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cascade/eval/suites/registry.h"
#include "cascade/io/files.h"
#include "cascade/io/html.h"
#include "cascade/parallel/cluster.h"
#include "cascade/parallel/worker_pool.h"

namespace cascade::eval {
namespace {

using Json = nlohmann::ordered_json;

bool MakeFolder(const std::string& folder, std::string* error) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec || !fs::is_directory(folder, ec)) {
    *error = folder + ": cannot create the folder (" + (ec ? ec.message() : std::string("not a folder")) + ")";
    return false;
  }
  return true;
}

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

std::string ReportHtml(const Report& r, const ReportExtras& extras, const std::vector<SuiteFiles>& files,
                       const std::string& dir, std::vector<std::string>* warnings) {
  const ReportConfig& c = r.config();
  const auto esc = [](const std::string& text) { return Page::Escape(text); };
  Page h(dir);
  h.Html("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
  h.Html("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
  h.Html(fmt::format("<title>cascade report: {} ({})</title>\n", esc(r.robot()), esc(c.policy_path)));
  h.Html(std::string("<style>") + kStyle + "</style>\n</head>\n<body>\n");
  h.Html(fmt::format("<h1>Evaluation report: {}</h1>\n", esc(r.robot())));
  h.Html(
      fmt::format("<p class=\"sub\">policy <code>{}</code> &middot; {} &middot; the experiments of Section VI of "
                  "Castillo et al., <i>Reinforcement Learning based Cascade Motion Policy Design for Robust 3D "
                  "Bipedal Locomotion</i></p>\n",
                  esc(c.policy_path), c.quick ? "quick report (shrunk sweeps, short runs)" : "full report"));
  if (!c.robot_set.empty()) {
    std::vector<std::string> values;
    for (const auto& [key, value] : c.robot_set) values.push_back(fmt::format("<code>{} = {}</code>", esc(key), value));
    h.Html(fmt::format("<p class=\"sub\">{} runs with the robot.toml values the policy was trained with: {}</p>\n",
                       esc(r.robot()), fmt::join(values, ", ")));
  }

  std::vector<std::string> glance;
  for (const std::unique_ptr<Suite>& s : r.suites()) glance.push_back(Page::Cell(s->title()) + Page::Cell(s->Glance()));
  h.Html("<h2 id=\"glance\">At a glance</h2>\n");
  h.Table({"experiment", "result"}, glance);

  h.Html("<nav><h2 id=\"contents\">Contents</h2><ol>\n");
  h.Html("<li><a href=\"#video\">Walking video</a></li>\n");
  for (const std::unique_ptr<Suite>& s : r.suites()) {
    h.Html(fmt::format("<li><a href=\"#{}\">{}</a></li>\n", esc(s->anchor()), esc(s->title())));
  }
  h.Html("<li><a href=\"#files\">Files</a></li>\n");
  h.Html("</ol></nav>\n");
  h.Note(
      "Every run starts from the robot's standing keyframe on flat ground at the origin unless the terrain says "
      "otherwise. The <b>per-step average velocity</b> is the pelvis velocity averaged over one walking step "
      "in the heading (yaw) frame, read at each stance switch; tracking errors compare it with the command at "
      "that moment and count from 2 s on. A run <b>falls</b> when the base drops below 0.75 of the robot's "
      "termination height above the ground, |roll| or |pitch| exceeds 1 rad, or the simulation goes unstable; "
      "it then ends. Everything here is deterministic: the same policy and options give the same numbers.");

  // The video of the watched suite's walk.
  std::string caption;
  for (const std::unique_ptr<Suite>& s : r.suites()) {
    if (caption.empty()) caption = s->VideoCaption();
  }
  h.Html("<h2 id=\"video\">Walking video</h2>\n");
  std::string video, problem;
  if (!extras.video_path.empty() && io::ReadFile(extras.video_path, &video, &problem)) {
    h.Html(
        fmt::format("<video controls loop muted playsinline width=\"960\"><source type=\"video/mp4\" src=\"{}\">"
                    "Your browser cannot play embedded MP4 video; open <code>{}</code>.</video>\n",
                    io::DataUri("video/mp4", video), kWalkVideo));
    h.Html(fmt::format("<p class=\"sub\">{}, the camera following the base (also <code>{}</code>).</p>\n", esc(caption),
                       kWalkVideo));
  } else {
    const std::string why = !problem.empty() ? problem : extras.video_note.empty() ? "not recorded" : extras.video_note;
    h.Warn("no video: " + why);
    if (!problem.empty()) warnings->push_back("video not embedded: " + problem);
  }

  for (size_t i = 0; i < r.suites().size(); ++i) {
    const Suite& s = *r.suites()[i];
    h.Html(fmt::format("<h2 id=\"{}\">{}</h2>\n", esc(s.anchor()), esc(s.title())));
    Page section(dir);
    s.Section(files[i], &section);
    h.Html(section.html());
  }

  h.Html(
      "<h2 id=\"files\">Files</h2>\n<p>Next to this page (every number is also in <code>report.json</code>):</p>\n"
      "<ul>\n");
  if (!extras.video_path.empty() && !video.empty()) h.Html(fmt::format("<li><code>{}</code></li>\n", kWalkVideo));
  for (const SuiteFiles& f : files) {
    if (f.files.empty()) continue;
    const std::string sub = f.files.front().substr(0, f.files.front().find('/') + 1);
    std::string names;
    for (const std::string& file : f.files) names += (names.empty() ? "" : ", ") + esc(file.substr(sub.size()));
    h.Html(fmt::format("<li><code>{}</code>: {}</li>\n", esc(sub), names));
  }
  h.Html("</ul>\n");
  h.Html(fmt::format("<footer>Written by {} (<code>cascade report</code>).</footer>\n</body>\n</html>\n",
                     esc(extras.generator.empty() ? "cascade" : extras.generator)));
  return h.html();
}

}  // namespace

// ---- Config --------------------------------------------------------------------------------

ReportConfig FullReportConfig(double vx) {
  ReportConfig c;
  c.vx = vx;
  return c;
}

ReportConfig QuickReportConfig(double vx) {
  ReportConfig c = FullReportConfig(vx);
  c.quick = true;
  return c;
}

Report::Report(const ReportConfig& config, const robot::RobotDescription& robot)
    : config_(config), robot_(robot.name), planar_(robot.planar) {
  SuiteSettings settings;
  settings.quick = config.quick;
  settings.vx = config.vx;
  settings.robot = robot.name;
  settings.planar = robot.planar;
  settings.policy_path = config.policy_path;
  settings.progress_csv = config.progress_csv;
  suites_ = ReportSuites(settings);
}

// ---- Running -------------------------------------------------------------------------------

bool RunReport(const robot::RobotAsset& robot, const policy::Policy& policy, int threads, const ReportHooks& hooks,
               Report* report, std::string* error) {
  auto log = [&](const std::string& line) {
    if (hooks.log) hooks.log(line);
  };
  const std::vector<std::unique_ptr<Suite>>& suites = report->suites();
  // Every option is checked, and every input read, before the first simulation.
  for (const std::unique_ptr<Suite>& s : suites) {
    if (!s->Prepare(error)) return false;
  }
  // Each suite's runs, asked for once.
  std::vector<std::vector<Scenario>> scenarios(suites.size());
  for (size_t i = 0; i < suites.size(); ++i) {
    scenarios[i] = suites[i]->Scenarios();
    if (scenarios[i].empty()) log(suites[i]->Plan());
  }

  // The watched walks first, on this thread: they may be recorded.
  EvalOptions walk;
  walk.policy_path = report->config().policy_path;
  if (hooks.walk_observer) walk.observers = {hooks.walk_observer};
  std::vector<std::vector<EvalResult>> results(suites.size());
  for (size_t i = 0; i < suites.size(); ++i) {
    if (!suites[i]->watched()) continue;
    log(suites[i]->Plan() + (hooks.walk_observer ? ", with video" : ""));
    for (const Scenario& scenario : scenarios[i]) {
      EvalResult run;
      if (!RunScenario(robot, policy, scenario, walk, &run, error)) return false;
      results[i].push_back(std::move(run));
    }
  }

  // Everything else in one batch, in suite order.
  std::vector<Scenario> batch;
  std::vector<size_t> first(suites.size(), 0);  // Where each suite's runs start in the batch.
  BatchOptions options;
  std::string plans;
  for (size_t i = 0; i < suites.size(); ++i) {
    first[i] = batch.size();
    if (suites[i]->watched() || scenarios[i].empty()) continue;
    for (size_t k = 0; k < scenarios[i].size(); ++k) {
      if (suites[i]->KeepsTimeSeries(k)) options.keep_samples_of.push_back(batch.size());
      batch.push_back(std::move(scenarios[i][k]));
    }
    plans += (plans.empty() ? "" : ", ") + suites[i]->Plan();
  }
  double seconds = 0;
  for (const Scenario& s : batch) seconds += s.duration;
  const size_t ranks = static_cast<size_t>(parallel::Cluster::size());
  const int per_rank = parallel::ThreadsFor(threads, (batch.size() + ranks - 1) / ranks);
  log(fmt::format("sweeps: {}: {} runs, {:.0f} simulated seconds on {}{} threads", plans, batch.size(), seconds,
                  ranks > 1 ? fmt::format("{} ranks x ", ranks) : "", per_rank) +
      (ranks > 1 ? " (the progress shown is rank 0's share; then it waits for the other ranks)" : ""));
  options.threads = threads;
  options.eval.policy_path = report->config().policy_path;
  options.progress = hooks.progress;
  std::vector<EvalResult> runs;
  if (!RunBatch(robot, policy, batch, options, &runs, error)) return false;
  for (size_t i = 0; i < suites.size(); ++i) {
    if (!suites[i]->watched()) {
      const auto begin = runs.begin() + static_cast<long>(first[i]);
      const auto end = begin + static_cast<long>(scenarios[i].size());
      results[i].assign(std::make_move_iterator(begin), std::make_move_iterator(end));
    }
    suites[i]->Collect(std::move(results[i]));
  }
  return true;
}

// ---- Writing -------------------------------------------------------------------------------

Json ReportJson(const Report& r, const ReportExtras& extras) {
  Json j;
  j["format"] = "cascade-report";
  j["version"] = 1;
  j["robot"] = r.robot();
  j["planar"] = r.planar();
  j["policy"] = r.config().policy_path;
  j["quick"] = r.config().quick;
  if (!r.config().robot_set.empty()) j["robot_set"] = r.config().robot_set;
  for (const std::unique_ptr<Suite>& s : r.suites()) j[s->folder()] = s->Json();
  if (!extras.video_path.empty()) {
    j["video"] = {{"file", kWalkVideo}};
  } else {
    j["video"] = {{"skipped", true}, {"note", extras.video_note}};
  }
  return j;
}

bool WriteReport(const Report& r, const std::string& folder, const ReportExtras& extras,
                 std::vector<std::string>* warnings, std::string* error) {
  if (!MakeFolder(folder, error)) return false;
  std::vector<SuiteFiles> files(r.suites().size());
  for (size_t i = 0; i < r.suites().size(); ++i) {
    const Suite& s = *r.suites()[i];
    if (!s.WriteFiles(SuiteFolder(folder, s.folder(), warnings, error, &files[i]))) return false;
  }
  return io::WriteFileAtomically(folder + "/" + kReportJson, ReportJson(r, extras).dump(2) + "\n", error) &&
         io::WriteFileAtomically(folder + "/" + kReportHtml, ReportHtml(r, extras, files, folder, warnings), error);
}

}  // namespace cascade::eval
