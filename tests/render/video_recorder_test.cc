// Tests for cascade::render::VideoRecorder. CTest runs this binary under
// `xvfb-run`, so a display is always available; set CASCADE_KEEP_TEST_OUTPUT
// to keep the recorded video for inspection.

#include "cascade/render/video_recorder.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

namespace cascade::render {
namespace {

namespace fs = std::filesystem;

// A box dropped onto a finite light floor: the floor fills the lower part of
// a side view and the empty (black) background the upper part, which makes
// a flipped image detectable.
constexpr char kFallingBoxXml[] = R"(
<mujoco model="falling_box">
  <visual><global offwidth="640" offheight="480"/></visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="256" height="256"
             rgb1="0.85 0.85 0.85" rgb2="0.6 0.6 0.6"/>
    <material name="grid" texture="grid" texrepeat="6 6"/>
  </asset>
  <worldbody>
    <light pos="0 0 4" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="4 4 0.1" material="grid"/>
    <body name="box" pos="0 0 1">
      <freejoint/>
      <geom type="box" size="0.15 0.15 0.15" rgba="0.9 0.3 0.1 1"/>
    </body>
  </worldbody>
</mujoco>
)";

// Runs a shell command and returns its stdout.
std::string RunCommand(const std::string& command) {
  std::string output;
  std::FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return output;
  char buffer[4096];
  size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0) {
    output.append(buffer, n);
  }
  pclose(pipe);
  return output;
}

class VideoRecorderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern =
        (fs::temp_directory_path() / "video_recorder_test.XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;

    // mj_loadXML wants a file; a temp file keeps the model inline here.
    const fs::path xml_path = dir_ / "falling_box.xml";
    std::ofstream(xml_path) << kFallingBoxXml;
    char load_error[1000] = "";
    model_ =
        mj_loadXML(xml_path.c_str(), nullptr, load_error, sizeof(load_error));
    ASSERT_NE(model_, nullptr) << load_error;
    data_ = mj_makeData(model_);
    ASSERT_NE(data_, nullptr);
  }

  void TearDown() override {
    if (data_ != nullptr) mj_deleteData(data_);
    if (model_ != nullptr) mj_deleteModel(model_);
    if (std::getenv("CASCADE_KEEP_TEST_OUTPUT") != nullptr) {
      std::printf("kept test output in %s\n", dir_.c_str());
      return;
    }
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  VideoOptions SmallOptions(const std::string& name) const {
    VideoOptions options;
    options.path = (dir_ / name).string();
    options.width = 320;
    options.height = 240;
    options.fps = 30;
    options.track_body = "box";
    return options;
  }

  // Names of the files in the temp dir containing ".part".
  std::vector<std::string> PartFiles() const {
    std::vector<std::string> names;
    for (const fs::directory_entry& entry : fs::directory_iterator(dir_)) {
      const std::string name = entry.path().filename().string();
      if (name.find(".part") != std::string::npos) names.push_back(name);
    }
    return names;
  }

  fs::path dir_;
  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
};

TEST_F(VideoRecorderTest, RecordsOneSecondAtThirtyFps) {
  const VideoOptions options = SmallOptions("v.mp4");
  std::string error;
  std::unique_ptr<VideoRecorder> recorder =
      VideoRecorder::Open(model_, options, &error);
  ASSERT_NE(recorder, nullptr) << error;

  while (data_->time < 1.0 - 1e-9) {
    if (recorder->FrameDue(data_->time)) {
      char line[64];
      std::snprintf(line, sizeof(line), "t = %.2f s  z %.2f", data_->time,
                    data_->qpos[2]);
      recorder->AddFrame(data_, {line, "falling box"});
    }
    mj_step(model_, data_);
  }
  EXPECT_EQ(recorder->frame_count(), 30);
  ASSERT_TRUE(recorder->Finish(&error)) << error;

  ASSERT_TRUE(fs::exists(options.path));
  EXPECT_GT(fs::file_size(options.path), 0u);
  EXPECT_TRUE(PartFiles().empty());

  const std::string frames = RunCommand(
      "ffprobe -v error -count_frames -select_streams v:0 "
      "-show_entries stream=nb_read_frames -of csv=p=0 '" +
      options.path + "'");
  ASSERT_FALSE(frames.empty()) << "ffprobe printed nothing";
  EXPECT_NEAR(std::stoi(frames), 30, 1);

  // Decode the middle frame and check it is upright and not black: the lit
  // floor is at the bottom of a side view, empty background at the top.
  const std::string rgb =
      RunCommand("ffmpeg -v error -ss 0.5 -i '" + options.path +
                 "' -frames:v 1 -f rawvideo -pix_fmt rgb24 -");
  ASSERT_EQ(rgb.size(), static_cast<size_t>(320 * 240 * 3));
  auto mean_of_rows = [&rgb](int first_row, int last_row) {
    double sum = 0;
    size_t count = 0;
    for (int row = first_row; row < last_row; ++row) {
      for (int i = 0; i < 320 * 3; ++i) {
        sum += static_cast<unsigned char>(rgb[(row * 320 * 3) + i]);
        ++count;
      }
    }
    return sum / static_cast<double>(count);
  };
  const double top = mean_of_rows(0, 40);
  const double bottom = mean_of_rows(200, 240);
  EXPECT_GT(bottom, 60.0) << "floor should be visible and lit";
  EXPECT_GT(bottom, top + 30.0) << "image looks upside down";
}

