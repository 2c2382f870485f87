// Tests that the dependency-free inference header reproduces the library: a random policy
// saved by the library and read back by the header's own JSON reader evaluates bit for bit
// like the in-memory policy, and an independent forward pass over the same file, parsed
// with nlohmann::json, agrees to 1e-12.
#include <cascade/policy_inference.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "cascade/control/motion_policy.h"
#include "support/policies.h"
#include "support/robots.h"
#include "support/test_support.h"

namespace cascade::policy {
namespace {

// A straightforward reading of the file format: s_norm = (s - offset) * scale, ReLU hidden
// layers, sigmoid output, action = lo + (hi - lo) * sigmoid.
struct ReferenceNet {
  explicit ReferenceNet(const nlohmann::json& j) {
    offset = j.at("input_offset").get<std::vector<double>>();
    scale = j.at("input_scale").get<std::vector<double>>();
    for (const auto& o : j.at("outputs")) {
      lo.push_back(o.at("lo").get<double>());
      hi.push_back(o.at("hi").get<double>());
    }
    for (const auto& l : j.at("layers")) {
      Layer layer;
      layer.inputs = l.at("inputs").get<int>();
      layer.outputs = l.at("outputs").get<int>();
      layer.relu = l.at("activation").get<std::string>() == "relu";
      layer.weights = l.at("weights").get<std::vector<double>>();
      layer.biases = l.at("biases").get<std::vector<double>>();
      layers.push_back(layer);
    }
  }
  std::vector<double> Forward(const std::vector<double>& s) const {
    std::vector<double> x(s.size());
    for (size_t i = 0; i < s.size(); ++i) x[i] = (s[i] - offset[i]) * scale[i];
    for (const Layer& l : layers) {
      std::vector<double> y(l.outputs);
      for (int o = 0; o < l.outputs; ++o) {
        double z = l.biases[o];
        for (int i = 0; i < l.inputs; ++i) z += l.weights[static_cast<size_t>(o) * l.inputs + i] * x[i];
        y[o] = l.relu ? std::max(z, 0.0) : 1.0 / (1.0 + std::exp(-z));
      }
      x = y;
    }
    for (size_t o = 0; o < x.size(); ++o) x[o] = lo[o] + (hi[o] - lo[o]) * x[o];
    return x;
  }
  struct Layer {
    int inputs = 0, outputs = 0;
    bool relu = true;
    std::vector<double> weights, biases;
  };
  std::vector<double> offset, scale, lo, hi;
  std::vector<Layer> layers;
};

class InferenceHeaderTest : public ::testing::TestWithParam<const char*> {};

TEST_P(InferenceHeaderTest, MatchesTheLibraryBitForBit) {
  const robot::RobotDescription d = test::LoadAsset(GetParam()).description;
  Policy library = control::MakePolicy(d);
  std::mt19937_64 rng(2024);
  std::normal_distribution<double> weight(0, 0.25);
  std::vector<double> params(library.ParameterCount());
  for (double& p : params) p = weight(rng);
  control::SetParameters(params.data(), &library);
  std::uniform_real_distribution<double> offset(-0.5, 0.5), scale(0.5, 2.0);
  for (double& o : library.input_offset) o = offset(rng);
  for (double& s : library.input_scale) s = scale(rng);

  test::TempDir dir;
  const std::string path = dir / "policy.json";
  std::string error;
  ASSERT_TRUE(control::SavePolicy(library, {{"seed", 2024}}, path, &error)) << error;

  // (a) The header's own reader.
  Policy header;
  ASSERT_TRUE(LoadPolicyFile(path, &header, &error)) << error;
  ASSERT_EQ(header.ParameterCount(), library.ParameterCount());
  ASSERT_EQ(header.input_count(), library.input_count());
  ASSERT_EQ(header.output_count(), library.output_count());
  // (b) nlohmann::json and the reference forward pass.
  const ReferenceNet reference(nlohmann::json::parse(test::ReadText(path)));

  std::uniform_real_distribution<double> feature(-1.5, 1.5);
  std::vector<double> s(library.input_count());
  std::vector<double> a_lib(library.output_count()), a_header(library.output_count());
  std::vector<double> scratch_lib(library.ScratchSize()), scratch_header(header.ScratchSize());
  double max_diff = 0;
  long saturated = 0, mid = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    for (double& x : s) x = feature(rng);
    library.Evaluate(s.data(), a_lib.data(), scratch_lib.data());
    header.Evaluate(s.data(), a_header.data(), scratch_header.data());
    const std::vector<double> a_ref = reference.Forward(s);
    ASSERT_EQ(a_ref.size(), a_lib.size());
    for (size_t o = 0; o < a_lib.size(); ++o) {
      ASSERT_EQ(a_header[o], a_lib[o]) << "trial " << trial << " output " << o;
      max_diff = std::max(max_diff, std::abs(a_ref[o] - a_lib[o]));
      const double u = (a_lib[o] - library.outputs[o].lo) / (library.outputs[o].hi - library.outputs[o].lo);
      (u < 1e-6 || u > 1 - 1e-6 ? saturated : mid) += 1;
    }
  }
  EXPECT_LE(max_diff, 1e-12);
  // The comparison means something only if the outputs vary and are not pinned to a bound.
  EXPECT_GT(mid, 9 * saturated) << "mid-range " << mid << ", saturated " << saturated;
}

INSTANTIATE_TEST_SUITE_P(Robots, InferenceHeaderTest, ::testing::Values("cassie", "digit", "rabbit"),
                         test::StringParamName());

TEST(InferenceHeaderTest, ParsePolicyReportsProblems) {
  Policy p;
  std::string error;
  EXPECT_FALSE(ParsePolicy("{\"format\": \"cascade-policy\", \"version\":", &p, &error));
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;
  EXPECT_FALSE(ParsePolicy("{\"format\": \"cascade-policy\", \"version\": 1", &p, &error));
  EXPECT_NE(error.find("byte 41"), std::string::npos) << error;  // Where the text ends.
  EXPECT_FALSE(ParsePolicy("{} x", &p, &error));
  EXPECT_NE(error.find("trailing"), std::string::npos) << error;
  EXPECT_FALSE(ParsePolicy("{\"format\": \"cascade-policy\", \"version\": 7}", &p, &error));
  EXPECT_NE(error.find("version 7"), std::string::npos) << error;
}

// Hostile edits of a real policy file: each one is refused with its reason, none crashes
// or is read as something else.
TEST(InferenceHeaderTest, ParsePolicyRefusesHostileEdits) {
  const std::string text = test::ReadText(test::PoliciesDir() + "/rabbit.json");
  Policy p;
  std::string error;
  ASSERT_TRUE(ParsePolicy(text, &p, &error)) << error;
  const nlohmann::json good = nlohmann::json::parse(text);
  const auto refused = [&](nlohmann::json j, const std::string& expected) {
    Policy q;
    std::string why;
    EXPECT_FALSE(ParsePolicy(j.dump(), &q, &why)) << "accepted: " << expected;
    EXPECT_NE(why.find(expected), std::string::npos) << why;
  };
  nlohmann::json j = good;
  std::swap(j["outputs"][0]["lo"], j["outputs"][0]["hi"]);
  refused(j, "output 0: lo must be below hi");
  j = good;
  j["outputs"][1]["coefficient"] = 2147483653.0;
  refused(j, "output 1 needs joint, coefficient (0..5)");
  j = good;
  j["outputs"][1]["coefficient"] = 1.5;
  refused(j, "output 1 needs joint, coefficient (0..5)");
  j = good;
  j["layers"][0]["outputs"] = 2147483653.0;
  refused(j, "layer 0 needs inputs and outputs (whole numbers 1..4096)");
  j = good;
  j["layers"][0]["inputs"] = -3;
  refused(j, "layer 0 needs inputs and outputs");
  j = good;
  j["version"] = 1e300;
  refused(j, "bad \"version\"");
  // Out of double's range in the text: strtod gives infinity, which no field may hold.
  j = good;
  j["step_duration"] = 0.4242424242;
  std::string huge = j.dump();
  huge.replace(huge.find("0.4242424242"), 12, "1e999");
  EXPECT_FALSE(ParsePolicy(huge, &p, &error));
  EXPECT_NE(error.find("step_duration"), std::string::npos) << error;
  // A key given twice: the JSON is ambiguous, so it is refused rather than read either way.
  std::string twice = text;
  twice.insert(twice.rfind('}'), ", \"version\": 1");
  EXPECT_FALSE(ParsePolicy(twice, &p, &error));
  EXPECT_NE(error.find("duplicate key \"version\""), std::string::npos) << error;
}

}  // namespace
}  // namespace cascade::policy
