#include "cascade/control/motion_policy.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "cascade/control/features.h"
#include "cascade/io/files.h"

namespace cascade::control {

policy::Policy MakePolicy(const robot::RobotDescription& d) {
  policy::Policy p;
  p.robot = d.name;
  p.features = FeatureNames(d.planar);
  p.step_duration = d.step_duration;
  const int n_in = static_cast<int>(p.features.size());
  p.input_offset.assign(n_in, 0.0);
  p.input_scale.assign(n_in, 1.0);
  for (const robot::PolicyJointSpec& j : d.policy.joints) {
    for (int k = 1; k <= kFreeCoefficients; ++k) p.outputs.push_back({j.role, k, j.lo, j.hi});
  }
  int inputs = n_in;
  std::vector<int> sizes;
  for (double h : d.policy.hidden) sizes.push_back(static_cast<int>(h));
  sizes.push_back(static_cast<int>(p.outputs.size()));
  for (size_t i = 0; i < sizes.size(); ++i) {
    policy::Layer l;
    l.inputs = inputs;
    l.outputs = sizes[i];
    l.relu = i + 1 < sizes.size();
    l.weights.assign(static_cast<size_t>(l.inputs) * l.outputs, 0.0);
    l.biases.assign(l.outputs, 0.0);
    p.layers.push_back(std::move(l));
    inputs = sizes[i];
  }
  return p;
}

void SetParameters(const double* params, policy::Policy* p) {
  size_t k = 0;
  for (policy::Layer& l : p->layers) {
    for (double& w : l.weights) w = params[k++];
    for (double& b : l.biases) b = params[k++];
  }
}

std::vector<double> GetParameters(const policy::Policy& p) {
  std::vector<double> out;
  out.reserve(p.ParameterCount());
  for (const policy::Layer& l : p.layers) {
    out.insert(out.end(), l.weights.begin(), l.weights.end());
    out.insert(out.end(), l.biases.begin(), l.biases.end());
  }
  return out;
}

namespace {

// splitmix64: a tiny, fully specified generator, so initial weights do not depend on the
// standard library's distribution implementations.
uint64_t SplitMix(uint64_t* state) {
  uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double StandardNormal(uint64_t* state) {
  // Box-Muller on two uniforms in (0, 1].
  const double u1 = (static_cast<double>(SplitMix(state) >> 11) + 1.0) * (1.0 / 9007199254740992.0);
  const double u2 = static_cast<double>(SplitMix(state) >> 11) * (1.0 / 9007199254740992.0);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

}  // namespace

std::vector<double> RandomParameters(const policy::Policy& p, uint64_t seed, double output_scale) {
  uint64_t state = seed ^ 0x5eedc0dec0ffee11ULL;
  std::vector<double> out;
  out.reserve(p.ParameterCount());
  for (size_t l = 0; l < p.layers.size(); ++l) {
    const policy::Layer& layer = p.layers[l];
    const bool last = l + 1 == p.layers.size();
    const double scale = (last ? output_scale : std::sqrt(2.0)) / std::sqrt(static_cast<double>(layer.inputs));
    for (size_t i = 0; i < layer.weights.size(); ++i) out.push_back(scale * StandardNormal(&state));
    for (size_t i = 0; i < layer.biases.size(); ++i) out.push_back(0.0);
  }
  return out;
}

bool MakeFixedPolicy(const robot::RobotDescription& d, const std::vector<double>& coefficients, policy::Policy* out,
                     std::string* error) {
  policy::Policy p = MakePolicy(d);
  if (coefficients.size() != p.outputs.size()) {
    *error = "expected " + std::to_string(p.outputs.size()) + " coefficients (" +
             std::to_string(d.policy.joints.size()) + " joints x " + std::to_string(kFreeCoefficients) + "), got " +
             std::to_string(coefficients.size());
    return false;
  }
  policy::Layer& last = p.layers.back();
  for (size_t o = 0; o < p.outputs.size(); ++o) {
    const policy::OutputSpec& spec = p.outputs[o];
    const double u = (coefficients[o] - spec.lo) / (spec.hi - spec.lo);
    if (!(u > 0 && u < 1)) {
      *error = fmt::format("{} coefficient {} = {:g} lies outside its range ({:g}, {:g})", spec.joint, spec.coefficient,
                           coefficients[o], spec.lo, spec.hi);
      return false;
    }
    last.biases[o] = std::log(u / (1 - u));  // sigmoid^-1
  }
  *out = std::move(p);
  return true;
}

bool AnchorAtZeroFeatures(const policy::Policy& gait, policy::Policy* p, std::string* error) {
  if (gait.outputs.size() != p->outputs.size() || gait.input_count() != p->input_count()) {
    *error = fmt::format("the gait plans {} values from {} features, the policy {} from {}", gait.outputs.size(),
                         gait.input_count(), p->outputs.size(), p->input_count());
    return false;
  }
  const size_t n = p->outputs.size();
  std::vector<double> zeros(static_cast<size_t>(p->input_count()), 0.0);
  std::vector<double> target(n), current(n);
  std::vector<double> scratch(std::max(gait.ScratchSize(), p->ScratchSize()));
  gait.Evaluate(zeros.data(), target.data(), scratch.data());
  p->Evaluate(zeros.data(), current.data(), scratch.data());
  auto logit = [](double u) { return std::log(u / (1 - u)); };
  policy::Layer& last = p->layers.back();
  for (size_t o = 0; o < n; ++o) {
    const policy::OutputSpec& spec = p->outputs[o];
    if (gait.outputs[o].joint != spec.joint || gait.outputs[o].coefficient != spec.coefficient) {
      *error = fmt::format("output {} is {} alpha[{}] in the gait but {} alpha[{}] in the policy", o,
                           gait.outputs[o].joint, gait.outputs[o].coefficient, spec.joint, spec.coefficient);
      return false;
    }
    const double want = (target[o] - spec.lo) / (spec.hi - spec.lo);
    const double have = (current[o] - spec.lo) / (spec.hi - spec.lo);
    if (!(want > 0 && want < 1) || !(have > 0 && have < 1)) {
      *error = fmt::format("{} alpha[{}] = {:.4f} lies outside its range ({}, {})", spec.joint, spec.coefficient,
                           target[o], spec.lo, spec.hi);
      return false;
    }
    last.biases[o] += logit(want) - logit(have);
  }
  return true;
}

std::string PolicyText(const policy::Policy& p, const nlohmann::json& metadata) {
  nlohmann::json j;
  j["format"] = "cascade-policy";
  j["version"] = policy::kPolicyFormatVersion;
  j["robot"] = p.robot;
  j["step_duration"] = p.step_duration;
  j["features"] = p.features;
  j["input_offset"] = p.input_offset;
  j["input_scale"] = p.input_scale;
  j["parameters"] = p.ParameterCount();
  j["outputs"] = nlohmann::json::array();
  for (const policy::OutputSpec& o : p.outputs) {
    j["outputs"].push_back({{"joint", o.joint}, {"coefficient", o.coefficient}, {"lo", o.lo}, {"hi", o.hi}});
  }
  j["layers"] = nlohmann::json::array();
  for (const policy::Layer& l : p.layers) {
    j["layers"].push_back({{"inputs", l.inputs},
                           {"outputs", l.outputs},
                           {"activation", l.relu ? "relu" : "sigmoid"},
                           {"weights", l.weights},
                           {"biases", l.biases}});
  }
  j["metadata"] = metadata.is_null() ? nlohmann::json::object() : metadata;
  // nlohmann writes doubles with round-trip precision, so weights come back bit for bit.
  return j.dump(1) + "\n";
}

bool SavePolicy(const policy::Policy& p, const nlohmann::json& metadata, const std::string& path, std::string* error) {
  return io::WriteFileAtomically(path, PolicyText(p, metadata), error);
}

bool LoadPolicyForRobot(const std::string& path, const robot::RobotDescription& d, policy::Policy* out,
                        std::string* error, std::string* warning) {
  policy::Policy p;
  if (!policy::LoadPolicyFile(path, &p, error)) return false;
  // Another robot's name: fine when the roles fit; when they do not, the name is the news.
  const std::string other = p.robot != d.name ? "policy is for robot '" + p.robot + "', not '" + d.name + "': " : "";
  if (p.features != FeatureNames(d.planar)) {
    *error = path + ": " + other + "policy features do not match robot '" + d.name + "'";
    return false;
  }
  const policy::Policy expected = MakePolicy(d);
  if (p.outputs.size() != expected.outputs.size()) {
    *error = path + ": " + other + "policy plans " + std::to_string(p.outputs.size()) + " coefficients, robot '" + d.name +
             "' expects " + std::to_string(expected.outputs.size());
    return false;
  }
  for (size_t i = 0; i < p.outputs.size(); ++i) {
    if (p.outputs[i].joint != expected.outputs[i].joint || p.outputs[i].coefficient != expected.outputs[i].coefficient) {
      *error = path + ": " + other + "output " + std::to_string(i) + " is " + p.outputs[i].joint + "[" +
               std::to_string(p.outputs[i].coefficient) + "], the robot expects " + expected.outputs[i].joint + "[" +
               std::to_string(expected.outputs[i].coefficient) + "]";
      return false;
    }
  }
  if (!other.empty() && warning) {
    *warning = path + ": policy recorded for robot '" + p.robot + "' runs on '" + d.name +
               "' (the same features and planned joint roles)";
  }
  *out = std::move(p);
  return true;
}

}  // namespace cascade::control
