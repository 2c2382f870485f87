#include "cascade/train/train_config.h"

#include <fmt/core.h>
#include <toml++/toml.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <type_traits>
#include <utility>

#include "cascade/io/files.h"
#include "cascade/io/toml_fields.h"

namespace cascade::train {
namespace {

// Calls `v(key, field)` for every field of a config, in file order: top-level keys first,
// then one table at a time (the writer relies on that order to emit each [table] once).
// es.seed is absent on purpose: the ES seed is the run's seed.
template <class V>
void VisitConfig(V& v, TrainConfig& c) {
  v("robot", c.robot);
  v("seed", c.seed);
  v("updates", c.updates);
  v("threads", c.threads);
  v("episodes_per_candidate", c.episodes_per_candidate);
  v("checkpoint_every", c.checkpoint_every);
  v("eval_every", c.eval_every);
  v("eval_episodes", c.eval_episodes);
  v("eval_commands", c.eval_commands);
  v("init", c.init);
  v("init_output_scale", c.init_output_scale);
  v("init_gait", c.init_gait);
  v("init_policy", c.init_policy);
  es::EsOptions& e = c.es;
  v("es.population", e.population);
  v("es.sigma", e.sigma);
  v("es.sigma_decay", e.sigma_decay);
  v("es.sigma_min", e.sigma_min);
  v("es.learning_rate", e.learning_rate);
  v("es.learning_rate_decay", e.learning_rate_decay);
  v("es.learning_rate_min", e.learning_rate_min);
  v("es.antithetic", e.antithetic);
  v("es.centered_rank", e.centered_rank);
  v("es.optimizer", e.optimizer);
  v("es.momentum", e.momentum);
  v("es.adam_beta1", e.adam_beta1);
  v("es.adam_beta2", e.adam_beta2);
  v("es.adam_epsilon", e.adam_epsilon);
  v("es.weight_decay", e.weight_decay);
  EpisodeConfig& ep = c.episode;
  v("episode.steps", ep.steps);
  v("episode.vx_min", ep.vx_min);
  v("episode.vx_max", ep.vx_max);
  v("episode.vy_min", ep.vy_min);
  v("episode.vy_max", ep.vy_max);
  v("episode.randomize", ep.randomize);
  v("episode.tracking_after", ep.tracking_after);
  rollout::PoolOptions& p = c.pool;
  v("pool.count", p.count);
  v("pool.seed", p.seed);
  v("pool.settle_seconds", p.settle_seconds);
  v("pool.height_range", p.height_range);
  v("pool.com_range", p.com_range);
  v("pool.tilt_range", p.tilt_range);
  v("pool.yaw_range", p.yaw_range);
  GaitSearchConfig& g = c.gait_search;
  v("gait_search.updates", g.updates);
  v("gait_search.steps", g.steps);
  v("gait_search.episodes", g.episodes);
  v("gait_search.sigma", g.sigma);
  v("gait_search.learning_rate", g.learning_rate);
  v("gait_search.commands", g.commands);
  v("gait_search.keep", g.keep);
  v("gait_search.score", g.score);
  v("gait_search.tries", g.tries);
  v("gait_search.accept", g.accept);
  v("gait_search.min_phase", g.min_phase);
  v("robot_set", c.robot_set);
}

const char* OptimizerName(es::EsOptimizer o) { return o == es::EsOptimizer::kSgd ? "sgd" : "adam"; }

// Shortest text that reads back as the same double, always in a form TOML reads as a
// float ("1.0", not "1").
std::string DoubleText(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buffer[32];
  const std::to_chars_result r = std::to_chars(buffer, buffer + sizeof(buffer), x);
  std::string text(buffer, r.ptr);
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text;
}

// A TOML basic string: quotes, backslashes and control characters escaped.
std::string QuoteToml(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      char escape[8];
      std::snprintf(escape, sizeof(escape), "\\u%04x", u);
      out += escape;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// The shared TOML field reader, plus the optimizer name.
class Reader : public io::TomlFieldReader {
 public:
  using io::TomlFieldReader::TomlFieldReader;
  using io::TomlFieldReader::operator();
  void operator()(const std::string& key, es::EsOptimizer& out) {
    Read(key, [&](const toml::node& n) {
      const std::optional<std::string> s = n.value_exact<std::string>();
      if (s && *s == "adam") {
        out = es::EsOptimizer::kAdam;
      } else if (s && *s == "sgd") {
        out = es::EsOptimizer::kSgd;
      } else {
        return false;
      }
      return true;
    }, "\"adam\" or \"sgd\"");
  }
  // [robot_set]: every number under it by its dotted key below the table, nested tables
  // ("gait.min_phase = 0.5" in the file, --set robot_set.gait.min_phase=0.5) flattened.
  // Adds to what an earlier layer (the --config file before a --set) gave.
  void operator()(const std::string& key, std::map<std::string, double>& out) {
    if (const toml::table* t = Table(key)) Flatten(*t, key, "", out);
  }

 private:
  void Flatten(const toml::table& t, const std::string& key, const std::string& prefix,
               std::map<std::string, double>& out) {
    for (const auto& [name, node] : t) {
      const std::string sub = prefix + std::string(name.str());
      if (const toml::table* inner = node.as_table()) {
        Flatten(*inner, key, sub + ".", out);
      } else {
        double value = 0;
        (*this)(key + "." + sub, value);
        out[sub] = value;
      }
    }
  }
};

// Writes "key = value" lines, opening a [table] whenever the dotted prefix changes.
class Writer {
 public:
  void operator()(const std::string& key, const std::string& v) { Line(key, QuoteToml(v)); }
  void operator()(const std::string& key, int v) { Line(key, std::to_string(v)); }
  void operator()(const std::string& key, uint64_t v) { Line(key, std::to_string(v)); }
  void operator()(const std::string& key, double v) { Line(key, DoubleText(v)); }
  void operator()(const std::string& key, bool v) { Line(key, v ? "true" : "false"); }
  void operator()(const std::string& key, es::EsOptimizer v) { Line(key, QuoteToml(OptimizerName(v))); }
  // "[robot_set]" with dotted keys ("gait.min_phase = 0.5"); nothing when empty.
  void operator()(const std::string& key, const std::map<std::string, double>& values) {
    for (const auto& [name, value] : values) Line(key + "." + name, DoubleText(value));
  }
  std::string text() const { return out_.str(); }

 private:
  void Line(const std::string& key, const std::string& value) {
    const size_t dot = key.find('.');
    const std::string table = dot == std::string::npos ? "" : key.substr(0, dot);
    if (table != table_) {
      out_ << "\n[" << table << "]\n";
      table_ = table;
    }
    out_ << (dot == std::string::npos ? key : key.substr(dot + 1)) << " = " << value << "\n";
  }
  std::ostringstream out_;
  std::string table_;
};

// A text setting that must be one of `choices`: false with "<key> must be "a", "b" or "c"
// (got "x")" when it is not.
bool OneOf(std::string* error, const std::string& key, const std::string& value,
           std::initializer_list<const char*> choices) {
  for (const char* choice : choices) {
    if (value == choice) return true;
  }
  std::string list;
  size_t i = 0;
  for (const char* choice : choices) {
    if (i > 0) list += i + 1 == choices.size() ? " or " : ", ";
    list += fmt::format("\"{}\"", choice);
    ++i;
  }
  *error = fmt::format("{} must be {} (got \"{}\")", key, list, value);
  return false;
}

template <class T>
bool Bad(std::string* error, const std::string& key, const std::string& requirement, T value) {
  std::string text;
  if constexpr (std::is_same_v<T, double>) {
    text = DoubleText(value);
  } else {
    text = std::to_string(value);
  }
  *error = key + " " + requirement + " (got " + text + ")";
  return false;
}

bool Finite(double x) { return std::isfinite(x); }

}  // namespace

bool ScoresStepsWithinTermination(const GaitSearchConfig& g, int k) {
  return g.score == "termination" || (g.score == "alternate" && k % 2 == 1);
}

int GaitTryOfItsScore(const GaitSearchConfig& g, int k) { return g.score == "alternate" ? k / 2 : k; }

int DefaultEpisodeSteps(const robot::RobotDescription& description) {
  const bool arms = !description.left.shoulder_pitch.empty() || !description.right.shoulder_pitch.empty();
  return arms ? 15000 : 10000;
}

TrainConfig RobotTrainDefaults(const robot::RobotDescription& description) {
  TrainConfig c;
  const robot::CommandSpec& commands = description.commands;
  if (commands.vx.size() == 2) {
    c.episode.vx_min = commands.vx[0];
    c.episode.vx_max = commands.vx[1];
  }
  if (commands.vy.size() == 2) {
    c.episode.vy_min = commands.vy[0];
    c.episode.vy_max = commands.vy[1];
  }
  if (!description.planar) {
    c.gait_search.updates = kDefaultGaitSearchUpdates;
    c.gait_search.tries = kDefaultGaitSearchTries;
    // Each score found gaits the other missed (Cassie seeds 1-3 with the default score's
    // tries 1-2, Digit seeds 1 and 3 only with "termination"'s): taking turns gives both
    // scores their first two tries (docs/training.md).
    c.gait_search.score = "alternate";
  }
  return c;
}

bool ResolveStart(TrainConfig* config) {
  if ((config->init_gait.empty() && config->init_policy.empty()) || config->gait_search.updates == 0) return false;
  config->gait_search.updates = 0;
  return true;
}

// The gait search is on by default for a robot that is not planar: its errors say how to
// turn it off.
constexpr const char* kSearchOff = " (gait_search.updates = 0 turns the gait search off)";

bool ValidateConfig(const TrainConfig& c, std::string* error) {
  // Upper bounds, checked before anything is allocated: each is far beyond a useful run,
  // and below what would exhaust a workstation's memory or threads.
  const std::pair<const char*, std::pair<long, long>> bounded[] = {
      {"threads", {c.threads, kMaxTrainThreads}},
      {"episodes_per_candidate", {c.episodes_per_candidate, 1000}},
      {"eval_episodes", {c.eval_episodes, 10000}},
      {"es.population", {c.es.population, 10000}},
      {"episode.steps", {c.episode.steps, 10000000}},
      {"pool.count", {c.pool.count, 10000}},
      {"gait_search.steps", {c.gait_search.steps, 10000000}},
      {"gait_search.episodes", {c.gait_search.episodes, 1000}},
      {"gait_search.tries", {c.gait_search.tries, 1000}},
  };
  for (const auto& [key, value_and_bound] : bounded) {
    if (value_and_bound.first > value_and_bound.second) {
      return Bad(error, key, "must be <= " + std::to_string(value_and_bound.second), value_and_bound.first);
    }
  }
  if (c.robot.empty()) {
    *error = "robot: no robot given (set robot = \"<name or folder>\" or pass --robot)";
    return false;
  }
  if (c.updates < 1) return Bad(error, "updates", "must be >= 1", c.updates);
  if (c.threads < 0) return Bad(error, "threads", "must be >= 0 (0: one per hardware thread)", c.threads);
  if (c.episodes_per_candidate < 1) {
    return Bad(error, "episodes_per_candidate", "must be >= 1", c.episodes_per_candidate);
  }
  if (c.checkpoint_every < 1) return Bad(error, "checkpoint_every", "must be >= 1", c.checkpoint_every);
  if (c.eval_every < 1) return Bad(error, "eval_every", "must be >= 1", c.eval_every);
  if (c.eval_episodes < 1) return Bad(error, "eval_episodes", "must be >= 1", c.eval_episodes);
  if (!OneOf(error, "eval_commands", c.eval_commands, {"random", "stratified"})) return false;
  if (!OneOf(error, "init", c.init, {"random", "zeros"})) return false;
  if (!c.init_policy.empty() && !c.init_gait.empty()) {
    *error = "init_policy and init_gait: set one of them (init_policy starts from all of a policy's weights, "
             "init_gait from its plan at zero features)";
    return false;
  }
  if (!(c.init_output_scale >= 0 && std::isfinite(c.init_output_scale))) {
    return Bad(error, "init_output_scale", "must be finite and >= 0", c.init_output_scale);
  }
  std::string es_error;
  if (!c.es.Validate(&es_error)) {
    // "EsOptions.sigma must be ..." names the struct field; the user knows it as es.sigma.
    const std::string prefix = "EsOptions.";
    *error = es_error.rfind(prefix, 0) == 0 ? "es." + es_error.substr(prefix.size()) : es_error;
    return false;
  }
  // The policy's parameters are network weights of order 1: larger steps are typos that
  // would blow the weights up to infinity within a few updates.
  if (c.es.sigma > kMaxStepSize) return Bad(error, "es.sigma", "must be <= " + fmt::format("{:g}", kMaxStepSize), c.es.sigma);
  if (c.es.learning_rate > kMaxStepSize) {
    return Bad(error, "es.learning_rate", "must be <= " + fmt::format("{:g}", kMaxStepSize), c.es.learning_rate);
  }
  const EpisodeConfig& e = c.episode;
  for (const auto& [key, v] : {std::pair<const char*, double>{"episode.vx_min", e.vx_min}, {"episode.vx_max", e.vx_max},
                               {"episode.vy_min", e.vy_min}, {"episode.vy_max", e.vy_max}}) {
    if (std::abs(v) > kMaxCommandSpeed) {
      return Bad(error, key, "must be within +-" + fmt::format("{:g}", kMaxCommandSpeed) + " m/s", v);
    }
  }
  if (e.steps < 0) return Bad(error, "episode.steps", "must be >= 0 (0: the robot's default)", e.steps);
  if (!Finite(e.vx_min)) return Bad(error, "episode.vx_min", "must be finite", e.vx_min);
  if (!(Finite(e.vx_max) && e.vx_max >= e.vx_min)) {
    return Bad(error, "episode.vx_max", "must be finite and >= episode.vx_min", e.vx_max);
  }
  if (!Finite(e.vy_min)) return Bad(error, "episode.vy_min", "must be finite", e.vy_min);
  if (!(Finite(e.vy_max) && e.vy_max >= e.vy_min)) {
    return Bad(error, "episode.vy_max", "must be finite and >= episode.vy_min", e.vy_max);
  }
  if (!(Finite(e.tracking_after) && e.tracking_after >= 0)) {
    return Bad(error, "episode.tracking_after", "must be finite and >= 0", e.tracking_after);
  }
  const rollout::PoolOptions& p = c.pool;
  if (p.count < 1) return Bad(error, "pool.count", "must be >= 1", p.count);
  if (!(Finite(p.settle_seconds) && p.settle_seconds > 0)) {
    return Bad(error, "pool.settle_seconds", "must be finite and > 0", p.settle_seconds);
  }
  const std::pair<const char*, double> ranges[] = {{"pool.height_range", p.height_range},
                                                   {"pool.com_range", p.com_range},
                                                   {"pool.tilt_range", p.tilt_range},
                                                   {"pool.yaw_range", p.yaw_range}};
  for (const auto& [key, value] : ranges) {
    if (!(Finite(value) && value >= 0)) return Bad(error, key, "must be finite and >= 0", value);
  }
  const GaitSearchConfig& g = c.gait_search;
  if (g.updates < 0) return Bad(error, "gait_search.updates", "must be >= 0 (0: no gait search)", g.updates);
  if (g.tries < 1) return Bad(error, "gait_search.tries", "must be >= 1", g.tries);
  if (!(Finite(g.accept) && g.accept >= 0 && g.accept <= 1)) {
    return Bad(error, "gait_search.accept", "must be in [0, 1] (a fraction of the evaluation episodes)", g.accept);
  }
  if (g.steps < 0) return Bad(error, "gait_search.steps", "must be >= 0 (0: as long as a training episode)", g.steps);
  // Checked against the robot's gait.max_phase when the run opens (Trainer).
  if (!(Finite(g.min_phase) && g.min_phase >= 0)) {
    return Bad(error, "gait_search.min_phase", "must be finite and >= 0 (0: the robot's gait.min_phase)", g.min_phase);
  }
  if (g.episodes < 1) return Bad(error, "gait_search.episodes", "must be >= 1", g.episodes);
  if (!(Finite(g.sigma) && g.sigma > 0 && g.sigma <= kMaxStepSize)) {
    return Bad(error, "gait_search.sigma", "must be in (0, " + fmt::format("{:g}", kMaxStepSize) + "]", g.sigma);
  }
  if (!(Finite(g.learning_rate) && g.learning_rate > 0 && g.learning_rate <= kMaxStepSize)) {
    return Bad(error, "gait_search.learning_rate", "must be in (0, " + fmt::format("{:g}", kMaxStepSize) + "]", g.learning_rate);
  }
  if (!OneOf(error, "gait_search.commands", g.commands, {"zero", "random", "stratified"})) return false;
  if (!OneOf(error, "gait_search.score", g.score, {"fall_and_termination", "termination", "alternate"})) return false;
  if (!OneOf(error, "gait_search.keep", g.keep, {"last", "best"})) return false;
  if (g.tries > 1 && g.updates > 0 && g.updates % c.eval_every != 0) {
    *error = fmt::format("gait_search.tries = {} needs gait_search.updates ({}) to be a multiple of eval_every ({}), "
                         "so that every try's last gait is evaluated{}",
                         g.tries, g.updates, c.eval_every, kSearchOff);
    return false;
  }
  if (g.tries > 1 && g.updates > 0 && g.keep != "best") {
    *error = fmt::format("gait_search.tries = {} needs gait_search.keep = \"best\": a try is judged by its evaluated "
                         "gait{}",
                         g.tries, kSearchOff);
    return false;
  }
  if (g.keep == "best" && g.updates > 0 && g.updates < c.eval_every) {
    *error = fmt::format("gait_search.keep = \"best\" needs an evaluation within the search: gait_search.updates "
                         "({}) must be >= eval_every ({}){}",
                         g.updates, c.eval_every, kSearchOff);
    return false;
  }
  return true;
}

namespace {

// TOML `text` parsed, or "<name>:<line>: <problem>".
bool ParseToml(const std::string& text, const std::string& name, toml::table* parsed, std::string* error) {
  try {
    *parsed = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    *error = name + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description());
    return false;
  }
  return true;
}

bool ParseConfigText(const std::string& text, const std::string& name, bool skip_unknown, TrainConfig* config,
                     std::string* error) {
  toml::table parsed;
  if (!ParseToml(text, name, &parsed, error)) return false;
  TrainConfig c = *config;
  Reader reader(parsed, name);
  VisitConfig(reader, c);
  if (reader.error().empty() && !skip_unknown) reader.CheckUnknown();
  if (!reader.error().empty()) {
    *error = reader.error();
    return false;
  }
  *config = std::move(c);
  return true;
}

}  // namespace

bool ParseRobotSet(const std::string& text, const std::string& name, std::map<std::string, double>* set,
                   std::string* error) {
  toml::table parsed;
  if (!ParseToml(text, name, &parsed, error)) return false;
  std::map<std::string, double> values;
  Reader reader(parsed, name);
  reader("robot_set", values);
  if (!reader.error().empty()) {
    *error = reader.error();
    return false;
  }
  *set = std::move(values);
  return true;
}

std::string UnusedSearchGuardWarning(const TrainConfig& c) {
  if (c.gait_search.min_phase <= 0) return "";
  const char* why = !c.init_policy.empty()       ? "it starts from init_policy"
                    : !c.init_gait.empty()       ? "it starts from init_gait"
                    : c.gait_search.updates == 0 ? "gait_search.updates is 0"
                                                 : nullptr;
  if (why == nullptr) return "";
  return fmt::format("gait_search.min_phase = {} has no effect: the run has no gait search ({})",
                     c.gait_search.min_phase, why);
}

bool ReadPolicyRobotSet(const std::string& policy_path, std::map<std::string, double>* set, std::string* error) {
  std::string text;
  if (!io::ReadFile(policy_path, &text, error)) return false;
  // The policy loader reads a little more than strict JSON (NaN in the metadata, say): a
  // file it took that this parser does not records nothing here.
  const nlohmann::json file = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  set->clear();
  if (!file.is_object()) return true;
  const auto metadata = file.find("metadata");
  if (metadata == file.end() || !metadata->is_object()) return true;
  const auto config = metadata->find("config");
  if (config == metadata->end() || !config->is_string()) return true;
  return ParseRobotSet(config->get<std::string>(), policy_path + ": metadata.config", set, error);
}

bool ParseConfig(const std::string& text, const std::string& name, TrainConfig* config, std::string* error) {
  return ParseConfigText(text, name, false, config, error);
}

bool ParseConfigSkippingUnknown(const std::string& text, const std::string& name, TrainConfig* config,
                                std::string* error) {
  return ParseConfigText(text, name, true, config, error);
}

bool ReadConfigFile(const std::string& path, TrainConfig* config, std::string* error) {
  std::string text;
  if (!io::ReadFile(path, &text, error)) return false;
  TrainConfig c;
  if (!ParseConfig(text, path, &c, error)) return false;
  std::string problem;
  if (!ValidateConfig(c, &problem)) {
    *error = path + ": " + problem;
    return false;
  }
  *config = std::move(c);
  return true;
}

bool ApplyOverride(const std::string& assignment, TrainConfig* config, std::string* error) {
  const std::string name = "--set " + assignment;
  const size_t eq = assignment.find('=');
  auto trim = [](std::string s) {
    const size_t b = s.find_first_not_of(" \t");
    const size_t e = s.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  };
  const std::string key = eq == std::string::npos ? "" : trim(assignment.substr(0, eq));
  const std::string value = eq == std::string::npos ? "" : trim(assignment.substr(eq + 1));
  if (key.empty()) {
    *error = name + ": expected key=value, e.g. --set es.sigma=0.05";
    return false;
  }
  // A value that is not TOML (es.optimizer=sgd, robot=cassie) is taken as a string, so
  // the shell does not need quotes; the reader still checks the type the key wants.
  std::string text = key + " = " + value;
  try {
    (void)toml::parse(text, name);
  } catch (const toml::parse_error&) {
    text = key + " = " + QuoteToml(value);
  }
  std::string problem;
  if (!ParseConfig(text, name, config, &problem)) {
    // Parse errors carry a line number of the one-line text; drop it.
    const std::string numbered = name + ":1: ";
    *error = problem.rfind(numbered, 0) == 0 ? name + ": " + problem.substr(numbered.size()) : problem;
    return false;
  }
  return true;
}

bool ApplyOverrides(const std::vector<std::string>& assignments, TrainConfig* config, std::string* error) {
  for (const std::string& a : assignments) {
    if (!ApplyOverride(a, config, error)) return false;
  }
  return true;
}

std::string WriteConfig(const TrainConfig& config) {
  TrainConfig copy = config;
  Writer writer;
  VisitConfig(writer, copy);
  return "# cascade train configuration: every key of the run, read back by `cascade train --config`.\n" +
         writer.text();
}

}  // namespace cascade::train
