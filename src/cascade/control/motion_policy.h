// The motion policy pi_y (III-C, V-B) on the library side: building the network of
// Table 1 for a robot, its flat parameter vector (what Evolution Strategies optimizes),
// and policy files. Evaluation is the dependency-free include/cascade/policy_inference.h,
// so the library and a real-time deployment compute the same numbers bit for bit.
#pragma once

#include <cascade/policy_inference.h>

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "cascade/control/bezier.h"
#include "cascade/robot/robot_model.h"

namespace cascade::control {

/// Free Bezier coefficients per planned joint: 1..M-1 (0 and M are fixed by impact
/// invariance and continuity).
inline constexpr int kFreeCoefficients = kBezierOrder - 1;

/// Action layout (dimension N x 4), joint-major in the description's policy joint order:
///   [joint 0: alpha[1..4], joint 1: alpha[1..4], ...]
/// The network: features -> hidden ReLU layers -> N x 4 sigmoid outputs, each mapped into
/// its joint's range. All weights and biases zero (the default) gives mid-range outputs.
policy::Policy MakePolicy(const robot::RobotDescription& description);

/// Copies a flat parameter vector into the network: layer by layer, weights (row-major,
/// outputs x inputs) then biases. `params` holds ParameterCount() values.
void SetParameters(const double* params, policy::Policy* policy);
/// The inverse of SetParameters.
std::vector<double> GetParameters(const policy::Policy& policy);

/// Random initial parameters for training, fixed by `seed`: hidden weights ~ N(0, 2/fan_in)
/// (He), output weights ~ N(0, output_scale^2/fan_in), biases zero. Unlike all zeros, the
/// features then reach the outputs, so ES can learn feature-dependent plans from the first
/// update (with zero weights every hidden unit is 0 and only the output biases matter); a
/// small output_scale keeps the first plans near mid-range.
std::vector<double> RandomParameters(const policy::Policy& policy, uint64_t seed, double output_scale);

/// A fixed (not learned) policy: zero weights, biases chosen so the outputs equal
/// `coefficients` (N x 4, action layout) whatever the features. Fails when a value lies
/// outside its joint's open range.
bool MakeFixedPolicy(const robot::RobotDescription& description, const std::vector<double>& coefficients,
                     policy::Policy* out, std::string* error);

/// Shifts the output biases of `policy` so that, at zero features (standing still under a
/// zero command), it plans exactly what `gait` plans there; the other weights are kept, so
/// the plans still vary with the features. Training can then start from a known gait
/// (stepping in place) instead of mid-range outputs. Both must plan the same joints; fails
/// when a gait value lies outside `policy`'s open output range.
bool AnchorAtZeroFeatures(const policy::Policy& gait, policy::Policy* policy, std::string* error);

/// A policy file's text (policy::ParsePolicy reads it back bit for bit).
std::string PolicyText(const policy::Policy& policy, const nlohmann::json& metadata);

/// Writes a policy file atomically. `metadata` (an object; may be null) is stored under
/// "metadata": the training command, seed, config, and so on.
bool SavePolicy(const policy::Policy& policy, const nlohmann::json& metadata, const std::string& path,
                std::string* error);

/// Loads a policy file and checks it fits the robot: the same features and planned joint
/// roles (its outputs are per role, so a policy runs on any description of the robot that
/// provides them). A policy recorded for another robot name that fits is loaded, and
/// `warning` (when given) says so; one that does not fit fails with its name in the error.
/// Errors name the file.
bool LoadPolicyForRobot(const std::string& path, const robot::RobotDescription& description, policy::Policy* out,
                        std::string* error, std::string* warning = nullptr);

}  // namespace cascade::control
