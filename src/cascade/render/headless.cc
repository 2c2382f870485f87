// The render library of a build without GLFW/OpenGL (CASCADE_WITH_RENDER=OFF): the same
// interface, and every attempt to record says, in one line, that this build cannot.
#include "cascade/render/display.h"
#include "cascade/render/video_recorder.h"

namespace cascade::render {

namespace {
constexpr const char* kNoVideo =
    "this cascade was built without video (CASCADE_WITH_RENDER=OFF: no GLFW/OpenGL); rebuild with "
    "-DCASCADE_WITH_RENDER=ON to record";
}  // namespace

std::unique_ptr<VideoRecorder> VideoRecorder::Open(const mjModel* /*model*/, const VideoOptions& options,
                                                   std::string* error) {
  if (error) *error = options.path + ": " + kNoVideo;
  return nullptr;
}

VideoRecorder::~VideoRecorder() = default;
bool VideoRecorder::FrameDue(double /*sim_time*/) { return false; }
void VideoRecorder::AddFrame(const mjData* /*data*/, const std::vector<std::string>& /*overlay_lines*/) {}
bool VideoRecorder::Finish(std::string* error) {
  if (error) *error = kNoVideo;
  return false;
}

// No display is needed when nothing can be drawn.
bool EnsureDisplay(int /*argc*/, char** /*argv*/) { return true; }

}  // namespace cascade::render
