// What the suites of this folder share to check their options and build their runs.
#pragma once

#include <string>
#include <vector>

#include "cascade/eval/scenario.h"

namespace cascade::eval::suites {

/// The longest run a suite may ask for, as a scenario file's duration (s).
inline constexpr double kMaxRunSeconds = 3600;

/// A command held from t = 0.
std::vector<CommandKeyframe> ConstantCommand(double vx, double vy);

/// `seconds` in (0, kMaxRunSeconds]; else "SUITE: KEY must be in (0, 3600] s (got X)".
bool CheckDuration(const char* suite, const char* key, double seconds, std::string* error);

/// A finite constant command, and keyframes (if any) at increasing times >= 0 with finite values.
bool CheckCommand(const char* suite, double vx, double vy, const std::vector<CommandKeyframe>& command,
                  std::string* error);

/// A walk of `duration` s on flat ground: the constant command, or `command` when given.
Scenario Walk(const std::string& name, const std::string& description, double vx, double vy,
              const std::vector<CommandKeyframe>& command, double duration);

}  // namespace cascade::eval::suites
