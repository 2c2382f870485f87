#include "cascade/eval/suites.h"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>
#include <thread>

#include "cascade/io/files.h"
#include "cascade/math/angle.h"
#include "cascade/parallel/worker_pool.h"

namespace cascade::eval {
namespace {

using math::kPi;
constexpr double kMaxRunSeconds = 3600;  // As a scenario file's duration.

std::vector<CommandKeyframe> ConstantCommand(double vx, double vy) { return {{.t = 0, .vx = vx, .vy = vy}}; }

bool Finite(double x) { return std::isfinite(x); }

bool CheckDuration(const char* suite, const char* key, double seconds, std::string* error) {
  if (seconds > 0 && seconds <= kMaxRunSeconds) return true;
  *error = fmt::format("{}: {} must be in (0, {}] s (got {})", suite, key, kMaxRunSeconds, seconds);
  return false;
}

bool CheckCommand(const char* suite, double vx, double vy, const std::vector<CommandKeyframe>& command,
                  std::string* error) {
  if (!Finite(vx) || !Finite(vy)) {
    *error = fmt::format("{}: the command must be finite (got vx {}, vy {})", suite, vx, vy);
    return false;
  }
  for (size_t i = 0; i < command.size(); ++i) {
    const CommandKeyframe& k = command[i];
    if (!Finite(k.t) || k.t < 0 || (i > 0 && !(k.t > command[i - 1].t)) || !Finite(k.vx) || !Finite(k.vy) ||
        !Finite(k.heading)) {
      *error = fmt::format("{}: command[{}]: keyframe times must be >= 0 and increase, values finite", suite, i);
      return false;
    }
  }
  return true;
}

double Impulse(double magnitude, double duration) { return magnitude * duration; }

TerrainRun MakeTerrainRun(const std::string& label, double parameter, const EvalResult& r) {
  TerrainRun t;
  t.label = label;
  t.parameter = parameter;
  t.survived = !r.summary.fell;
  t.summary = r.summary;
  t.steps = r.step_samples;
  return t;
}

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

// ---- RunBatch ----------------------------------------------------------------------------


bool RunBatch(const robot::RobotAsset& robot, const policy::Policy& policy, const std::vector<Scenario>& scenarios,
              const BatchOptions& options, std::vector<EvalResult>* results, std::string* error) {
  const size_t n = scenarios.size();
  std::vector<EvalResult> out(n);
  if (n == 0) {
    *results = std::move(out);
    return true;
  }
  // Longest first, ties by index: the last runs to start are short, so threads finish
  // together. Only the schedule depends on this; every result goes to its own slot.
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return scenarios[a].duration > scenarios[b].duration; });
  double total_seconds = 0;
  for (const Scenario& s : scenarios) total_seconds += s.duration;

  EvalOptions eval = options.eval;
  eval.observers.clear();
  std::vector<std::string> errors(n);
  std::vector<char> failed(n, 0);
  std::mutex mutex;  // Guards the progress counters and the callback.
  int done = 0;
  double simulated = 0, scheduled_done = 0;
  const auto start = std::chrono::steady_clock::now();

  parallel::WorkerPool pool(parallel::ThreadsFor(options.threads, n));
  pool.Run(n, [&](size_t k, int /*worker*/) {
    {
      const size_t i = order[k];
      EvalResult r;
      if (!RunScenario(robot, policy, scenarios[i], eval, &r, &errors[i])) {
        failed[i] = 1;
      } else if (!options.keep_samples && std::find(options.keep_samples_of.begin(), options.keep_samples_of.end(),
                                                    i) == options.keep_samples_of.end()) {
        r.samples = {};
      }
      const double survived = failed[i] ? 0.0 : r.summary.time_survived_s;
      out[i] = std::move(r);
      const std::lock_guard<std::mutex> lock(mutex);
      ++done;
      simulated += survived;
      scheduled_done += scenarios[i].duration;
      if (options.progress) {
        BatchProgress p;
        p.done = done;
        p.total = static_cast<int>(n);
        p.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        // Runs that fell early were cheap: the rate is of seconds actually simulated, the
        // work left is every remaining second scheduled (a pessimistic estimate).
        p.eta_s = simulated > 0 ? (total_seconds - scheduled_done) * p.elapsed_s / simulated : NAN;
        if (done == p.total) p.eta_s = 0;
        p.label = scenarios[i].name;
        options.progress(p);
      }
    }
  });

