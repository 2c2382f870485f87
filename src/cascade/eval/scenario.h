// Evaluation scenarios (scenarios/README.md) are data: a TOML file a user can write, read into
// the plain struct below by one visitor, validated with one-line "FILE: KEY: problem"
// messages. The built-in scenarios are the shipped files of the top-level scenarios/
// folder, compiled in (adding a file there adds a built-in). scenarios/README.md lists
// every key with its unit and default.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cascade/control/features.h"
#include "cascade/sim/simulation.h"
#include "cascade/sim/terrain.h"

namespace cascade::eval {

/// One keyframe of the velocity command profile: at time t the command is (vx, vy,
/// heading); between keyframes it is interpolated linearly, before the first and after the
/// last keyframe it holds.
struct CommandKeyframe {
  double t = 0;        ///< s from the start.
  double vx = 0;       ///< v_x^d, forward in the heading frame (m/s).
  double vy = 0;       ///< v_y^d, to the left in the heading frame (m/s).
  double heading = 0;  ///< q_phi^d, desired yaw in the world (rad).
};

/// The frame a push force is given in: the world's, or the robot's heading frame (x
/// forward, y left, z up) at the moment the push starts.
enum class PushFrame { kWorld, kHeading };

/// An external force on one body for a while (Figs. 11-12: pushes on the torso).
struct PushSpec {
  double start = 0;         ///< s from the start.
  double duration = 0.1;    ///< s; > 0.
  sim::Vec3 force{};        ///< N, in `frame`.
  PushFrame frame = PushFrame::kWorld;
  std::string body;         ///< MJCF body name; empty: the robot's base body.
};

/// Fixed model mismatch (the simulated robot differs from the nominal model).
struct MismatchSpec {
  double mass_scale = 1;      ///< Every link's mass (and inertia) x this.
  double com_scale = 1;       ///< Every link's COM offset from its frame x this.
  double friction_scale = 1;  ///< Every geom's sliding friction x this.
  /// Table 5 dynamics randomization (every link's mass x U[0.85, 1.15], COM offset
  /// x U[0.95, 1.05], around the scales above), drawn once from randomize_seed.
  bool randomize = false;
  uint64_t randomize_seed = 0;
};

/// Sensor noise: standard deviations of zero-mean Gaussian noise on what the controller
/// reads (sim::SimOptions' noise fields).
struct NoiseSpec {
  double joint_pos = 0;    ///< rad.
  double joint_vel = 0;    ///< rad/s.
  double orientation = 0;  ///< rad, on roll, pitch and yaw.
  double gyro = 0;         ///< rad/s.
  double velocity = 0;     ///< m/s, on the base linear velocity.
};

/// A whole scenario. Every field has a default: 10 s standing (zero command) on flat
/// ground, no pushes, no mismatch, no noise, no delay.
struct Scenario {
  std::string name = "unnamed";
  std::string description;
  std::string source;  ///< Where it came from ("builtin:NAME" or the file); names it in messages.
  double duration = 10;  ///< s.
  std::vector<CommandKeyframe> command;  ///< Empty: zero command, heading 0.
  std::vector<PushSpec> pushes;          ///< In start order, not overlapping.
  /// The ground. slope_heading defaults to the initial commanded heading, so a positive
  /// slope rises along the walking direction; half_size 0 means "large enough for the
  /// commanded path" (TerrainFor).
  sim::TerrainSpec terrain{.half_size = 0};
  MismatchSpec mismatch;
  NoiseSpec noise;
  int actuator_delay = 0;  ///< Simulation steps between commanded and applied torques.
  uint64_t seed = 0;       ///< Seeds the sensor noise.
};

/// The command at time `t` (s): keyframes interpolated linearly, held outside them.
control::VelocityCommand CommandAt(const Scenario& scenario, double t);

/// Parses scenario TOML. `file` names the text in messages ("FILE: KEY: problem", or
/// "FILE:LINE: ..." for TOML syntax errors); a missing `name` becomes `default_name`.
/// Rejects unknown keys, wrong types and values out of range; on failure `*out` is kept.
bool ParseScenario(const std::string& text, const std::string& file, const std::string& default_name,
                   Scenario* out, std::string* error);

/// Reads a scenario file (its name defaults to the file name without .toml).
bool LoadScenarioFile(const std::string& path, Scenario* out, std::string* error);

/// A built-in scenario: its name and the TOML text it is made from.
struct BuiltinScenario {
  std::string name;
  std::string toml;
};
/// Every built-in scenario, sorted by name (the shipped scenarios/*.toml files).
const std::vector<BuiltinScenario>& BuiltinScenarios();

/// A built-in scenario by name, or else a scenario file: an argument with a '/' or ending
/// in ".toml" is always a file. The error for an unknown name lists the built-ins.
bool FindScenario(const std::string& name_or_file, Scenario* out, std::string* error);

/// The simulation options the scenario asks for (noise, its seed, delay, mismatch).
sim::SimOptions SimOptionsFor(const Scenario& scenario);

/// The terrain to compile: the scenario's, with half_size (when 0) grown to cover the
/// commanded path from the origin with a margin (at least 10 m).
sim::TerrainSpec TerrainFor(const Scenario& scenario);

}  // namespace cascade::eval
