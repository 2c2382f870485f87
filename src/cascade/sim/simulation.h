// The simulation core: a World (robot + terrain compiled once, const, shared by threads)
// and a Simulation (one per thread: its own mjData and, for dynamics randomization, its
// own copy of the model). Measure() fills the Measurements a controller reads.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "cascade/control/measurements.h"
#include "cascade/math/angle.h"
#include "cascade/mj/handles.h"
#include "cascade/robot/robot_model.h"
#include "cascade/sim/terrain.h"

namespace cascade::sim {

// What a controller reads is the controller's type (control/measurements.h); the
// simulation fills it, as a robot's state estimator would.
using control::FootState;
using control::Measurements;
using control::Vec3;
using math::RollPitchYaw;

/// A robot on a terrain, compiled. Immutable after Create.
class World {
 public:
  /// Compiles `robot` with `terrain`; one-line error on failure.
  static std::unique_ptr<World> Create(const robot::RobotAsset& robot, const TerrainSpec& terrain,
                                       std::string* error);

  const mjModel* model() const { return model_.get(); }
  const robot::RobotDescription& description() const { return description_; }
  const robot::RobotIndex& index() const { return index_; }
  const TerrainSpec& terrain() const { return terrain_; }
  const TerrainHeight& height() const { return height_; }

 private:
  World(const TerrainSpec& terrain) : terrain_(terrain), height_(terrain) {}
  mj::ModelPtr model_;
  robot::RobotDescription description_;
  robot::RobotIndex index_;
  TerrainSpec terrain_;
  TerrainHeight height_;
};

/// Table 5 dynamics randomization and the sim-to-real options.
struct SimOptions {
  double mass_scale_min = 1, mass_scale_max = 1;  ///< Link mass factor range.
  double com_scale_min = 1, com_scale_max = 1;    ///< Link COM offset factor range.
  /// Fixed model mismatch, applied once at construction (deterministic, no draws): every
  /// link's mass and inertia x mass_scale, every link's COM offset x com_scale, every
  /// geom's sliding friction x friction_scale (MuJoCo takes the larger friction of a
  /// contact pair, so scaling all geoms scales every contact). Randomize draws around it.
  double mass_scale = 1, com_scale = 1, friction_scale = 1;
  int torque_delay_steps = 0;   ///< Commanded torques reach the joints this many steps late.
  double noise_joint_pos = 0;   ///< Std-dev of joint position noise (rad).
  double noise_joint_vel = 0;   ///< Std-dev of joint velocity noise (rad/s).
  double noise_orientation = 0; ///< Std-dev of roll/pitch/yaw noise (rad).
  double noise_gyro = 0;        ///< Std-dev of angular rate noise (rad/s).
  double noise_velocity = 0;    ///< Std-dev of base linear velocity noise (m/s).
  uint64_t noise_seed = 0;
  /// Measure the COM velocity (Measurements::com_velocity, a loop over every body each
  /// tick). Only the standing balance controller reads it; training's episodes skip it.
  bool measure_com_velocity = true;

  /// Table 5 ranges: mass x[0.85, 1.15], COM x[0.95, 1.05].
  static SimOptions Table5() {
    SimOptions o;
    o.mass_scale_min = 0.85;
    o.mass_scale_max = 1.15;
    o.com_scale_min = 0.95;
    o.com_scale_max = 1.05;
    return o;
  }
};

/// A saved physical state (enough to restart bit-identically).
struct State {
  double time = 0;
  std::vector<double> qpos;
  std::vector<double> qvel;
};

/// Per-thread simulation of one World.
class Simulation {
 public:
  Simulation(const World& world, const SimOptions& options = {});

  /// Resets to the robot's standing keyframe, placed on the terrain at (x, y) with heading.
  void ResetToStand(double x = 0, double y = 0, double yaw = 0);
  /// Resets to a saved state.
  void Reset(const State& state);
  /// Saves the current state.
  State Save() const;

  /// Draws new link masses and COMs from the option ranges (Table 5), from `seed`, as
  /// factors of the (mismatched) nominal model.
  void Randomize(uint64_t seed);
  /// Returns to the nominal model (with the options' fixed mismatch).
  void RestoreNominal();

  /// Sets joint-side torques, one per actuator in MuJoCo order; clipped to the limits and
  /// delayed by `torque_delay_steps`. Allocation-free.
  void SetTorques(const double* torques);

  /// Pushes a body (a body id of model(); -1: the base) with a world-frame force (N) and
  /// torque (N m) at its COM for `duration` s from now. A new push replaces a running one.
  void Push(const Vec3& force, double duration, const Vec3& torque = {0, 0, 0}, int body = -1);
  /// The push force that the next Step applies (zero when no push is running).
  Vec3 push_force() const;
  /// The body the last push acts on.
  int push_body() const { return push_body_; }

  /// Advances one time step.
  void Step();

  /// Refreshes and returns the measurements of the current state. Allocation-free.
  const Measurements& Measure();

  /// True when the state holds NaN/Inf or MuJoCo counted an instability (a bad qpos,
  /// qvel or qacc: MuJoCo then resets the state to the model's default, time included).
  bool Unstable() const;
  /// What made the simulation unstable, for a summary: "MuJoCo: bad qacc (the
  /// simulation diverged and MuJoCo reset it)" or "NaN in the state"; empty when stable.
  std::string InstabilityDescription() const;

  const mjModel* model() const { return model_; }
  mjData* data() { return data_.get(); }
  const mjData* data() const { return data_.get(); }
  const World& world() const { return world_; }
  const SimOptions& options() const { return options_; }
  const robot::RobotIndex& index() const { return world_.index(); }
  const robot::RobotDescription& description() const { return world_.description(); }
  double time() const { return data_->time; }

 private:
  const World& world_;
  SimOptions options_;
  mj::ModelPtr own_model_;  // Private copy when randomization is on.
  mjModel* model_;
  mj::DataPtr data_;
  std::vector<double> nominal_mass_, nominal_inertia_, nominal_ipos_;
  std::vector<double> delay_line_;  // (torque_delay_steps + 1) x nu ring buffer.
  int delay_head_ = 0;
  Vec3 push_force_{}, push_torque_{};
  double push_until_ = -1;
  int push_body_ = -1;
  Measurements meas_;
  std::mt19937_64 noise_rng_;
  std::normal_distribution<double> normal_{0, 1};
};

}  // namespace cascade::sim
