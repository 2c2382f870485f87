#include "cascade/eval/scenario.h"

#include <fmt/core.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "cascade/io/files.h"
#include "cascade/io/toml_fields.h"

namespace cascade::eval {
namespace {

constexpr double kMaxDuration = 3600;   // s: longer is a typo, not an evaluation.
constexpr int kMaxDelay = 1000;         // Simulation steps (0.5 s at 2 kHz).
constexpr double kMaxPushForce = 1e5;
constexpr double kMaxSpeed = 10;  // m/s: a commanded walking speed beyond it is a typo.  // N: a hundred times any push of the paper.
constexpr double kMaxHalfSize = 50;     // m: a rough height field of 2500 x 2500 samples.

// The shared field reader, plus the scenario's two enumerations.
class Reader : public io::TomlFieldReader {
 public:
  using io::TomlFieldReader::TomlFieldReader;
  using io::TomlFieldReader::operator();
  void operator()(const std::string& key, sim::TerrainSpec::Kind& out) {
    Read(key, [&](const toml::node& n) {
      const std::optional<std::string> s = n.value_exact<std::string>();
      if (!s) return false;
      if (*s == "flat") {
        out = sim::TerrainSpec::Kind::kFlat;
      } else if (*s == "slope") {
        out = sim::TerrainSpec::Kind::kSlope;
      } else if (*s == "rough") {
        out = sim::TerrainSpec::Kind::kRough;
      } else {
        return false;
      }
      return true;
    }, "\"flat\", \"slope\" or \"rough\"");
  }
  void operator()(const std::string& key, PushFrame& out) {
    Read(key, [&](const toml::node& n) {
      const std::optional<std::string> s = n.value_exact<std::string>();
      if (s && *s == "world") {
        out = PushFrame::kWorld;
      } else if (s && *s == "heading") {
        out = PushFrame::kHeading;
      } else {
        return false;
      }
      return true;
    }, "\"world\" or \"heading\"");
  }
  bool Has(const std::string& key) const { return static_cast<bool>(root_.at_path(key)); }
};

// Every field of a scenario, read once. The array visitors get the base reader, so they
// call `r` (this derived reader) for the enumerations.
void ReadScenario(Reader& r, Scenario& s) {
  r("name", s.name);
  r("description", s.description);
  r("duration", s.duration);
  r("seed", s.seed);
  r("actuator_delay", s.actuator_delay);
  r.Array("command", s.command, [&r](io::TomlFieldReader&, const std::string& p, CommandKeyframe& k) {
    r(p + "t", k.t);
    r(p + "vx", k.vx);
    r(p + "vy", k.vy);
    r(p + "heading", k.heading);
  });
  r.Array("push", s.pushes, [&r](io::TomlFieldReader&, const std::string& p, PushSpec& push) {
    r(p + "start", push.start);
    r(p + "duration", push.duration);
    r(p + "force", push.force);
    r(p + "frame", push.frame);
    r(p + "body", push.body);
  });
  sim::TerrainSpec& t = s.terrain;
  r("terrain.kind", t.kind);
  r("terrain.degrees", t.slope_deg);
  r("terrain.heading", t.slope_heading);
  r("terrain.amplitude", t.amplitude);
  r("terrain.wavelength", t.wavelength);
  r("terrain.seed", t.seed);
  r("terrain.friction", t.friction);
  r("terrain.half_size", t.half_size);
  r("mismatch.mass_scale", s.mismatch.mass_scale);
  r("mismatch.com_scale", s.mismatch.com_scale);
  r("mismatch.friction_scale", s.mismatch.friction_scale);
  r("mismatch.randomize", s.mismatch.randomize);
  r("mismatch.randomize_seed", s.mismatch.randomize_seed);
  r("noise.joint_pos", s.noise.joint_pos);
  r("noise.joint_vel", s.noise.joint_vel);
  r("noise.orientation", s.noise.orientation);
  r("noise.gyro", s.noise.gyro);
  r("noise.velocity", s.noise.velocity);
}

bool Bad(std::string* problem, const std::string& key, const std::string& what) {
  *problem = key + ": " + what;
  return false;
}

// Range checks after the types are right; "KEY: problem" without the file.
bool Validate(const Reader& r, const Scenario& s, std::string* problem) {
  using Kind = sim::TerrainSpec::Kind;
  if (!(s.duration > 0 && s.duration <= kMaxDuration)) {
    return Bad(problem, "duration", fmt::format("must be in (0, {}] s (got {})", kMaxDuration, s.duration));
  }
  if (s.actuator_delay < 0 || s.actuator_delay > kMaxDelay) {
    return Bad(problem, "actuator_delay",
               fmt::format("must be in [0, {}] steps (got {})", kMaxDelay, s.actuator_delay));
  }
  for (size_t i = 0; i < s.command.size(); ++i) {
    const CommandKeyframe& k = s.command[i];
    const std::string p = fmt::format("command[{}].", i);
    if (!std::isfinite(k.t) || k.t < 0) return Bad(problem, p + "t", fmt::format("must be >= 0 s (got {})", k.t));
    if (i > 0 && !(k.t > s.command[i - 1].t)) {
      return Bad(problem, p + "t", fmt::format("keyframe times must increase ({} s does not come after {} s)", k.t,
                                               s.command[i - 1].t));
    }
    if (k.t > s.duration) {
      return Bad(problem, p + "t",
                 fmt::format("{:g} s is after the end of the scenario (duration {:g} s)", k.t, s.duration));
    }
    if (!(std::abs(k.vx) <= kMaxSpeed)) {
      return Bad(problem, p + "vx", fmt::format("must be within +-{:g} m/s (got {})", kMaxSpeed, k.vx));
    }
    if (!(std::abs(k.vy) <= kMaxSpeed)) {
      return Bad(problem, p + "vy", fmt::format("must be within +-{:g} m/s (got {})", kMaxSpeed, k.vy));
    }
    if (!std::isfinite(k.heading)) return Bad(problem, p + "heading", "must be finite");
  }
  for (size_t i = 0; i < s.pushes.size(); ++i) {
    const PushSpec& push = s.pushes[i];
    const std::string p = fmt::format("push[{}].", i);
    if (!std::isfinite(push.start) || push.start < 0) {
      return Bad(problem, p + "start", fmt::format("must be >= 0 s (got {})", push.start));
    }
    if (!(std::isfinite(push.duration) && push.duration > 0)) {
      return Bad(problem, p + "duration", fmt::format("must be > 0 s (got {})", push.duration));
    }
    if (push.start + push.duration > s.duration + 1e-9) {
      return Bad(problem, p + "start",
                 fmt::format("the push ({:g} s to {:g} s) ends after the scenario (duration {:g} s)", push.start,
                             push.start + push.duration, s.duration));
    }
    if (i > 0) {
      const PushSpec& before = s.pushes[i - 1];
      if (push.start < before.start + before.duration - 1e-9) {
        return Bad(problem, p + "start", fmt::format("{:g} s overlaps push[{}] ({:g} s to {:g} s); pushes must come in "
                                                     "start order, one at a time", push.start, i - 1, before.start,
                                                     before.start + before.duration));
      }
    }
    for (double f : push.force) {
      if (!(std::abs(f) <= kMaxPushForce)) {
        return Bad(problem, p + "force", fmt::format("each component must be within +-{:g} N (got {})", kMaxPushForce, f));
      }
    }
  }
  const sim::TerrainSpec& t = s.terrain;
  const std::pair<const char*, Kind> kind_only[] = {{"terrain.degrees", Kind::kSlope},
                                                    {"terrain.heading", Kind::kSlope},
                                                    {"terrain.amplitude", Kind::kRough},
                                                    {"terrain.wavelength", Kind::kRough},
                                                    {"terrain.seed", Kind::kRough}};
  for (const auto& [key, kind] : kind_only) {
    if (r.Has(key) && t.kind != kind) {
      return Bad(problem, key, fmt::format("only used with kind = \"{}\"", kind == Kind::kSlope ? "slope" : "rough"));
    }
  }
  if (!(std::abs(t.slope_deg) < 45)) {
    return Bad(problem, "terrain.degrees", fmt::format("must be within (-45, 45) degrees (got {})", t.slope_deg));
  }
  if (!std::isfinite(t.slope_heading)) return Bad(problem, "terrain.heading", "must be finite");
  if (!(t.amplitude >= 0 && t.amplitude <= 0.5)) {
    return Bad(problem, "terrain.amplitude", fmt::format("must be in [0, 0.5] m (got {})", t.amplitude));
  }
  if (!(t.wavelength >= 0.1 && t.wavelength <= 20)) {
    return Bad(problem, "terrain.wavelength", fmt::format("must be in [0.1, 20] m (got {})", t.wavelength));
  }
  if (!(t.friction > 0 && t.friction <= 10)) {
    return Bad(problem, "terrain.friction", fmt::format("must be in (0, 10] (got {})", t.friction));
  }
  if (!(t.half_size == 0 || (t.half_size >= 2 && t.half_size <= kMaxHalfSize))) {
    return Bad(problem, "terrain.half_size",
               fmt::format("must be 0 (automatic) or in [2, {}] m (got {})", kMaxHalfSize, t.half_size));
  }
  const std::pair<const char*, double> scales[] = {{"mismatch.mass_scale", s.mismatch.mass_scale},
                                                   {"mismatch.com_scale", s.mismatch.com_scale},
                                                   {"mismatch.friction_scale", s.mismatch.friction_scale}};
  for (const auto& [key, value] : scales) {
    if (!(value >= 0.1 && value <= 10)) return Bad(problem, key, fmt::format("must be in [0.1, 10] (got {})", value));
  }
  const std::pair<const char*, double> noise[] = {{"noise.joint_pos", s.noise.joint_pos},
                                                  {"noise.joint_vel", s.noise.joint_vel},
                                                  {"noise.orientation", s.noise.orientation},
                                                  {"noise.gyro", s.noise.gyro},
                                                  {"noise.velocity", s.noise.velocity}};
  for (const auto& [key, value] : noise) {
    if (!(std::isfinite(value) && value >= 0)) {
      return Bad(problem, key, fmt::format("must be a standard deviation >= 0 (got {})", value));
    }
  }
  return true;
}

double Lerp(double a, double b, double f) { return a + (b - a) * f; }

}  // namespace

control::VelocityCommand CommandAt(const Scenario& scenario, double t) {
  const std::vector<CommandKeyframe>& k = scenario.command;
  if (k.empty()) return {};
  if (t <= k.front().t) return {k.front().vx, k.front().vy, k.front().heading};
  if (t >= k.back().t) return {k.back().vx, k.back().vy, k.back().heading};
  // First keyframe after t; keyframe times strictly increase (validated).
  const auto next = std::upper_bound(k.begin(), k.end(), t, [](double x, const CommandKeyframe& f) { return x < f.t; });
  const CommandKeyframe& b = *next;
  const CommandKeyframe& a = *(next - 1);
  const double f = (t - a.t) / (b.t - a.t);
  return {Lerp(a.vx, b.vx, f), Lerp(a.vy, b.vy, f), Lerp(a.heading, b.heading, f)};
}

bool ParseScenario(const std::string& text, const std::string& file, const std::string& default_name,
                   Scenario* out, std::string* error) {
  toml::table parsed;
  try {
    parsed = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    *error = file + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description());
    return false;
  }
  Scenario s;
  s.name = default_name;
  s.source = file;
  Reader reader(parsed, file);
  ReadScenario(reader, s);
  if (reader.error().empty()) reader.CheckUnknown();
  if (!reader.error().empty()) {
    *error = reader.error();
    return false;
  }
  std::string problem;
  if (!Validate(reader, s, &problem)) {
    *error = file + ": " + problem;
    return false;
  }
  // The slope rises along the initial walking direction unless the file says otherwise.
  if (!reader.Has("terrain.heading")) s.terrain.slope_heading = CommandAt(s, 0).heading;
  *out = std::move(s);
  return true;
}

