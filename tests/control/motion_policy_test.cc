// Tests for the motion policy pi_y on the library side: Table 1's network sizes and
// parameter counts, the flat parameter vector, fixed (hand-chosen) policies, and policy
// files: a bit-exact save/load round trip and the rejection of files that do not fit.
#include "cascade/control/motion_policy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "cascade/control/features.h"
#include "support/robots.h"

namespace cascade::control {
namespace {

struct Dims {
  const char* robot;
  int features;
  int outputs;
};

class PolicyDimsTest : public ::testing::TestWithParam<Dims> {};

TEST_P(PolicyDimsTest, HasTheFeatureAndActionDimensions) {
  const Dims& e = GetParam();
  const robot::RobotAsset asset = test::LoadAsset(e.robot);
  const policy::Policy p = MakePolicy(asset.description);
  EXPECT_EQ(p.robot, e.robot);
  EXPECT_EQ(p.input_count(), e.features);
  EXPECT_EQ(p.output_count(), e.outputs);
  EXPECT_EQ(p.features, FeatureNames(asset.description.planar));
  ASSERT_EQ(p.outputs.size(), static_cast<size_t>(e.outputs));
  EXPECT_EQ(p.outputs.size(), asset.description.policy.joints.size() * kFreeCoefficients);
  // Joint-major action layout: joint i, coefficients 1..4.
  for (size_t o = 0; o < p.outputs.size(); ++o) {
    const robot::PolicyJointSpec& j = asset.description.policy.joints[o / kFreeCoefficients];
    EXPECT_EQ(p.outputs[o].joint, j.role);
    EXPECT_EQ(p.outputs[o].coefficient, static_cast<int>(o % kFreeCoefficients) + 1);
    EXPECT_EQ(p.outputs[o].lo, j.lo);
    EXPECT_EQ(p.outputs[o].hi, j.hi);
  }
  // Hidden ReLU layers, sigmoid output.
  ASSERT_EQ(p.layers.size(), asset.description.policy.hidden.size() + 1);
  for (size_t i = 0; i + 1 < p.layers.size(); ++i) EXPECT_TRUE(p.layers[i].relu) << i;
  EXPECT_FALSE(p.layers.back().relu);
  EXPECT_EQ(p.step_duration, asset.description.step_duration);
}

INSTANTIATE_TEST_SUITE_P(Robots, PolicyDimsTest,
                         ::testing::Values(Dims{"cassie", 6, 24}, Dims{"digit", 6, 28}, Dims{"rabbit", 3, 16}),
                         [](const ::testing::TestParamInfo<Dims>& p) { return std::string(p.param.robot); });

TEST(MotionPolicyTest, ParameterCountsMatchTable1) {
  EXPECT_EQ(MakePolicy(test::LoadAsset("cassie").description).ParameterCount(), 4184u);
  EXPECT_EQ(MakePolicy(test::LoadAsset("digit").description).ParameterCount(), 4316u);
}

std::vector<double> RandomParameters(size_t n, uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0, 0.5);
  std::vector<double> v(n);
  for (double& x : v) x = normal(rng);
  return v;
}

TEST(MotionPolicyTest, SetAndGetParametersRoundTrip) {
  policy::Policy p = MakePolicy(test::LoadAsset("cassie").description);
  const std::vector<double> params = RandomParameters(p.ParameterCount(), 5);
  SetParameters(params.data(), &p);
  EXPECT_EQ(GetParameters(p), params);
  // Layout: layer by layer, weights (row-major) then biases.
  EXPECT_EQ(p.layers[0].weights[0], params[0]);
  EXPECT_EQ(p.layers[0].weights.back(), params[p.layers[0].weights.size() - 1]);
  EXPECT_EQ(p.layers[0].biases[0], params[p.layers[0].weights.size()]);
  EXPECT_EQ(p.layers.back().biases.back(), params.back());
}

TEST(MotionPolicyTest, FixedPolicyGivesTheCoefficientsForAnyFeatures) {
  for (const char* robot : {"cassie", "digit", "rabbit"}) {
    SCOPED_TRACE(robot);
    const robot::RobotDescription d = test::LoadAsset(robot).description;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> unit(0.01, 0.99);
    std::vector<double> coefficients;
    for (const robot::PolicyJointSpec& j : d.policy.joints) {
      for (int k = 0; k < kFreeCoefficients; ++k) coefficients.push_back(j.lo + (j.hi - j.lo) * unit(rng));
    }
    policy::Policy p;
    std::string error;
    ASSERT_TRUE(MakeFixedPolicy(d, coefficients, &p, &error)) << error;
    std::vector<double> features(p.input_count()), action(p.output_count()), scratch(p.ScratchSize());
    std::uniform_real_distribution<double> feature(-5, 5);
    for (int trial = 0; trial < 100; ++trial) {
      for (double& f : features) f = trial == 0 ? 0.0 : feature(rng);
      p.Evaluate(features.data(), action.data(), scratch.data());
      for (size_t o = 0; o < action.size(); ++o) ASSERT_NEAR(action[o], coefficients[o], 1e-12) << "output " << o;
    }
  }
}

TEST(MotionPolicyTest, AnchoringReproducesTheGaitAtZeroFeaturesAndKeepsTheWeights) {
  const robot::RobotDescription d = test::LoadAsset("cassie").description;
  std::vector<double> coefficients;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0.05, 0.95);
  for (const robot::PolicyJointSpec& j : d.policy.joints) {
    for (int k = 0; k < kFreeCoefficients; ++k) coefficients.push_back(j.lo + (j.hi - j.lo) * unit(rng));
  }
  policy::Policy gait, p = MakePolicy(d);
  std::string error;
  ASSERT_TRUE(MakeFixedPolicy(d, coefficients, &gait, &error)) << error;
  const std::vector<double> random = control::RandomParameters(p, 7, 0.5);
  SetParameters(random.data(), &p);
  ASSERT_TRUE(AnchorAtZeroFeatures(gait, &p, &error)) << error;

