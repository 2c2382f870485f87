#include "cascade/eval/suites/learning_curve.h"

#include <fmt/core.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cascade/io/files.h"
#include "cascade/io/plot.h"

namespace cascade::eval {
namespace {

std::string Trimmed(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return s.substr(b, e - b);
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(Trimmed(field));
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

// A whole field as a number; strtod reads "nan" and "inf" too.
bool ParseNumber(const std::string& field, double* out) {
  if (field.empty()) return false;
  char* end = nullptr;
  *out = std::strtod(field.c_str(), &end);
  return end == field.c_str() + field.size();
}

}  // namespace

bool ReadLearningCurve(const std::string& path, LearningCurve* out, std::string* error) {
  std::string text;
  if (!io::ReadFile(path, &text, error)) return false;
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || Trimmed(line).empty()) {
    *error = path + ": empty (expected a progress.csv header line)";
    return false;
  }
  const std::vector<std::string> header = SplitCsv(Trimmed(line));
  LearningCurve c;
  c.path = path;
  const std::pair<const char*, std::vector<double>*> wanted[] = {
      {"update", &c.update},           {"episodes", &c.episodes},
      {"sim_steps", &c.sim_steps},     {"wall_seconds", &c.wall_seconds},
      {"return_mean", &c.return_mean}, {"return_max", &c.return_max},
      {"return_min", &c.return_min},   {"eval_return", &c.eval_return}};
  std::vector<size_t> columns;
  for (const auto& [name, column] : wanted) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) {
      *error = fmt::format("{}:1: no column '{}' (not a cascade train progress.csv?)", path, name);
      return false;
    }
    columns.push_back(static_cast<size_t>(it - header.begin()));
  }
  for (int number = 2; std::getline(in, line); ++number) {
    line = Trimmed(line);
    if (line.empty()) continue;
    const std::vector<std::string> fields = SplitCsv(line);
    if (fields.size() != header.size()) {
      *error = fmt::format("{}:{}: {} fields, the header has {}", path, number, fields.size(), header.size());
      return false;
    }
    for (size_t k = 0; k < columns.size(); ++k) {
      double x = 0;
      if (!ParseNumber(fields[columns[k]], &x)) {
        *error = fmt::format("{}:{}: {}: '{}' is not a number", path, number, wanted[k].first, fields[columns[k]]);
        return false;
      }
      wanted[k].second->push_back(x);
    }
    const size_t n = c.update.size();
    if (!std::isfinite(c.update.back()) || (n > 1 && !(c.update[n - 1] > c.update[n - 2]))) {
      *error = fmt::format("{}:{}: update {} does not follow update {}", path, number, c.update.back(),
                           n > 1 ? c.update[n - 2] : 0.0);
      return false;
    }
  }
  if (c.update.empty()) {
    *error = path + ": no update rows after the header";
    return false;
  }
  *out = std::move(c);
  return true;
}

std::string FindProgressCsv(const std::string& policy_path, std::string* searched) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path policy(policy_path);
  const fs::path folder = policy.parent_path();
  std::vector<std::string> looked;
  auto exists = [&](const fs::path& p) { return fs::is_regular_file(p, ec); };

  std::string text, ignored;
  if (io::ReadFile(policy_path, &text, &ignored)) {
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_object() && j.contains("metadata") && j["metadata"].is_object() && j["metadata"].contains("progress") &&
        j["metadata"]["progress"].is_string()) {
      const fs::path named = j["metadata"]["progress"].get<std::string>();
      const fs::path resolved = named.is_absolute() ? named : folder / named;
      if (exists(resolved)) return resolved.string();
      looked.push_back(resolved.string() + " (named by the policy's metadata)");
    }
  }
  const fs::path sibling = folder / (policy.stem().string() + "_progress.csv");
  if (exists(sibling)) return sibling.string();
  looked.push_back(sibling.string());
  // A training run folder (trainer.h): best.json and latest.json sit next to progress.csv.
  const fs::path run_progress = folder / "progress.csv";
  if (exists(folder / "checkpoint.json") || policy.filename() == "best.json" || policy.filename() == "latest.json") {
    if (exists(run_progress)) return run_progress.string();
    looked.push_back(run_progress.string());
  }
  if (searched) {
    *searched = "";
    for (const std::string& l : looked) *searched += (searched->empty() ? "" : ", ") + l;
  }
  return "";
}

LearningCurveSummary SummarizeLearningCurve(const LearningCurve& c) {
  LearningCurveSummary s;
  s.updates = static_cast<int>(c.update.size());
  if (c.update.empty()) return s;
  s.episodes = c.episodes.back();
  s.sim_steps = c.sim_steps.back();
  s.wall_seconds = c.wall_seconds.back();
  s.final_return_mean = c.return_mean.back();
  for (size_t i = 0; i < c.eval_return.size(); ++i) {
    if (std::isfinite(c.eval_return[i]) && !(c.eval_return[i] <= s.best_eval_return)) {
      s.best_eval_return = c.eval_return[i];
      s.best_eval_update = c.update[i];
    }
  }
  return s;
}

// ---- The report's suite --------------------------------------------------------------------

LearningCurveSuite::LearningCurveSuite(const SuiteSettings& settings)
    : policy_path_(settings.policy_path), progress_csv_(settings.progress_csv), robot_(settings.robot) {}

void LearningCurveSuite::Skip(const std::string& note) {
  have_curve_ = false;
  curve_ = {};
  note_ = note;
}

