// Tests for the evaluation report: a tiny but real report of the shipped Cassie policy
// has every section with its numbers and embedded plots, report.json has every number,
// every file the page lists exists, the learning curve comes from the file given, and the
// content does not depend on the thread count. The CLI's `cascade report --quick` with
// its video is tests/cli/cli_test.sh's report_quick.
#include "cascade/eval/report.h"

#include <fmt/core.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cascade/control/motion_policy.h"
#include "cascade/eval/suites/command_grid.h"
#include "cascade/eval/suites/learning_curve.h"
#include "cascade/eval/suites/limit_cycle.h"
#include "cascade/eval/suites/push_recovery.h"
#include "cascade/eval/suites/rough_terrain.h"
#include "cascade/eval/suites/slopes.h"
#include "cascade/eval/suites/speed_tracking.h"
#include "cascade/io/html.h"
#include "support/policies.h"
#include "support/robots.h"

namespace cascade::eval {
namespace {

using test::Cassie;
using test::StepInPlace;
const std::string kPoliciesDir = test::PoliciesDir();
const std::string kPolicyPath = test::StepInPlacePath();

// A report with every suite, each as small as still means something: a few seconds of
// simulation in all.
std::unique_ptr<Report> TinyReport(const std::string& progress_csv = "",
                                   const std::map<std::string, double>& robot_set = {}) {
  ReportConfig c = QuickReportConfig(0.1);
  c.policy_path = kPolicyPath;
  c.progress_csv = progress_csv;
  c.robot_set = robot_set;
  auto report = std::make_unique<Report>(c, Cassie().description);
  report->Get<SpeedTrackingSuite>().options().max_duration = 2.5;
  LimitCycleOptions& cycle = report->Get<LimitCycleSuite>().options();
  cycle.duration = 2.5;
  cycle.skip = 1;
  PushSweepOptions& push = report->Get<PushRecoverySuite>().options();
  push.settle = 1;
  push.observe = 0.5;
  push.directions = 2;
  push.magnitudes = {20, 4000};
  SlopeSuiteOptions& slopes = report->Get<SlopeSuite>().options();
  slopes.degrees = {0, 3};
  slopes.duration = 1;
  RoughSuiteOptions& rough = report->Get<RoughTerrainSuite>().options();
  rough.amplitudes = {0.02};
  rough.duration = 1;
  CommandGridOptions& grid = report->Get<CommandGridSuite>().options();
  grid.vx = {0, 0.1};
  grid.vy = {0, 0.05};
  grid.duration = 2.5;
  return report;
}

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

TEST(ReportConfigTest, QuickShrinksTheSweeps) {
  const Report full(FullReportConfig(0.4), Cassie().description), quick(QuickReportConfig(0.4), Cassie().description);
  EXPECT_FALSE(full.config().quick);
  EXPECT_TRUE(quick.config().quick);
  for (const Report* r : {&full, &quick}) {
    EXPECT_EQ(r->Get<LimitCycleSuite>().options().vx, 0.4);
    EXPECT_EQ(r->Get<PushRecoverySuite>().options().vx, 0.4);
    EXPECT_EQ(r->Get<SlopeSuite>().options().vx, 0.4);
    EXPECT_EQ(r->Get<RoughTerrainSuite>().options().vx, 0.4);
    EXPECT_EQ(r->Get<PushRecoverySuite>().options().directions, 8);
    EXPECT_EQ(r->Get<PushRecoverySuite>().options().push_duration, 0.1);
    EXPECT_EQ(r->Get<SpeedTrackingSuite>().options().scenario, "speed_profile");
  }
  EXPECT_EQ(full.Get<PushRecoverySuite>().options().magnitudes.size(), 10u);
  EXPECT_EQ(full.Get<SlopeSuite>().options().degrees.size(), 23u);  // 0 and 1..11 up and down.
  EXPECT_EQ(full.Get<LimitCycleSuite>().options().duration, 20);
  EXPECT_EQ(quick.Get<PushRecoverySuite>().options().magnitudes.size(), 3u);
  EXPECT_EQ(quick.Get<SlopeSuite>().options().degrees, (std::vector<double>{0, 5, 10, -5, -10}));
  EXPECT_LT(quick.Get<LimitCycleSuite>().options().duration, full.Get<LimitCycleSuite>().options().duration);
  EXPECT_LT(quick.Get<SlopeSuite>().options().duration, full.Get<SlopeSuite>().options().duration);
  EXPECT_EQ(quick.Get<SpeedTrackingSuite>().options().max_duration, 12);
  EXPECT_EQ(full.Get<SpeedTrackingSuite>().options().max_duration, 0) << "the whole profile";
  // The command grid: the suite's default, and 2 x 2 short cells when quick.
  const CommandGridOptions& full_grid = full.Get<CommandGridSuite>().options();
  const CommandGridOptions& quick_grid = quick.Get<CommandGridSuite>().options();
  EXPECT_EQ(full_grid.vx, CommandGridOptions().vx);
  EXPECT_EQ(full_grid.vy, CommandGridOptions().vy);
  EXPECT_EQ(full_grid.duration, 20);
  EXPECT_EQ(full_grid.tolerance, 0.1);
  EXPECT_EQ(quick_grid.vx.size() * quick_grid.vy.size(), 4u);
  EXPECT_LE(quick_grid.duration, 6);
  EXPECT_GT(quick_grid.duration, 2) << "longer than the 2 s before tracking counts";
  EXPECT_TRUE(full.Get<CommandGridSuite>().note().empty());
}

// The registry: every suite once, in the page's order, each with its own folder and anchor.
TEST(ReportConfigTest, EverySuiteOnceInPageOrder) {
  const Report report(FullReportConfig(), Cassie().description);
  std::vector<std::string> folders, anchors;
  for (const std::unique_ptr<Suite>& s : report.suites()) {
    folders.push_back(s->folder());
    anchors.push_back(s->anchor());
  }
  EXPECT_EQ(folders, (std::vector<std::string>{"speed_tracking", "limit_cycle", "push_recovery", "slopes",
                                               "rough_terrain", "command_grid", "learning_curve"}));
  EXPECT_EQ(anchors, (std::vector<std::string>{"speed", "cycle", "push", "slopes", "rough", "grid", "curve"}));
  int watched = 0;
  for (const std::unique_ptr<Suite>& s : report.suites()) watched += s->watched() ? 1 : 0;
  EXPECT_EQ(watched, 1) << "one walk for the video";
  EXPECT_TRUE(report.Get<LimitCycleSuite>().watched());
}

// A planar robot (Rabbit walks forward only) gets the forward-only grid, and the report
// says why; a 3D robot keeps the default.
TEST(ReportConfigTest, PlanarRobotGetsAForwardGrid) {
  const robot::RobotAsset rabbit = test::LoadAsset("rabbit");
  ASSERT_TRUE(rabbit.description.planar);
  const Report full_report(FullReportConfig(), rabbit.description);
  const CommandGridOptions& full = full_report.Get<CommandGridSuite>().options();
  EXPECT_EQ(full.vx, (std::vector<double>{0.2, 0.5, 0.8}));
  EXPECT_EQ(full.vy, (std::vector<double>{0}));
  EXPECT_EQ(full.duration, 20);
  EXPECT_EQ(full_report.Get<CommandGridSuite>().note(),
            "rabbit is planar: the grid commands v_x = 0.2, 0.5, 0.8 m/s with v_y = 0 (the default "
            "grid for a planar robot)");
  const Report quick_report(QuickReportConfig(), rabbit.description);
  const CommandGridOptions& quick = quick_report.Get<CommandGridSuite>().options();
  EXPECT_EQ(quick.vx, (std::vector<double>{0.2, 0.8}));
  EXPECT_EQ(quick.vy, (std::vector<double>{0}));
  EXPECT_EQ(quick.duration,
            Report(QuickReportConfig(), Cassie().description).Get<CommandGridSuite>().options().duration);

  const Report cassie_report(FullReportConfig(), Cassie().description);
  const CommandGridOptions& cassie = cassie_report.Get<CommandGridSuite>().options();
  EXPECT_EQ(cassie.vx, CommandGridOptions().vx);
  EXPECT_EQ(cassie.vy, CommandGridOptions().vy);
  EXPECT_TRUE(cassie_report.Get<CommandGridSuite>().note().empty());
}

class ReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    report_ = TinyReport(kPoliciesDir + "/rabbit_progress.csv").release();  // Any progress.csv will do.
    std::vector<std::string> lines;
    ReportHooks hooks;
    hooks.log = [&](const std::string& line) { lines.push_back(line); };
    std::string error;
    ASSERT_TRUE(RunReport(Cassie(), StepInPlace(), 2, hooks, report_, &error)) << error;
    ASSERT_GE(lines.size(), 3u) << "the report says what it is doing";
  }
  static void TearDownTestSuite() {
    delete report_;
    report_ = nullptr;
  }
  static Report* report_;
};
Report* ReportTest::report_ = nullptr;

