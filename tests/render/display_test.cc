// Tests for cascade::render::EnsureDisplay. The re-exec cases run in gtest
// death-test children, so the environment changes and exec never touch the
// test runner itself.

#include "cascade/render/display.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace cascade::render {
namespace {

std::string EnvOrEmpty(const char* name) {
  const char* value = std::getenv(name);
  return value != nullptr ? value : "";
}

// Target of the re-exec test: the restarted binary runs only this test and
// reports the environment it was given on stderr. It asserts nothing, so it
// also passes in an ordinary run.
TEST(DisplayProbe, PrintsEnvironment) {
  std::fprintf(stderr, "probe DISPLAY=[%s] marker=[%s]\n",
               EnvOrEmpty("DISPLAY").c_str(),
               EnvOrEmpty(kUnderXvfbEnv).c_str());
}

TEST(EnsureDisplayTest, ReturnsTrueWhenDisplayIsSet) {
  const std::string saved = EnvOrEmpty("DISPLAY");
  const bool had_display = std::getenv("DISPLAY") != nullptr;
  setenv("DISPLAY", ":123", 1);
  char arg0[] = "display_test";
  char* argv[] = {arg0, nullptr};
  EXPECT_TRUE(EnsureDisplay(1, argv));
  if (had_display) {
    setenv("DISPLAY", saved.c_str(), 1);
  } else {
    unsetenv("DISPLAY");
  }
}

// Death-test bodies live in functions: braced initialisers contain commas,
// which the EXPECT_EXIT macro would split into extra arguments.

// Clears DISPLAY and re-execs this binary so that it runs only the probe.
void ReexecProbeWithoutDisplay() {
  unsetenv("DISPLAY");
  unsetenv(kUnderXvfbEnv);
  char arg0[] = "ignored_argv0";
  char filter[] = "--gtest_filter=DisplayProbe.PrintsEnvironment";
  char* argv[] = {arg0, filter, nullptr};
  EnsureDisplay(2, argv);
  std::exit(3);  // Only reached if the re-exec failed.
}

// Exits 3 if EnsureDisplay() fails cleanly with xvfb-run off PATH.
void RunWithoutXvfbOnPath() {
  unsetenv("DISPLAY");
  unsetenv(kUnderXvfbEnv);
  setenv("PATH", "/nonexistent_dir", 1);
  char arg0[] = "display_test";
  char* argv[] = {arg0, nullptr};
  const bool ok = EnsureDisplay(1, argv);
  const bool marker_cleared = std::getenv(kUnderXvfbEnv) == nullptr;
  std::exit(!ok && marker_cleared ? 3 : 4);
}

// Exits 3 if EnsureDisplay() refuses to re-exec a second time.
void RunWithMarkerButNoDisplay() {
  unsetenv("DISPLAY");
  setenv(kUnderXvfbEnv, "1", 1);
  char arg0[] = "display_test";
  char* argv[] = {arg0, nullptr};
  std::exit(EnsureDisplay(1, argv) ? 4 : 3);
}

TEST(EnsureDisplayTest, ReexecsUnderXvfbWithMarker) {
  EXPECT_EXIT(ReexecProbeWithoutDisplay(), ::testing::ExitedWithCode(0),
              "probe DISPLAY=\\[:[0-9]+\\] marker=\\[1\\]");
}

TEST(EnsureDisplayTest, FailsWithMessageWhenXvfbRunIsMissing) {
  EXPECT_EXIT(RunWithoutXvfbOnPath(), ::testing::ExitedWithCode(3),
              "cannot run xvfb-run");
}

TEST(EnsureDisplayTest, DoesNotLoopWhenMarkerIsSet) {
  EXPECT_EXIT(RunWithMarkerButNoDisplay(), ::testing::ExitedWithCode(3),
              "did not provide a display");
}

}  // namespace
}  // namespace cascade::render
