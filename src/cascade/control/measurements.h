// What a controller reads each tick: the contract between a robot's sensors (or the
// simulation, sim::Simulation::Measure) and the controllers. Plain data, no dependencies,
// so that a controller for hardware needs neither the simulator nor MuJoCo's data.
#pragma once

#include <array>
#include <vector>

namespace cascade::control {

using Vec3 = std::array<double, 3>;

/// One foot as seen by the controller.
struct FootState {
  Vec3 position{};                   ///< Sole centre (the description's foot site), world.
  std::array<double, 9> rotation{};  ///< Foot frame, row-major world-from-foot.
  Vec3 linear_velocity{};            ///< World.
  Vec3 angular_velocity{};           ///< World.
  Vec3 grf{};                        ///< Estimated ground reaction force on the foot, world (N).
  bool contact = false;
};

/// What the controller reads each tick. Layout of `rpy`: roll, pitch, yaw (ZYX Euler).
struct Measurements {
  double time = 0;
  Vec3 base_position{};
  Vec3 base_velocity_world{};
  Vec3 base_velocity_heading{};           ///< World velocity rotated into the yaw (heading) frame.
  Vec3 rpy{};
  Vec3 angular_velocity_heading{};        ///< Base angular velocity in the heading frame.
  std::array<double, 9> base_rotation{};  ///< Row-major world-from-base.
  std::array<FootState, 2> foot{};        ///< Indexed by robot::Side.
  Vec3 com{};
  Vec3 com_velocity{};
  std::vector<double> qpos;  ///< Generalized positions, with joint noise (nq).
  std::vector<double> qvel;  ///< Generalized velocities, with joint noise (nv).
};

}  // namespace cascade::control
