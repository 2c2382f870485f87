// Proves the inference header is dependency-free: this translation unit includes only
// <cascade/policy_inference.h> (plus <cstdio> to print), is compiled as C++17 with only
// ${PROJECT_SOURCE_DIR}/include on the include path, and links no library but the C++
// standard library. It loads the shipped Cassie step-in-place policy and checks its
// outputs: 24 coefficients, equal whatever the features to the hand-chosen set of
// policies/cassie_step_in_place.toml.
//
// Usage: inference_standalone <policy.json>. Exit code 0 on success.
#include <cascade/policy_inference.h>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <policy.json>\n", argv[0]);
    return 2;
  }
  cascade::policy::Policy p;
  std::string error;
  if (!cascade::policy::LoadPolicyFile(argv[1], &p, &error)) {
    std::fprintf(stderr, "FAIL: %s\n", error.c_str());
    return 1;
  }
  // [coefficients] of policies/cassie_step_in_place.toml, in the action layout.
  const double expected[] = {0.05, 0.05, 0.05, 0.05, 0.0,  0.0,  0.0,  0.0,  0.75, 0.65, 0.45, 0.45,
                             -1.9, -1.5, -0.9, -0.9, 0.0,  0.0,  0.0,  0.0,  -0.8, -0.8, -0.8, -0.8};
  const int n_expected = static_cast<int>(sizeof(expected) / sizeof(expected[0]));
  std::printf("robot %s, %d features, %d outputs, %zu parameters\n", p.robot.c_str(), p.input_count(),
              p.output_count(), p.ParameterCount());
  int failures = 0;
  if (p.robot != "cassie" || p.input_count() != 6 || p.output_count() != n_expected ||
      p.outputs.size() != static_cast<size_t>(n_expected) || p.ParameterCount() != 4184) {
    std::fprintf(stderr, "FAIL: expected a cassie policy, 6 features, %d outputs, 4184 parameters\n", n_expected);
    return 1;
  }
  std::vector<double> action(p.output_count()), scratch(p.ScratchSize());
  const double feature_sets[3][6] = {{0, 0, 0, 0, 0, 0}, {0.3, -0.2, 0.25, -0.1, -0.05, 0.1}, {-1, 1, 2, -2, 3, -3}};
  for (const auto& features : feature_sets) {
    p.Evaluate(features, action.data(), scratch.data());
    for (int o = 0; o < n_expected; ++o) {
      const double diff = std::fabs(action[o] - expected[o]);
      if (!(diff <= 1e-12)) {
        std::fprintf(stderr, "FAIL: output %d (%s[%d]) = %.17g, expected %.17g\n", o, p.outputs[o].joint.c_str(),
                     p.outputs[o].coefficient, action[o], expected[o]);
        ++failures;
      }
    }
  }
  for (int o = 0; o < n_expected; ++o) {
    std::printf("%s[%d] = %.6f\n", p.outputs[o].joint.c_str(), p.outputs[o].coefficient, action[o]);
  }
  if (failures > 0) return 1;
  std::printf("OK: %d outputs\n", p.output_count());
  return 0;
}