TEST_F(VideoRecorderTest, UnwritablePathFailsNamingThePath) {
  VideoOptions options = SmallOptions("unused.mp4");
  options.path = "/nonexistent_dir/x.mp4";
  std::string error;
  EXPECT_EQ(VideoRecorder::Open(model_, options, &error), nullptr);
  EXPECT_NE(error.find("/nonexistent_dir/x.mp4"), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << "error must be one line";
}

TEST_F(VideoRecorderTest, SizeLargerThanOffscreenBufferFails) {
  VideoOptions options = SmallOptions("big.mp4");
  options.width = 1280;
  options.height = 720;
  std::string error;
  EXPECT_EQ(VideoRecorder::Open(model_, options, &error), nullptr);
  EXPECT_NE(error.find("offwidth"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(options.path));
  EXPECT_TRUE(PartFiles().empty());
}

TEST_F(VideoRecorderTest, UnknownTrackBodyFails) {
  VideoOptions options = SmallOptions("body.mp4");
  options.track_body = "no_such_body";
  std::string error;
  EXPECT_EQ(VideoRecorder::Open(model_, options, &error), nullptr);
  EXPECT_NE(error.find("no_such_body"), std::string::npos) << error;
}

TEST_F(VideoRecorderTest, OddSizeFails) {
  VideoOptions options = SmallOptions("odd.mp4");
  options.width = 321;
  std::string error;
  EXPECT_EQ(VideoRecorder::Open(model_, options, &error), nullptr);
  EXPECT_NE(error.find("even"), std::string::npos) << error;
}

TEST_F(VideoRecorderTest, FrameDueFollowsFrameSlots) {
  std::string error;
  std::unique_ptr<VideoRecorder> recorder =
      VideoRecorder::Open(model_, SmallOptions("due.mp4"), &error);
  ASSERT_NE(recorder, nullptr) << error;
  EXPECT_TRUE(recorder->FrameDue(0.0));
  EXPECT_FALSE(recorder->FrameDue(0.0));
  EXPECT_FALSE(recorder->FrameDue(0.02));
  EXPECT_TRUE(recorder->FrameDue(0.034));  // slot 1 at 0.0333
  EXPECT_FALSE(recorder->FrameDue(0.05));
  // A long jump emits one frame and skips the missed slots.
  EXPECT_TRUE(recorder->FrameDue(0.5));
  EXPECT_FALSE(recorder->FrameDue(0.52));
  EXPECT_TRUE(recorder->FrameDue(0.534));  // slot 16 at 0.5333
}

TEST_F(VideoRecorderTest, DestroyWithoutFinishLeavesNoFiles) {
  const VideoOptions options = SmallOptions("abandoned.mp4");
  {
    std::string error;
    std::unique_ptr<VideoRecorder> recorder =
        VideoRecorder::Open(model_, options, &error);
    ASSERT_NE(recorder, nullptr) << error;
    mj_forward(model_, data_);
    recorder->AddFrame(data_);
    recorder->AddFrame(data_);
    EXPECT_FALSE(PartFiles().empty()) << "frames go to a temporary file";
  }
  EXPECT_FALSE(fs::exists(options.path));
  EXPECT_TRUE(PartFiles().empty());
}

TEST_F(VideoRecorderTest, FinishWithoutFramesFailsAndCleansUp) {
  const VideoOptions options = SmallOptions("empty.mp4");
  std::string error;
  std::unique_ptr<VideoRecorder> recorder =
      VideoRecorder::Open(model_, options, &error);
  ASSERT_NE(recorder, nullptr) << error;
  EXPECT_FALSE(recorder->Finish(&error));
  EXPECT_NE(error.find("no frames"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(options.path));
  EXPECT_TRUE(PartFiles().empty());
  EXPECT_FALSE(recorder->Finish(&error)) << "second Finish must fail";
}

}  // namespace
}  // namespace cascade::render