  for (size_t i = 0; i < n; ++i) {
    if (failed[i]) {
      *error = errors[i];
      return false;
    }
  }
  *results = std::move(out);
  return true;
}

// ---- Speed tracking ----------------------------------------------------------------------

bool SpeedTrackingScenario(const SpeedTrackingOptions& options, Scenario* out, std::string* error) {
  Scenario s;
  if (!FindScenario(options.scenario, &s, error)) return false;
  if (options.max_duration < 0 || !Finite(options.max_duration)) {
    *error = fmt::format("speed tracking: max_duration must be >= 0 s (got {})", options.max_duration);
    return false;
  }
  if (options.max_duration > 0 && options.max_duration < s.duration) {
    s.duration = options.max_duration;
    std::erase_if(s.command, [&](const CommandKeyframe& k) { return k.t > s.duration; });
    std::erase_if(s.pushes, [&](const PushSpec& p) { return p.start + p.duration > s.duration; });
  }
  *out = std::move(s);
  return true;
}

SpeedTrackingResult CollectSpeedTracking(EvalResult run) {
  SpeedTrackingResult r;
  r.vx_rmse = run.summary.vx_rmse;
  r.vy_rmse = run.summary.vy_rmse;
  r.run = std::move(run);
  return r;
}

bool RunSpeedTracking(const robot::RobotAsset& robot, const policy::Policy& policy,
                      const SpeedTrackingOptions& options, const BatchOptions& batch, SpeedTrackingResult* out,
                      std::string* error) {
  Scenario s;
  if (!SpeedTrackingScenario(options, &s, error)) return false;
  BatchOptions b = batch;
  b.keep_samples = true;
  std::vector<EvalResult> runs;
  if (!RunBatch(robot, policy, {s}, b, &runs, error)) return false;
  *out = CollectSpeedTracking(std::move(runs[0]));
  return true;
}

// ---- Limit cycles ------------------------------------------------------------------------

Scenario LimitCycleScenario(const LimitCycleOptions& options) {
  Scenario s;
  s.name = "limit_cycle";
  s.source = "suite:limit_cycle";
  s.description = fmt::format("constant v_x = {:g}, v_y = {:g} m/s for {:g} s on flat ground", options.vx, options.vy,
                              options.duration);
  s.duration = options.duration;
  s.command = ConstantCommand(options.vx, options.vy);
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
  if (!CheckDuration("limit cycle", "duration", options.duration, error) ||
      !CheckCommand("limit cycle", options.vx, options.vy, {}, error)) {
    return false;
  }
  if (!(options.skip >= 0 && options.skip < options.duration)) {
    *error = fmt::format("limit cycle: skip must be in [0, duration = {:g}) s (got {})", options.duration,
                         options.skip);
    return false;
  }
  EvalResult run;
  if (!RunScenario(robot, policy, LimitCycleScenario(options), eval, &run, error)) return false;
  *out = CollectLimitCycle(options, std::move(run));
  return true;
}

// ---- Push recovery -----------------------------------------------------------------------

std::string DirectionName(double direction_deg) {
  static const char* kNames[] = {"forward",  "forward-left", "left",  "back-left",
                                 "backward", "back-right",   "right", "forward-right"};
  const double d = std::fmod(std::fmod(direction_deg, 360) + 360, 360);
  const double k = d / 45;
  if (std::abs(k - std::round(k)) < 1e-9) return kNames[static_cast<int>(std::lround(k)) % 8];
  return fmt::format("{:g} deg", d);
}

