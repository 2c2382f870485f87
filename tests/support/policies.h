// The shipped Cassie robot and its hand-made stepping-in-place policy, loaded once per test
// program: the fixture the evaluation, suite and report tests walk with.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "cascade/control/motion_policy.h"
#include "support/robots.h"

namespace cascade::test {

inline const std::string& PoliciesDir() {
  static const std::string dir = CASCADE_TEST_POLICIES_DIR;
  return dir;
}

inline const robot::RobotAsset& Cassie() {
  static const robot::RobotAsset asset = LoadAsset("cassie");
  return asset;
}

inline const std::string& StepInPlacePath() {
  static const std::string path = PoliciesDir() + "/cassie_step_in_place.json";
  return path;
}

/// policies/cassie_step_in_place.json for Cassie; fails the test when it does not load.
inline const policy::Policy& StepInPlace() {
  static const policy::Policy policy = [] {
    policy::Policy p;
    std::string error;
    EXPECT_TRUE(control::LoadPolicyForRobot(StepInPlacePath(), Cassie().description, &p, &error)) << error;
    return p;
  }();
  return policy;
}

}  // namespace cascade::test