bool LoadScenarioFile(const std::string& path, Scenario* out, std::string* error) {
  std::string text;
  if (!io::ReadFile(path, &text, error)) return false;
  return ParseScenario(text, path, std::filesystem::path(path).stem().string(), out, error);
}

bool FindScenario(const std::string& name_or_file, Scenario* out, std::string* error) {
  const bool is_file = name_or_file.find('/') != std::string::npos ||
                       (name_or_file.size() > 5 && name_or_file.ends_with(".toml"));
  if (!is_file) {
    for (const BuiltinScenario& b : BuiltinScenarios()) {
      if (b.name == name_or_file) return ParseScenario(b.toml, "builtin:" + b.name, b.name, out, error);
    }
    std::error_code ec;
    if (!std::filesystem::is_regular_file(name_or_file, ec)) {
      std::string names;
      for (const BuiltinScenario& b : BuiltinScenarios()) names += (names.empty() ? "" : ", ") + b.name;
      *error = "scenario '" + name_or_file + "': no built-in scenario of that name and no such file (built-ins: " +
               names + ")";
      return false;
    }
  }
  return LoadScenarioFile(name_or_file, out, error);
}

sim::SimOptions SimOptionsFor(const Scenario& scenario) {
  sim::SimOptions o = scenario.mismatch.randomize ? sim::SimOptions::Table5() : sim::SimOptions{};
  o.torque_delay_steps = scenario.actuator_delay;
  o.noise_joint_pos = scenario.noise.joint_pos;
  o.noise_joint_vel = scenario.noise.joint_vel;
  o.noise_orientation = scenario.noise.orientation;
  o.noise_gyro = scenario.noise.gyro;
  o.noise_velocity = scenario.noise.velocity;
  o.noise_seed = scenario.seed;
  o.mass_scale = scenario.mismatch.mass_scale;
  o.com_scale = scenario.mismatch.com_scale;
  o.friction_scale = scenario.mismatch.friction_scale;
  return o;
}

sim::TerrainSpec TerrainFor(const Scenario& scenario) {
  sim::TerrainSpec t = scenario.terrain;
  if (t.half_size > 0) return t;
  // The commanded path length bounds how far the robot should get; half again as much
  // plus 5 m leaves room for drift and overshoot.
  constexpr double kDt = 0.01;
  const long n = std::lround(scenario.duration / kDt);
  double path = 0;
  for (long i = 0; i < n; ++i) {
    const control::VelocityCommand c = CommandAt(scenario, (static_cast<double>(i) + 0.5) * kDt);
    path += std::hypot(c.vx, c.vy) * kDt;
  }
  // Whole metres; the tolerance keeps round-off from adding one.
  t.half_size = std::clamp(std::ceil(1.5 * path + 5 - 1e-6), 10.0, kMaxHalfSize);
  return t;
}

}  // namespace cascade::eval