TEST_F(ReportTest, RunsEverySuite) {
  const Report& r = *report_;
  EXPECT_EQ(r.robot(), "cassie");
  const SpeedTrackingResult& speed = r.Get<SpeedTrackingSuite>().result();
  EXPECT_EQ(speed.run.summary.scenario, "speed_profile");
  EXPECT_EQ(speed.run.summary.duration_s, 2.5);
  EXPECT_FALSE(speed.run.samples.empty()) << "the Fig. 7 plot needs the time series";
  const LimitCycleResult& cycle = r.Get<LimitCycleSuite>().result();
  EXPECT_EQ(cycle.joints.size(), 10u);
  EXPECT_FALSE(cycle.run.samples.empty()) << "the phase portraits need the time series";
  const PushSweepResult& push = r.Get<PushRecoverySuite>().result();
  ASSERT_EQ(push.cells.size(), 2u);
  EXPECT_EQ(push.cells[0].size(), 2u);
  EXPECT_TRUE(push.cells[0][0].survived);
  EXPECT_FALSE(push.cells[0][1].survived);
  EXPECT_EQ(r.Get<SlopeSuite>().result().runs.size(), 2u);
  EXPECT_EQ(r.Get<RoughTerrainSuite>().result().runs.size(), 1u);
  const CommandGridResult& grid = r.Get<CommandGridSuite>().result();
  ASSERT_EQ(grid.cells.size(), 2u);
  ASSERT_EQ(grid.cells[1].size(), 2u);
  EXPECT_EQ(grid.cells_total, 4);
  EXPECT_EQ(grid.cells[1][0].vx, 0.1);
  EXPECT_EQ(grid.cells[1][1].vy, 0.05);
  for (const std::vector<CommandCell>& row : grid.cells) {
    for (const CommandCell& c : row) {
      EXPECT_GT(c.steps, 0);
      EXPECT_LE(c.time_survived_s, 2.5 + 1e-9);
    }
  }
  ASSERT_TRUE(r.Get<LearningCurveSuite>().have_curve());
  EXPECT_EQ(r.Get<LearningCurveSuite>().curve().update.size(), 934u);
}

