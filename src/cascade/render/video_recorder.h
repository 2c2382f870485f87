// Offscreen MP4 recording of a MuJoCo simulation.
//
// Rendering needs an X display, but never a visible one: the recorder opens
// a hidden GLFW window only to obtain an OpenGL context and draws into
// MuJoCo's offscreen framebuffer. On a headless machine run the program under
// `xvfb-run` (see cascade/render/display.h). Frames are piped as raw RGB to
// an `ffmpeg` child process that encodes H.264.
//
// Model requirement: MuJoCo's offscreen buffer is sized by the model, not by
// the recorder, and defaults to 640x480. Models that are recorded at the
// default 960x540 (or up to 720p) must declare
//
//   <visual><global offwidth="1280" offheight="720"/></visual>
//
// Open() fails with an error naming these attributes if the requested video
// size does not fit in the model's offscreen buffer.

#ifndef CASCADE_RENDER_VIDEO_RECORDER_H_
#define CASCADE_RENDER_VIDEO_RECORDER_H_

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

// Forward declaration so users of this header do not pull in GLFW/OpenGL.
struct GLFWwindow;

namespace cascade::render {

/// Settings for one video. Only `path` is required.
struct VideoOptions {
  /// Final MP4 path. Frames go to `path + ".part"` until Finish() succeeds.
  std::string path;
  /// Frame width in pixels; must be even (yuv420p) and <= model offwidth.
  int width = 960;
  /// Frame height in pixels; must be even (yuv420p) and <= model offheight.
  int height = 540;
  /// Playback frame rate; also the sim-time spacing used by FrameDue().
  double fps = 30;
  /// Body the camera follows (tracking camera aimed at its subtree centre of
  /// mass). Empty: a fixed camera aimed at the model's centre.
  std::string track_body;
  /// Camera distance from the tracked point, in metres.
  double distance = 3.0;
  /// Camera azimuth in degrees; 90 looks along +y, i.e. a side view of a
  /// robot walking along +x.
  double azimuth = 90;
  /// Camera elevation in degrees; negative looks down on the scene.
  double elevation = -15;
};

/// Records an MP4 of a MuJoCo simulation without a visible window.
///
/// Typical use:
///
///   std::string error;
///   auto recorder = VideoRecorder::Open(model, options, &error);
///   if (!recorder) { /* report error */ }
///   while (running) {
///     mj_step(model, data);
///     if (recorder->FrameDue(data->time)) recorder->AddFrame(data, {text});
///   }
///   if (!recorder->Finish(&error)) { /* report error */ }
///
/// Crash safety: frames are encoded into a temporary file next to the final
/// path, which is renamed onto the final path only by a successful Finish().
/// An interrupted run therefore never leaves a truncated video at `path`.
///
/// Threading: GLFW requires Open() and destruction to happen on the main
/// thread; AddFrame() must be called on that same thread. The recorder makes
/// its own GL context current while drawing and restores the caller's
/// context afterwards, so it can coexist with an interactive viewer.
class VideoRecorder {
 public:
  /// Creates the GL context, the MuJoCo render context and the ffmpeg
  /// process. `model` must outlive the recorder. Returns nullptr and sets
  /// `*error` (one line, if `error` is non-null) when the options are
  /// invalid, the path cannot be written, ffmpeg is not on PATH, no display
  /// is available, or the model's offscreen buffer is too small.
  static std::unique_ptr<VideoRecorder> Open(const mjModel* model,
                                             const VideoOptions& options,
                                             std::string* error);

  /// Releases GL/GLFW resources. If Finish() did not succeed, stops ffmpeg
  /// and deletes the temporary file, leaving nothing at the final path.
  ~VideoRecorder();

  VideoRecorder(const VideoRecorder&) = delete;
  VideoRecorder& operator=(const VideoRecorder&) = delete;

  /// Returns true when `sim_time` has reached the next frame time and then
  /// advances that time to the first frame slot after `sim_time`. Frame
  /// slots are k / fps for k = 0, 1, 2, ... (the first call at t = 0 is
  /// due). If the caller advances by more than 1/fps between calls, the
  /// skipped slots are dropped rather than emitted later, so each frame's
  /// content matches the time it is shown at.
  bool FrameDue(double sim_time);

  /// Renders `data` from the tracking camera, draws `overlay_lines` in the
  /// top-left corner (ASCII only; MuJoCo's font has no other glyphs) and
  /// sends the frame to ffmpeg. `data` is not modified (see the .cc for the
  /// cast). After a write error, or after Finish(), this does nothing; the
  /// error is reported by Finish().
  void AddFrame(const mjData* data,
                const std::vector<std::string>& overlay_lines = {});

  /// Closes the ffmpeg pipe, waits for the encoder, checks its exit status
  /// and renames the temporary file onto the final path. Returns false and
  /// sets `*error` (one line, if non-null) on any failure, including when no
  /// frame was added; the temporary file is then deleted. Call once.
  bool Finish(std::string* error);

  /// Number of frames sent to ffmpeg so far.
  int frame_count() const { return frame_count_; }

  /// Options the recorder was opened with.
  const VideoOptions& options() const { return options_; }

 private:
  VideoRecorder(const mjModel* model, const VideoOptions& options);

  // Makes the window's context current, remembering the caller's context.
  void MakeCurrent();
  // Restores the context that was current before MakeCurrent().
  void RestoreCurrent();

  const mjModel* model_;
  VideoOptions options_;
  std::string temp_path_;
  bool temp_created_ = false;

  GLFWwindow* window_ = nullptr;
  GLFWwindow* previous_context_ = nullptr;
  bool scene_made_ = false;
  bool context_made_ = false;
  mjvScene scene_;
  mjvCamera camera_;
  mjvOption vis_options_;
  mjrContext render_context_;

  std::FILE* ffmpeg_ = nullptr;
  std::vector<unsigned char> rgb_;
  std::string write_error_;
  int frame_count_ = 0;
  long next_frame_index_ = 0;
  bool finished_ = false;
  bool committed_ = false;
};

}  // namespace cascade::render

#endif  // CASCADE_RENDER_VIDEO_RECORDER_H_
