#include "cascade/eval/suites/checks.h"

#include <fmt/core.h>

#include <cmath>

namespace cascade::eval::suites {

std::vector<CommandKeyframe> ConstantCommand(double vx, double vy) { return {{.t = 0, .vx = vx, .vy = vy}}; }

bool CheckDuration(const char* suite, const char* key, double seconds, std::string* error) {
  if (seconds > 0 && seconds <= kMaxRunSeconds) return true;
  *error = fmt::format("{}: {} must be in (0, {}] s (got {})", suite, key, kMaxRunSeconds, seconds);
  return false;
}

bool CheckCommand(const char* suite, double vx, double vy, const std::vector<CommandKeyframe>& command,
                  std::string* error) {
  auto finite = [](double x) { return std::isfinite(x); };
  if (!finite(vx) || !finite(vy)) {
    *error = fmt::format("{}: the command must be finite (got vx {}, vy {})", suite, vx, vy);
    return false;
  }
  for (size_t i = 0; i < command.size(); ++i) {
    const CommandKeyframe& k = command[i];
    if (!finite(k.t) || k.t < 0 || (i > 0 && !(k.t > command[i - 1].t)) || !finite(k.vx) || !finite(k.vy) ||
        !finite(k.heading)) {
      *error = fmt::format("{}: command[{}]: keyframe times must be >= 0 and increase, values finite", suite, i);
      return false;
    }
  }
  return true;
}

Scenario Walk(const std::string& name, const std::string& description, double vx, double vy,
              const std::vector<CommandKeyframe>& command, double duration) {
  Scenario s;
  s.name = name;
  s.description = description;
  s.duration = duration;
  s.command = command.empty() ? ConstantCommand(vx, vy) : command;
  return s;
}

}  // namespace cascade::eval::suites