  std::vector<double> features(p.input_count(), 0.0), action(p.output_count()), scratch(p.ScratchSize());
  p.Evaluate(features.data(), action.data(), scratch.data());
  for (size_t o = 0; o < action.size(); ++o) EXPECT_NEAR(action[o], coefficients[o], 1e-9) << "output " << o;
  // Only the output biases moved: the plan still depends on the features.
  const std::vector<double> anchored = GetParameters(p);
  const size_t biases_from = anchored.size() - p.layers.back().biases.size();
  for (size_t i = 0; i < biases_from; ++i) ASSERT_EQ(anchored[i], random[i]) << "parameter " << i;
  features[0] = 0.5;
  p.Evaluate(features.data(), action.data(), scratch.data());
  double moved = 0;
  for (size_t o = 0; o < action.size(); ++o) moved = std::max(moved, std::abs(action[o] - coefficients[o]));
  EXPECT_GT(moved, 1e-3);
}

TEST(MotionPolicyTest, AnchoringRejectsAGaitOfAnotherShape) {
  policy::Policy cassie = MakePolicy(test::LoadAsset("cassie").description);
  const policy::Policy rabbit = MakePolicy(test::LoadAsset("rabbit").description);
  std::string error;
  EXPECT_FALSE(AnchorAtZeroFeatures(rabbit, &cassie, &error));
  EXPECT_NE(error.find("features"), std::string::npos) << error;
}

TEST(MotionPolicyTest, FixedPolicyRejectsValuesOutsideTheRanges) {
  const robot::RobotDescription d = test::LoadAsset("cassie").description;
  const policy::Policy shape = MakePolicy(d);
  std::vector<double> mid;
  for (const policy::OutputSpec& o : shape.outputs) mid.push_back(0.5 * (o.lo + o.hi));
  policy::Policy p;
  std::string error;
  ASSERT_TRUE(MakeFixedPolicy(d, mid, &p, &error)) << error;
  const double lo = shape.outputs[9].lo, hi = shape.outputs[9].hi;  // swing_hip_pitch alpha[2].
  for (double bad : {lo, hi, lo - 0.1, hi + 0.1, std::numeric_limits<double>::quiet_NaN()}) {
    std::vector<double> c = mid;
    c[9] = bad;
    error.clear();
    EXPECT_FALSE(MakeFixedPolicy(d, c, &p, &error)) << bad;
    EXPECT_NE(error.find("swing_hip_pitch"), std::string::npos) << error;
  }
  std::vector<double> short_list(mid.begin(), mid.end() - 1);
  EXPECT_FALSE(MakeFixedPolicy(d, short_list, &p, &error));
  EXPECT_NE(error.find("24"), std::string::npos) << error;
}

class PolicyFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cassie_ = test::LoadAsset("cassie").description;
    policy_ = MakePolicy(cassie_);
    SetParameters(RandomParameters(policy_.ParameterCount(), 17).data(), &policy_);
  }
  std::string Save(const policy::Policy& p, const std::string& name) {
    const std::string path = dir_ / name;
    std::string error;
    EXPECT_TRUE(SavePolicy(p, nullptr, path, &error)) << error;
    return path;
  }
  nlohmann::json SavedJson() { return nlohmann::json::parse(test::ReadText(Save(policy_, "base.json"))); }
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = dir_ / name;
    test::WriteText(path, text);
    return path;
  }
  // Expects LoadPolicyForRobot to fail on `path` for Cassie with a message naming the file.
  void ExpectRejected(const std::string& path, const std::string& reason) {
    policy::Policy out;
    std::string error;
    EXPECT_FALSE(LoadPolicyForRobot(path, cassie_, &out, &error)) << reason;
    EXPECT_EQ(error.rfind(path, 0), 0u) << reason << ": " << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  }

  test::TempDir dir_;
  robot::RobotDescription cassie_;
  policy::Policy policy_;
};

TEST_F(PolicyFileTest, SaveThenLoadRoundTripsBitForBit) {
  // Awkward doubles as well: shortest round-trip printing must not lose a bit.
  std::vector<double> params = GetParameters(policy_);
  params[0] = 0.1;
  params[1] = 1.0 / 3.0;
  params[2] = -2.2250738585072014e-308;  // Smallest normal.
  params[3] = 4.9406564584124654e-324;   // Smallest subnormal.
  params[4] = 123456789.123456789;
  params[5] = -0.0;
  params[6] = std::nextafter(1.0, 2.0);
  SetParameters(params.data(), &policy_);
  policy_.input_offset = {0.1, -0.2, 0.3, 1e-17, 5.5, -7.25};
  policy_.input_scale = {1.5, 2.0 / 3.0, 0.7, 3.0, 0.01, 9.75};
  const std::string path = Save(policy_, "random.json");
  policy::Policy loaded;
  std::string error;
  ASSERT_TRUE(LoadPolicyForRobot(path, cassie_, &loaded, &error)) << error;
  const std::vector<double> back = GetParameters(loaded);
  ASSERT_EQ(back.size(), params.size());
  EXPECT_EQ(std::memcmp(back.data(), params.data(), params.size() * sizeof(double)), 0);
  ASSERT_EQ(loaded.input_offset.size(), policy_.input_offset.size());
  EXPECT_EQ(std::memcmp(loaded.input_offset.data(), policy_.input_offset.data(), 6 * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(loaded.input_scale.data(), policy_.input_scale.data(), 6 * sizeof(double)), 0);
  EXPECT_EQ(loaded.robot, "cassie");
  EXPECT_EQ(loaded.features, policy_.features);
  EXPECT_EQ(loaded.step_duration, policy_.step_duration);
  ASSERT_EQ(loaded.outputs.size(), policy_.outputs.size());
  for (size_t o = 0; o < loaded.outputs.size(); ++o) {
    EXPECT_EQ(loaded.outputs[o].joint, policy_.outputs[o].joint);
    EXPECT_EQ(loaded.outputs[o].coefficient, policy_.outputs[o].coefficient);
    EXPECT_EQ(loaded.outputs[o].lo, policy_.outputs[o].lo);
    EXPECT_EQ(loaded.outputs[o].hi, policy_.outputs[o].hi);
  }
  for (size_t l = 0; l < loaded.layers.size(); ++l) {
    EXPECT_EQ(loaded.layers[l].inputs, policy_.layers[l].inputs);
    EXPECT_EQ(loaded.layers[l].outputs, policy_.layers[l].outputs);
    EXPECT_EQ(loaded.layers[l].relu, policy_.layers[l].relu);
  }
}

TEST_F(PolicyFileTest, LoadsTheShippedCassiePolicy) {
  policy::Policy p;
  std::string error;
  ASSERT_TRUE(LoadPolicyForRobot(std::string(CASCADE_TEST_POLICIES_DIR) + "/cassie_step_in_place.json", cassie_, &p,
                                 &error))
      << error;
  EXPECT_EQ(p.ParameterCount(), 4184u);
}

TEST_F(PolicyFileTest, RejectsAPolicyForAnotherRobot) {
  ExpectRejected(Save(MakePolicy(test::LoadAsset("digit").description), "digit.json"), "digit policy");
  ExpectRejected(Save(MakePolicy(test::LoadAsset("rabbit").description), "rabbit.json"), "rabbit policy");
  // Renamed to "cassie", a Digit policy still plans the wrong joints.
  nlohmann::json j = nlohmann::json::parse(test::ReadText(Save(MakePolicy(test::LoadAsset("digit").description),
                                                               "digit2.json")));
  j["robot"] = "cassie";
  ExpectRejected(Write("digit_renamed.json", j.dump()), "renamed digit policy");
  {
    // Its outputs are per role: a Cassie policy under another robot name runs on Cassie,
    // with a warning; a Digit policy named for Cassie is refused, naming both robots.
    nlohmann::json renamed = nlohmann::json::parse(test::ReadText(Save(MakePolicy(cassie_), "cassie2.json")));
    renamed["robot"] = "agility_cassie";
    const std::string path = Write("agility_cassie.json", renamed.dump());
    policy::Policy loaded;
    std::string error, warning;
    EXPECT_TRUE(LoadPolicyForRobot(path, cassie_, &loaded, &error, &warning)) << error;
    EXPECT_EQ(warning, path + ": policy recorded for robot 'agility_cassie' runs on 'cassie' (the same features and "
                              "planned joint roles)");
    EXPECT_FALSE(LoadPolicyForRobot(dir_ / "digit.json", cassie_, &loaded, &error));
    EXPECT_NE(error.find("policy is for robot 'digit', not 'cassie': policy plans 28 coefficients"), std::string::npos)
        << error;
  }
}

TEST_F(PolicyFileTest, RejectsATruncatedFile) {
  const std::string text = test::ReadText(Save(policy_, "whole.json"));
  ExpectRejected(Write("half.json", text.substr(0, text.size() / 2)), "first half");
  ExpectRejected(Write("empty.json", ""), "empty file");
}

TEST_F(PolicyFileTest, RejectsWrongLayerSizes) {
  {
    nlohmann::json j = SavedJson();  // Weights one short of outputs x inputs.
    j["layers"][1]["weights"].erase(j["layers"][1]["weights"].size() - 1);
    ExpectRejected(Write("short_weights.json", j.dump()), "short weights");
  }
  {
    nlohmann::json j = SavedJson();  // A hidden layer declared one unit narrower.
    j["layers"][2]["outputs"] = 31;
    ExpectRejected(Write("narrow.json", j.dump()), "declared size");
  }
  {
    nlohmann::json j = SavedJson();  // An output layer of 20 units listing 20 outputs.
    auto& last = j["layers"][j["layers"].size() - 1];
    last["outputs"] = 20;
    last["weights"] = std::vector<double>(20 * 32, 0.0);
    last["biases"] = std::vector<double>(20, 0.0);
    j["outputs"].erase(j["outputs"].size() - 1);
    j["outputs"].erase(j["outputs"].size() - 1);
    j["outputs"].erase(j["outputs"].size() - 1);
    j["outputs"].erase(j["outputs"].size() - 1);
    ExpectRejected(Write("small_output.json", j.dump()), "output layer size");
  }
  {
    nlohmann::json j = SavedJson();  // First layer takes 5 inputs: features no longer fit.
    j["layers"][0]["inputs"] = 5;
    j["layers"][0]["weights"] = std::vector<double>(5 * 32, 0.0);
    ExpectRejected(Write("inputs.json", j.dump()), "input size");
  }
}

TEST_F(PolicyFileTest, RejectsAnUnknownFormat) {
  {
    nlohmann::json j = SavedJson();
    j["format"] = "onnx";
    ExpectRejected(Write("format.json", j.dump()), "format");
  }
  {
    nlohmann::json j = SavedJson();
    j.erase("format");
    ExpectRejected(Write("no_format.json", j.dump()), "no format");
  }
  {
    nlohmann::json j = SavedJson();
    j["version"] = 2;
    ExpectRejected(Write("version.json", j.dump()), "version");
  }
  ExpectRejected(Write("array.json", "[1, 2, 3]"), "not an object");
  ExpectRejected(dir_ / "missing.json", "missing file");
}

TEST_F(PolicyFileTest, AcceptsTheUnmodifiedFile) {
  // The rejection tests edit this file; unedited it loads (so they fail for their edit).
  policy::Policy p;
  std::string error;
  EXPECT_TRUE(LoadPolicyForRobot(Write("plain.json", SavedJson().dump()), cassie_, &p, &error)) << error;
}

}  // namespace
}  // namespace cascade::control