bool LearningCurveSuite::Prepare(std::string* error) {
  // An explicit file must be right; one found by convention that is broken is only noted.
  std::string searched;
  const std::string csv = !progress_csv_.empty() ? progress_csv_ : FindProgressCsv(policy_path_, &searched);
  if (csv.empty()) {
    Skip("no training progress.csv found for this policy (looked for " + searched + "; pass --progress FILE)");
    return true;
  }
  std::string problem;
  if (ReadLearningCurve(csv, &curve_, &problem)) {
    have_curve_ = true;
  } else if (!progress_csv_.empty()) {
    *error = problem;
    return false;
  } else {
    Skip("the progress file next to the policy cannot be read: " + problem);
  }
  return true;
}

std::string LearningCurveSuite::Plan() const {
  return have_curve_ ? "learning curve: " + curve_.path + fmt::format(" ({} updates)", curve_.update.size())
                     : "learning curve: skipped (" + note_ + ")";
}

std::string LearningCurveSuite::Glance() const {
  if (!have_curve_) return "skipped: " + note_;
  const LearningCurveSummary s = SummarizeLearningCurve(curve_);
  return fmt::format("{} updates, {:.3g} simulation steps, {:.1f} min; best evaluation return {} (update {:g})",
                     s.updates, s.sim_steps, s.wall_seconds / 60, Fixed(s.best_eval_return, 1), s.best_eval_update);
}

nlohmann::ordered_json LearningCurveSuite::Json() const {
  if (!have_curve_) return {{"skipped", true}, {"note", note_}};
  const LearningCurveSummary s = SummarizeLearningCurve(curve_);
  return {{"folder", folder()},
          {"progress_csv", curve_.path},
          {"updates", s.updates},
          {"episodes", s.episodes},
          {"sim_steps", s.sim_steps},
          {"wall_seconds", s.wall_seconds},
          {"best_eval_return", JsonNumber(s.best_eval_return)},
          {"best_eval_update", JsonNumber(s.best_eval_update)},
          {"final_return_mean", JsonNumber(s.final_return_mean)}};
}

namespace {

std::string CurveCsv(const LearningCurve& c) {
  std::string out = "update,wall_minutes,episodes,return_mean,return_max,return_min,eval_return\n";
  auto it = std::back_inserter(out);
  for (size_t i = 0; i < c.update.size(); ++i) {
    fmt::format_to(it, "{:g},{:.4f},{:g},{:.6g},{:.6g},{:.6g},{:.6g}\n", c.update[i], c.wall_seconds[i] / 60,
                   c.episodes[i], c.return_mean[i], c.return_max[i], c.return_min[i], c.eval_return[i]);
  }
  return out;
}

}  // namespace

bool LearningCurveSuite::WriteFiles(const SuiteFolder& folder) const {
  if (!have_curve_) return true;
  if (!folder.Text("learning_curve.csv", CurveCsv(curve_))) return false;
  // Fig. 6: return against updates and against wall time, side by side.
  std::string gp = PlotHeader("the learning curve (Fig. 6) from learning_curve.csv");
  gp += io::GnuplotPngTerminal(1400, 520);
  gp += "set output 'learning_curve.png.part'\n";
  gp += fmt::format("set multiplot layout 1,2 title {} noenhanced\n",
                    io::GnuplotQuote(fmt::format("{}: Evolution Strategies training, {}", robot_,
                                                 std::filesystem::path(curve_.path).filename().string())));
  gp += "set key top left\nset ylabel 'return'\nset style fill transparent solid 0.25 noborder\n";
  // Rows without an evaluation (eval_every > 1) hold nan: skipped, so the evaluation line
  // stays joined instead of breaking at every other point.
  gp += "set datafile missing 'nan'\n";
  for (const auto& [x, label] : {std::pair<int, const char*>{1, "update"}, {2, "wall time (min)"}}) {
    gp += fmt::format("set xlabel '{}'\n", label);
    gp += fmt::format(
        "plot 'learning_curve.csv' skip 1 using {0}:6:5 with filledcurves lc rgb '#9ecae1' title "
        "'candidates min-max', \\\n"
        "     '' skip 1 using {0}:4 with lines lw 1.5 lc rgb '#2171b5' title 'candidates mean', \\\n"
        "     '' skip 1 using {0}:7 with lines lw 2 lc rgb '#d94801' title 'evaluation return'\n",
        x);
  }
  gp += "unset multiplot\n";
  return folder.Plot("plots.gp", gp, {"learning_curve.png"});
}

void LearningCurveSuite::Section(const SuiteFiles& files, Page* page) const {
  if (!have_curve_) {
    page->Warn("skipped: " + note_);
    return;
  }
  const LearningCurveSummary s = SummarizeLearningCurve(curve_);
  page->Note(
      fmt::format("From <code>{}</code>, the training log of <code>cascade train</code>: per Evolution "
                  "Strategies update, the mean, smallest and largest return of the perturbed candidates, and "
                  "the evaluation return of the mean parameters on fixed episodes (what chooses best.json). "
                  "The paper plots the normalized mean reward of Cassie and Digit.",
                  Page::Escape(curve_.path)));
  if (!note_.empty()) page->Warn(note_);
  page->Table({"quantity", "value"},
              {Page::Cell("updates") + Page::NumberCell(std::to_string(s.updates)),
               Page::Cell("episodes") + Page::NumberCell(fmt::format("{:g}", s.episodes)),
               Page::Cell("simulation steps") + Page::NumberCell(fmt::format("{:.4g}", s.sim_steps)),
               Page::Cell("wall time") + Page::NumberCell(fmt::format("{:.1f} min", s.wall_seconds / 60)),
               Page::Cell("best evaluation return (update)") +
                   Page::NumberCell(fmt::format("{} ({:g})", Fixed(s.best_eval_return, 1), s.best_eval_update)),
               Page::Cell("last candidates' mean return") + Page::NumberCell(Fixed(s.final_return_mean, 1))});
  page->Figures(files, {"return against updates (left) and wall time (right)"});
}

}  // namespace cascade::eval