// The page is one file with everything in it: every section, the numbers, the plots as
// data URIs, and no reference to a file it would need to display.
TEST_F(ReportTest, WritesASelfContainedPageAndEveryNumber) {
  test::TempDir dir;
  const std::string out = dir / "report";
  // Any bytes stand in for the video here; the CLI test records a real one.
  const std::string video = dir / "walk.mp4";
  test::WriteText(video, std::string("\0\0\0\x18"
                                     "ftypmp42 fake video",
                                     23));
  ReportExtras extras;
  extras.video_path = video;
  extras.generator = "cascade test";
  std::vector<std::string> warnings;
  std::string error;
  ASSERT_TRUE(WriteReport(*report_, out, extras, &warnings, &error)) << error;
  EXPECT_TRUE(warnings.empty()) << warnings.front();

  const std::string html = test::ReadText(out + "/" + kReportHtml);
  for (const char* id :
       {"glance", "contents", "video", "speed", "cycle", "push", "slopes", "rough", "grid", "curve", "files"}) {
    EXPECT_NE(html.find(std::string("id=\"") + id + "\""), std::string::npos) << id;
    if (std::string(id) != "glance" && std::string(id) != "contents") {
      EXPECT_NE(html.find(std::string("href=\"#") + id + "\""), std::string::npos) << "contents links " << id;
    }
  }
  for (const char* title : {"Speed tracking (Fig. 7)", "Limit cycles (Fig. 8)", "Push recovery (Figs. 11-12)",
                            "Slopes (VI-B-3)", "Rough terrain (Fig. 14)", "Command grid", "Learning curve (Fig. 6)"}) {
    EXPECT_NE(html.find(title), std::string::npos) << title;
  }
  EXPECT_NE(html.find("<h1>Evaluation report: cassie</h1>"), std::string::npos);
  EXPECT_NE(html.find(io::HtmlEscape(kPolicyPath)), std::string::npos);
  // Seven plots: velocity (Fig. 7), phase portraits, push grid, slopes, rough, command grid, learning curve.
  EXPECT_EQ(Count(html, "src=\"data:image/png;base64,iVBORw0KGgo"), 7u);
  EXPECT_NE(html.find("src=\"data:video/mp4;base64," + io::Base64Encode(test::ReadText(video)) + "\""),
            std::string::npos);
  EXPECT_EQ(Count(html, "<table>"), 9u);  // At a glance, speed, limit cycle (2), push, slopes, rough, grid, curve.
  // Nothing is loaded from elsewhere: every src is a data URI. (Found by hand: std::regex
  // recurses per character and overflows the stack on a megabyte of base64.)
  for (size_t at = html.find("src=\""); at != std::string::npos; at = html.find("src=\"", at + 1)) {
    EXPECT_EQ(html.compare(at + 5, 5, "data:"), 0) << html.substr(at, 60);
  }
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  // The push table shows each cell.
  EXPECT_NE(html.find("<td class=\"ok\">ok</td>"), std::string::npos);
  EXPECT_NE(html.find("<td class=\"fell\">fell "), std::string::npos);
  // The command grid: a line at a glance, and a table of v_x rows by v_y columns whose
  // cells say walked or fell and mark those within tolerance.
  const CommandGridResult& g = report_->Get<CommandGridSuite>().result();
  EXPECT_NE(html.find(fmt::format("<td>Command grid</td><td>{}/4 commands walked 2.5 s, {}/4 within 0.1 m/s at every "
                                  "step; worst rms ",
                                  g.walked, g.within_tolerance)),
            std::string::npos);
  const size_t grid_at = html.find("<h2 id=\"grid\">");
  ASSERT_NE(grid_at, std::string::npos);
  const std::string grid = html.substr(grid_at, html.find("<h2 id=\"curve\">") - grid_at);
  EXPECT_NE(grid.find("<tr><th>v_x \\ v_y</th><th>v_y = 0 m/s</th><th>v_y = 0.05 m/s</th></tr>"), std::string::npos);
  EXPECT_NE(grid.find("<tr><td>v_x = 0 m/s</td>"), std::string::npos);
  EXPECT_NE(grid.find("<tr><td>v_x = 0.1 m/s</td>"), std::string::npos);
  EXPECT_EQ(Count(grid, "<td class=\"ok\">walked, within tolerance<br>rms "), static_cast<size_t>(g.within_tolerance));
  EXPECT_EQ(Count(grid, "<td class=\"off\">walked<br>rms "), static_cast<size_t>(g.walked - g.within_tolerance));
  EXPECT_EQ(Count(grid, "<td class=\"fell\">fell at "), static_cast<size_t>(g.cells_total - g.walked));
  const CommandCell& c00 = g.cells[0][0];
  if (c00.survived) {
    EXPECT_NE(grid.find(fmt::format("rms {:.3f} / {:.3f}<br>max {:.3f} / {:.3f}<br>step {:.3f} s, guard {:.0f}%<br>"
                                    "clearance {:.3f} m, pelvis {:.3f} m</td>",
                                    c00.vx_rmse, c00.vy_rmse, c00.vx_max_error, c00.vy_max_error,
                                    c00.gait.mean_step_duration_s, 100 * c00.gait.GuardFraction(),
                                    c00.gait.median_swing_clearance_m, c00.gait.mean_pelvis_height_m)),
              std::string::npos);
    EXPECT_GT(c00.gait.steps, 0);
  }
  EXPECT_NE(grid.find("data:image/png;base64,"), std::string::npos) << "the heat map";

  const nlohmann::json j = nlohmann::json::parse(test::ReadText(out + "/" + kReportJson));
  EXPECT_EQ(j["format"], "cascade-report");
  EXPECT_EQ(j["robot"], "cassie");
  EXPECT_EQ(j["policy"], kPolicyPath);
  EXPECT_FALSE(j.contains("robot_set")) << "only a policy trained with a robot_set has one";
  EXPECT_EQ(html.find("runs with the robot.toml values"), std::string::npos);
  for (const char* key :
       {"speed_tracking", "limit_cycle", "push_recovery", "slopes", "rough_terrain", "learning_curve", "video"}) {
    ASSERT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["speed_tracking"]["summary"]["scenario"], "speed_profile");
  EXPECT_EQ(j["limit_cycle"]["joints"].size(), 10u);
  EXPECT_EQ(j["push_recovery"]["directions"].size(), 2u);
  EXPECT_EQ(j["push_recovery"]["directions"][0]["cells"].size(), 2u);
  EXPECT_EQ(j["push_recovery"]["directions"][1]["direction"], "backward");
  EXPECT_EQ(j["push_recovery"]["body"], "pelvis");
  EXPECT_EQ(j["push_recovery"]["directions"][0]["max_survived_impulse_ns"], 2.0);
  EXPECT_EQ(j["slopes"]["runs"].size(), 2u);
  EXPECT_EQ(j["slopes"]["runs"][1]["degrees"], 3.0);
  EXPECT_EQ(j["rough_terrain"]["runs"][0]["amplitude_m"], 0.02);
  EXPECT_EQ(j["learning_curve"]["updates"], 934);
  const nlohmann::json& jg = j["command_grid"];
  EXPECT_EQ(jg["folder"], "command_grid");
  EXPECT_EQ(jg["vx"], (std::vector<double>{0, 0.1}));
  EXPECT_EQ(jg["vy"], (std::vector<double>{0, 0.05}));
  EXPECT_EQ(jg["duration_s"], 2.5);
  EXPECT_EQ(jg["tolerance_m_s"], 0.1);
  EXPECT_EQ(jg["note"], "");
  EXPECT_EQ(jg["cells_total"], 4);
  EXPECT_EQ(jg["walked"], g.walked);
  EXPECT_EQ(jg["within_tolerance"], g.within_tolerance);
  ASSERT_EQ(jg["cells"].size(), 4u);
  EXPECT_EQ(jg["cells"][1]["vx"], 0.0);
  EXPECT_EQ(jg["cells"][1]["vy"], 0.05);
  EXPECT_EQ(jg["cells"][2]["vx"], 0.1);
  for (const char* key : {"survived", "time_survived_s", "steps", "tracked_steps", "vx_rmse", "vy_rmse", "vx_max_error",
                          "vy_max_error", "within_tolerance"}) {
    EXPECT_TRUE(jg["cells"][3].contains(key)) << key;
  }
  EXPECT_EQ(jg["cells"][3]["steps"], g.cells[1][1].steps);
  EXPECT_EQ(jg["cells"][3]["within_tolerance"], g.cells[1][1].within_tolerance);
  EXPECT_EQ(jg["cells"][0]["gait"]["steps"], g.cells[0][0].gait.steps);
  EXPECT_EQ(jg["cells"][0]["gait"]["guard_fraction"], g.cells[0][0].gait.GuardFraction());
  // command_grid.csv: a header and one row per cell, vx-major.
  const std::string csv = test::ReadText(out + "/command_grid/command_grid.csv");
  std::vector<std::string> lines;
  std::stringstream csv_lines(csv);
  for (std::string line; std::getline(csv_lines, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 5u) << csv;
  EXPECT_EQ(lines[0],
            "vx_index,vy_index,vx,vy,survived,time_survived_s,steps,tracked_steps,vx_rmse,vy_rmse,"
            "vx_max_error,vy_max_error,within_tolerance,steps_ended_by_guard,mean_step_s,"
            "median_swing_clearance_m,mean_pelvis_height_m");
  EXPECT_EQ(lines[2].rfind("0,1,0,0.05,", 0), 0u) << lines[2];
  EXPECT_EQ(lines[3].rfind("1,0,0.1,0,", 0), 0u) << lines[3];
  EXPECT_EQ(j["video"]["file"], kWalkVideo);

  // Every file the page lists is there.
  const std::string files = html.substr(html.find("<h2 id=\"files\">"));
  // Items "<li><code>FOLDER/</code>: a, b, c</li>" (found by hand: GCC 12 warns falsely
  // inside std::regex in a sanitizer build).
  int folders = 0;
  const std::string open = "<li><code>", middle = "/</code>: ", close = "</li>";
  for (size_t at = files.find(open); at != std::string::npos; at = files.find(open, at + 1)) {
    const size_t code_end = files.find(middle, at);
    const size_t item_end = files.find(close, at);
    if (code_end == std::string::npos || item_end == std::string::npos || code_end > item_end) continue;
    const std::string folder = files.substr(at + open.size(), code_end - at - open.size()) + "/";
    if (folder.find_first_not_of("abcdefghijklmnopqrstuvwxyz_/") != std::string::npos) continue;
    ++folders;
    std::stringstream names(files.substr(code_end + middle.size(), item_end - code_end - middle.size()));
    for (std::string name; std::getline(names, name, ',');) {
      if (name.front() == ' ') name.erase(0, 1);
      EXPECT_TRUE(std::filesystem::is_regular_file(out + "/" + folder + name)) << folder + name;
    }
  }
  EXPECT_EQ(folders, 7);
  for (const char* file : {"push_recovery/push_grid.csv", "push_recovery/push_limits.csv", "slopes/slopes.csv",
                           "rough_terrain/rough_terrain.csv", "limit_cycle/limit_cycle.csv",
                           "learning_curve/learning_curve.csv", "speed_tracking/summary.json",
                           "command_grid/command_grid.csv", "command_grid/command_grid.png", "command_grid/plots.gp"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(out + "/" + file)) << file;
  }
  // Rabbit's progress.csv evaluates every 2nd update: the evaluation line must skip the
  // nan rows rather than break at each of them (it then draws nothing).
  EXPECT_NE(test::ReadText(out + "/learning_curve/plots.gp").find("set datafile missing 'nan'"), std::string::npos);
  // No leftovers of the atomic writes.
  for (const auto& entry : std::filesystem::recursive_directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    EXPECT_EQ(name.find(".tmp."), std::string::npos) << name;
    EXPECT_EQ(name.find(".part"), std::string::npos) << name;
  }
}

TEST_F(ReportTest, SaysWhatIsMissing) {
  LearningCurveSuite& curve = report_->Get<LearningCurveSuite>();
  curve.Skip("no training progress.csv found for this policy");
  test::TempDir dir;
  ReportExtras extras;
  extras.video_note = "not recorded (--no-video)";
  std::vector<std::string> warnings;
  std::string error;
  ASSERT_TRUE(WriteReport(*report_, dir / "r", extras, &warnings, &error)) << error;
  ASSERT_TRUE(curve.Prepare(&error)) << error;  // The curve back, for the other tests.
  ASSERT_TRUE(curve.have_curve());
  const std::string html = test::ReadText(dir / "r/report.html");
  EXPECT_NE(html.find("no video: not recorded (--no-video)"), std::string::npos);
  EXPECT_NE(html.find("skipped: no training progress.csv found for this policy"), std::string::npos);
  EXPECT_EQ(Count(html, "data:image/png;base64,"), 6u);
  EXPECT_EQ(html.find("data:video/mp4"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "r/learning_curve"));
  const nlohmann::json j = nlohmann::json::parse(test::ReadText(dir / "r/report.json"));
  EXPECT_EQ(j["learning_curve"]["skipped"], true);
  EXPECT_EQ(j["video"]["skipped"], true);
}

// How the grid was chosen (e.g. a planar robot's default) is on the page and in report.json.
TEST_F(ReportTest, ShowsHowTheGridWasChosen) {
  const std::string note = "testbot is planar: the grid commands v_x = 0, 0.1 m/s with v_y = 0";
  std::string& grid_note = report_->Get<CommandGridSuite>().note();
  grid_note = note;
  test::TempDir dir;
  std::vector<std::string> warnings;
  std::string error;
  const bool written = WriteReport(*report_, dir / "r", {}, &warnings, &error);
  grid_note.clear();
  ASSERT_TRUE(written) << error;
  const std::string html = test::ReadText(dir / "r/report.html");
  const size_t grid_at = html.find("<h2 id=\"grid\">");
  ASSERT_NE(grid_at, std::string::npos);
  EXPECT_NE(
      html.find("<p class=\"warn\">testbot is planar: the grid commands v_x = 0, 0.1 m/s with v_y = 0.</p>", grid_at),
      std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(test::ReadText(dir / "r/report.json"));
  EXPECT_EQ(j["command_grid"]["note"], note);
}

// A policy trained with a robot_set runs on the robot with those values, and its report
// says which (the page and report.json), so its numbers can be told from the file's robot's.
TEST(ReportRobotSetTest, TheReportNamesTheValuesTheRobotRunsWith) {
  const std::unique_ptr<Report> report =
      TinyReport("", {{"gait.min_phase", 0.65}, {"regulator.velocity_window", 0.01}});
  std::string error;
  ASSERT_TRUE(RunReport(Cassie(), StepInPlace(), 2, {}, report.get(), &error)) << error;
  const nlohmann::ordered_json j = ReportJson(*report, {});
  ASSERT_TRUE(j.contains("robot_set"));
  EXPECT_EQ(j["robot_set"]["gait.min_phase"], 0.65);
  EXPECT_EQ(j["robot_set"]["regulator.velocity_window"], 0.01);
  EXPECT_EQ(j["robot_set"].size(), 2u);
  test::TempDir dir;
  std::vector<std::string> warnings;
  ASSERT_TRUE(WriteReport(*report, dir / "r", {}, &warnings, &error)) << error;
  EXPECT_NE(test::ReadText(dir / "r/report.html")
                .find("cassie runs with the robot.toml values the policy was trained with: <code>gait.min_phase = "
                      "0.65</code>, <code>regulator.velocity_window = 0.01</code>"),
            std::string::npos);
}

// Reproducible: the same inputs give the same report, whatever the thread count.
TEST_F(ReportTest, DoesNotDependOnTheThreadCount) {
  std::unique_ptr<Report> one = TinyReport(kPoliciesDir + "/rabbit_progress.csv");
  std::string error;
  ASSERT_TRUE(RunReport(Cassie(), StepInPlace(), 1, {}, one.get(), &error)) << error;
  EXPECT_EQ(ReportJson(*one, {}).dump(), ReportJson(*report_, {}).dump());
}

// A suite is a plugin: one class, and the report runs it, lists it, gives it a section, a
// line at a glance, its folder and its entry of report.json, with nothing else changed.
class StandStillSuite : public Suite {
 public:
  std::string folder() const override { return "stand_still"; }
  std::string anchor() const override { return "still"; }
  std::string title() const override { return "Standing <still> & steady"; }  // Escaped where shown.
  bool Prepare(std::string* /*error*/) override {
    prepared = true;
    return true;
  }
  std::string Plan() const override { return "1 zero-command walk"; }
  std::vector<Scenario> Scenarios() const override {
    Scenario s;
    s.name = "stand_still";
    s.duration = 1;
    s.command = {{.t = 0, .vx = 0, .vy = 0}};
    return {s};
  }
  void Collect(std::vector<EvalResult> runs) override {
    ASSERT_EQ(runs.size(), 1u);
    summary = runs[0].summary;
  }
  std::string Glance() const override { return fmt::format("{} steps in {:g} s", summary.steps, summary.duration_s); }
  nlohmann::ordered_json Json() const override { return {{"folder", folder()}, {"steps", summary.steps}}; }
  bool WriteFiles(const SuiteFolder& folder) const override {
    return folder.Text("still.csv", fmt::format("steps\n{}\n", summary.steps));
  }
  void Section(const SuiteFiles& files, Page* page) const override {
    page->Note(fmt::format("<b>{}</b> files", files.files.size()));
  }

  bool prepared = false;
  Summary summary;
};

TEST(ReportPluginTest, AnAddedSuiteIsRunListedAndWritten) {
  std::unique_ptr<Report> report = TinyReport();
  // The registry's suites as small as they go, so the test is about the added one.
  report->Get<PushRecoverySuite>().options().directions = 1;
  report->Get<PushRecoverySuite>().options().magnitudes = {20};
  report->Get<SlopeSuite>().options().degrees = {0};
  report->Get<CommandGridSuite>().options().vx = {0};
  report->Get<CommandGridSuite>().options().vy = {0};
  report->Get<CommandGridSuite>().options().duration = 1;
  auto added = std::make_unique<StandStillSuite>();
  StandStillSuite* still = added.get();
  report->Add(std::move(added));
  std::vector<std::string> lines;
  ReportHooks hooks;
  hooks.log = [&](const std::string& line) { lines.push_back(line); };
  std::string error;
  ASSERT_TRUE(RunReport(Cassie(), StepInPlace(), 2, hooks, report.get(), &error)) << error;
  EXPECT_TRUE(still->prepared);
  EXPECT_EQ(still->summary.scenario, "stand_still");
  EXPECT_EQ(still->summary.duration_s, 1);
  bool planned = false;
  for (const std::string& line : lines) planned = planned || line.find("1 zero-command walk") != std::string::npos;
  EXPECT_TRUE(planned) << "its runs are in the batch's log line";

  test::TempDir dir;
  std::vector<std::string> warnings;
  ASSERT_TRUE(WriteReport(*report, dir / "r", {}, &warnings, &error)) << error;
  const std::string html = test::ReadText(dir / "r/report.html");
  const std::string title = "Standing &lt;still&gt; &amp; steady";
  EXPECT_NE(html.find("<li><a href=\"#still\">" + title + "</a></li>"), std::string::npos) << "in the contents";
  EXPECT_NE(html.find("<td>" + title + "</td><td>" + still->Glance() + "</td>"), std::string::npos) << "at a glance";
  const size_t section = html.find("<h2 id=\"still\">" + title + "</h2>\n<div class=\"note\"><b>1</b> files</div>");
  EXPECT_NE(section, std::string::npos);
  EXPECT_LT(section, html.find("<h2 id=\"files\">")) << "after the registry's suites, before the files";
  EXPECT_GT(section, html.find("<h2 id=\"curve\">"));
  EXPECT_NE(html.find("<li><code>stand_still/</code>: still.csv</li>"), std::string::npos);
  EXPECT_EQ(test::ReadText(dir / "r/stand_still/still.csv"), fmt::format("steps\n{}\n", still->summary.steps));
  const nlohmann::json j = nlohmann::json::parse(test::ReadText(dir / "r/report.json"));
  EXPECT_EQ(j["stand_still"]["steps"], still->summary.steps);
  EXPECT_EQ(j["stand_still"]["folder"], "stand_still");
}

TEST(ReportErrorsTest, RejectsBadInputBeforeRunning) {
  std::string error;
  int logged = 0;
  ReportHooks hooks;
  hooks.log = [&](const std::string&) { ++logged; };
  std::unique_ptr<Report> r = TinyReport();
  r->Get<PushRecoverySuite>().options().magnitudes = {};
  EXPECT_FALSE(RunReport(Cassie(), StepInPlace(), 1, hooks, r.get(), &error));
  EXPECT_EQ(error, "push sweep: no force magnitudes");
  EXPECT_EQ(logged, 0) << "nothing ran";
  r = TinyReport();
  r->Get<CommandGridSuite>().options().vy = {};
  EXPECT_FALSE(RunReport(Cassie(), StepInPlace(), 1, hooks, r.get(), &error));
  EXPECT_EQ(error, "command grid: no vy commands");
  r->Get<CommandGridSuite>().options().vy = {0};
  r->Get<CommandGridSuite>().options().tolerance = -1;
  EXPECT_FALSE(RunReport(Cassie(), StepInPlace(), 1, hooks, r.get(), &error));
  EXPECT_EQ(error, "command grid: tolerance must be >= 0 m/s (got -1)");
  r = TinyReport();
  r->Get<LimitCycleSuite>().options().skip = 3;
  EXPECT_FALSE(RunReport(Cassie(), StepInPlace(), 1, hooks, r.get(), &error));
  EXPECT_EQ(error, "limit cycle: skip must be in [0, duration = 2.5) s (got 3)");
  EXPECT_EQ(logged, 0) << "nothing ran";

  // An explicit progress file must be readable; the error names it.
  test::TempDir dir;
  test::WriteText(dir / "bad.csv", "update,episodes\n1,2\n");
  r = TinyReport(dir / "bad.csv");
  EXPECT_FALSE(RunReport(Cassie(), StepInPlace(), 1, hooks, r.get(), &error));
  EXPECT_EQ(error, (dir / "bad.csv") + ":1: no column 'sim_steps' (not a cascade train progress.csv?)");
}

}  // namespace
}  // namespace cascade::eval