bool ValidatePushSweep(const PushSweepOptions& o, std::string* error) {
  if (!CheckCommand("push sweep", o.vx, o.vy, {}, error)) return false;
  if (!(o.settle > 0) || !(o.push_duration > 0) || !(o.observe > 0) ||
      !(o.settle + o.push_duration + o.observe <= kMaxRunSeconds)) {
    *error = fmt::format("push sweep: settle, push duration and observe must be > 0 s and sum to at most {} s (got "
                         "{}, {}, {})", kMaxRunSeconds, o.settle, o.push_duration, o.observe);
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
    if (!(Finite(o.magnitudes[i]) && o.magnitudes[i] > 0) || (i > 0 && !(o.magnitudes[i] > o.magnitudes[i - 1]))) {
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
  base.command = ConstantCommand(o.vx, o.vy);
  base.description = fmt::format("walk at v_x = {:g} m/s with no push", o.vx);
  std::vector<Scenario> out = {base};
  for (int d = 0; d < o.directions; ++d) {
    const double deg = 360.0 * d / o.directions;
    const double a = deg * kPi / 180;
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
      c.impulse_ns = Impulse(magnitude, o.push_duration);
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

// ---- Slopes and rough terrain ------------------------------------------------------------

namespace {

std::string SlopeLabel(double degrees) {
  if (degrees == 0) return "flat";
  return fmt::format("{} {:g} deg", degrees > 0 ? "up" : "down", std::abs(degrees));
}

std::string SlopeName(double degrees) {
  if (degrees == 0) return "slope_flat";
  return fmt::format("slope_{}_{:g}deg", degrees > 0 ? "up" : "down", std::abs(degrees));
}

Scenario TerrainWalk(const std::string& name, const std::string& description, double vx, double vy,
                     const std::vector<CommandKeyframe>& command, double duration) {
  Scenario s;
  s.name = name;
  s.description = description;
  s.duration = duration;
  s.command = command.empty() ? ConstantCommand(vx, vy) : command;
  return s;
}

}  // namespace

bool ValidateSlopeSuite(const SlopeSuiteOptions& o, std::string* error) {
  if (!CheckDuration("slopes", "duration", o.duration, error) ||
      !CheckCommand("slopes", o.vx, o.vy, o.command, error)) {
    return false;
  }
  if (o.degrees.empty()) {
    *error = "slopes: no angles";
    return false;
  }
  for (double d : o.degrees) {
    if (!(std::abs(d) < 45)) {
      *error = fmt::format("slopes: angles must be within (-45, 45) degrees (got {})", d);
      return false;
    }
  }
  return true;
}

std::vector<Scenario> SlopeSuiteScenarios(const SlopeSuiteOptions& o) {
  std::vector<Scenario> out;
  for (double d : o.degrees) {
    Scenario s = TerrainWalk(SlopeName(d), "walk on " + SlopeLabel(d), o.vx, o.vy, o.command, o.duration);
    s.source = "suite:slopes";
    if (d != 0) {
      s.terrain.kind = sim::TerrainSpec::Kind::kSlope;
      s.terrain.slope_deg = d;
      s.terrain.slope_heading = CommandAt(s, 0).heading;  // Rises along the walking direction.
    }
    out.push_back(std::move(s));
  }
  return out;
}

SlopeSuiteResult CollectSlopeSuite(const SlopeSuiteOptions& o, const std::vector<EvalResult>& runs) {
  SlopeSuiteResult r;
  r.options = o;
  for (size_t i = 0; i < o.degrees.size(); ++i) {
    r.runs.push_back(MakeTerrainRun(SlopeLabel(o.degrees[i]), o.degrees[i], runs.at(i)));
    if (r.runs.back().survived) ++r.survived;
  }
  // The steepest angle walked with every gentler listed angle (and flat) walked too.
  bool flat_failed = false;
  for (const TerrainRun& t : r.runs) flat_failed = flat_failed || (t.parameter == 0 && !t.survived);
  for (const int sign : {1, -1}) {
    std::vector<const TerrainRun*> side;
    for (const TerrainRun& t : r.runs) {
      if (t.parameter * sign > 0) side.push_back(&t);
    }
    std::sort(side.begin(), side.end(),
              [](const TerrainRun* a, const TerrainRun* b) { return std::abs(a->parameter) < std::abs(b->parameter); });
    double limit = 0;
    for (const TerrainRun* t : side) {
      if (flat_failed || !t->survived) break;
      limit = std::abs(t->parameter);
    }
    (sign > 0 ? r.max_up_deg : r.max_down_deg) = limit;
  }
  return r;
}

bool RunSlopeSuite(const robot::RobotAsset& robot, const policy::Policy& policy, const SlopeSuiteOptions& options,
                   const BatchOptions& batch, SlopeSuiteResult* out, std::string* error) {
  if (!ValidateSlopeSuite(options, error)) return false;
  std::vector<EvalResult> runs;
  if (!RunBatch(robot, policy, SlopeSuiteScenarios(options), batch, &runs, error)) return false;
  *out = CollectSlopeSuite(options, runs);
  return true;
}

namespace {

std::string RoughLabel(double amplitude) {
  return amplitude == 0 ? std::string("flat") : fmt::format("rough {:g} m", amplitude);
}

}  // namespace

bool ValidateRoughSuite(const RoughSuiteOptions& o, std::string* error) {
  if (!CheckDuration("rough terrain", "duration", o.duration, error) ||
      !CheckCommand("rough terrain", o.vx, o.vy, o.command, error)) {
    return false;
  }
  if (o.amplitudes.empty()) {
    *error = "rough terrain: no amplitudes";
    return false;
  }
  for (double a : o.amplitudes) {
    if (!(a >= 0 && a <= 0.5)) {
      *error = fmt::format("rough terrain: amplitudes must be in [0, 0.5] m (got {})", a);
      return false;
    }
  }
  if (!(o.wavelength >= 0.1 && o.wavelength <= 20)) {
    *error = fmt::format("rough terrain: wavelength must be in [0.1, 20] m (got {})", o.wavelength);
    return false;
  }
  return true;
}

std::vector<Scenario> RoughSuiteScenarios(const RoughSuiteOptions& o) {
  std::vector<Scenario> out;
  for (double a : o.amplitudes) {
    Scenario s = TerrainWalk(a == 0 ? "rough_flat" : fmt::format("rough_{:g}m", a), "walk on " + RoughLabel(a), o.vx,
                             o.vy, o.command, o.duration);
    s.source = "suite:rough_terrain";
    if (a > 0) {
      s.terrain.kind = sim::TerrainSpec::Kind::kRough;
      s.terrain.amplitude = a;
      s.terrain.wavelength = o.wavelength;
      s.terrain.seed = o.seed;
    }
    out.push_back(std::move(s));
  }
  return out;
}

RoughSuiteResult CollectRoughSuite(const RoughSuiteOptions& o, const std::vector<EvalResult>& runs) {
  RoughSuiteResult r;
  r.options = o;
  for (size_t i = 0; i < o.amplitudes.size(); ++i) {
    r.runs.push_back(MakeTerrainRun(RoughLabel(o.amplitudes[i]), o.amplitudes[i], runs.at(i)));
    if (r.runs.back().survived) ++r.survived;
  }
  return r;
}

bool RunRoughSuite(const robot::RobotAsset& robot, const policy::Policy& policy, const RoughSuiteOptions& options,
                   const BatchOptions& batch, RoughSuiteResult* out, std::string* error) {
  if (!ValidateRoughSuite(options, error)) return false;
  std::vector<EvalResult> runs;
  if (!RunBatch(robot, policy, RoughSuiteScenarios(options), batch, &runs, error)) return false;
  *out = CollectRoughSuite(options, runs);
  return true;
}

// ---- Command grid ------------------------------------------------------------------------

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
      if (!Finite(v) || (i > 0 && !(v > (*values)[i - 1]))) {
        *error = fmt::format("command grid: {} commands must be finite and increasing (got {} m/s at index {})", axis,
                             v, i);
        return false;
      }
    }
  }
  if (!CheckDuration("command grid", "duration", o.duration, error)) return false;
  if (!(Finite(o.tolerance) && o.tolerance >= 0)) {
    *error = fmt::format("command grid: tolerance must be >= 0 m/s (got {})", o.tolerance);
    return false;
  }
  return true;
}

std::vector<Scenario> CommandGridScenarios(const CommandGridOptions& o) {
  std::vector<Scenario> out;
  for (double vx : o.vx) {
    for (double vy : o.vy) {
      Scenario s = TerrainWalk(fmt::format("grid_vx{:g}_vy{:g}", vx, vy),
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
      c.within_tolerance = c.survived && c.tracked_steps > 0 && c.vx_max_error <= o.tolerance &&
                           c.vy_max_error <= o.tolerance;
      ++r.cells_total;
      if (c.within_tolerance) ++r.within_tolerance;
      if (c.survived) {
        ++r.walked;
        for (double e : {c.vx_rmse, c.vy_rmse}) {
          if (Finite(e) && !(e <= r.worst_rmse)) {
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

// ---- The learning curve ------------------------------------------------------------------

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
      {"update", &c.update},           {"episodes", &c.episodes},       {"sim_steps", &c.sim_steps},
      {"wall_seconds", &c.wall_seconds}, {"return_mean", &c.return_mean}, {"return_max", &c.return_max},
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
    if (!Finite(c.update.back()) || (n > 1 && !(c.update[n - 1] > c.update[n - 2]))) {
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
    if (Finite(c.eval_return[i]) && !(c.eval_return[i] <= s.best_eval_return)) {
      s.best_eval_return = c.eval_return[i];
      s.best_eval_update = c.update[i];
    }
  }
  return s;
}

}  // namespace cascade::eval
