#include "cascade/render/video_recorder.h"

#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

// GLFW pulls in <GL/gl.h>, which provides glPixelStorei below.
#include <GLFW/glfw3.h>

namespace cascade::render {
namespace {

// Stores a one-line message for the caller and returns nullptr, so failure
// paths in Open() stay one statement each.
std::unique_ptr<VideoRecorder> Fail(std::string* error, std::string message) {
  if (error != nullptr) *error = std::move(message);
  return nullptr;
}

std::string ErrnoText(int err) { return std::strerror(err); }

// Returns the absolute path of `name` on $PATH, or "" if it is not there.
// popen() would start a shell even for a missing program and only report
// exit status 127 at pclose(), far too late for a useful error.
std::string FindOnPath(const std::string& name) {
  const char* env_path = std::getenv("PATH");
  const std::string search =
      (env_path != nullptr && env_path[0] != '\0') ? env_path : "/usr/bin:/bin";
  size_t begin = 0;
  while (begin <= search.size()) {
    size_t end = search.find(':', begin);
    if (end == std::string::npos) end = search.size();
    std::string dir = search.substr(begin, end - begin);
    if (dir.empty()) dir = ".";
    const std::string candidate = dir + "/" + name;
    struct stat info;
    if (stat(candidate.c_str(), &info) == 0 && S_ISREG(info.st_mode) &&
        access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
    begin = end + 1;
  }
  return "";
}

// Quotes `text` for /bin/sh so paths with spaces or quotes survive popen().
std::string ShellQuote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  quoted += "'";
  return quoted;
}

// Formats a number without trailing zeros ("30", "29.97") for the command.
std::string FormatNumber(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

// Describes a wait() status from pclose() in words.
std::string DescribeStatus(int status) {
  if (WIFEXITED(status)) {
    return "exit status " + std::to_string(WEXITSTATUS(status));
  }
  if (WIFSIGNALED(status)) {
    return "killed by signal " + std::to_string(WTERMSIG(status));
  }
  return "wait status " + std::to_string(status);
}

// Initialises GLFW once per process. Retries after a failure, since the
// caller may fix DISPLAY and try again; glfwInit() is a no-op once it has
// succeeded, so coexisting with a viewer that also calls it is harmless.
bool InitGlfwOnce(std::string* detail) {
  static std::mutex mutex;
  static bool initialized = false;
  std::lock_guard<std::mutex> lock(mutex);
  if (!initialized) {
    initialized = glfwInit() == GLFW_TRUE;
    if (!initialized) {
      const char* description = nullptr;
      glfwGetError(&description);
      *detail = description != nullptr ? description : "unknown GLFW error";
    }
  }
  return initialized;
}

// Writes `size` bytes to `file` with SIGPIPE blocked for this thread. If
// ffmpeg dies, the write then fails with EPIPE instead of the default
// SIGPIPE action killing the whole simulation. A SIGPIPE raised by this
// write is consumed before unblocking; one that was already pending is
// left alone.
bool WriteWithoutSigpipe(std::FILE* file, const unsigned char* bytes,
                         size_t size) {
  sigset_t pipe_set;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  sigset_t old_set;
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old_set);
  sigset_t pending;
  sigpending(&pending);
  const bool was_pending = sigismember(&pending, SIGPIPE) == 1;

  const bool ok = std::fwrite(bytes, 1, size, file) == size;

  if (!ok && !was_pending) {
    sigpending(&pending);
    if (sigismember(&pending, SIGPIPE) == 1) {
      const timespec no_wait = {0, 0};
      sigtimedwait(&pipe_set, nullptr, &no_wait);
    }
  }
  pthread_sigmask(SIG_SETMASK, &old_set, nullptr);
  return ok;
}

// Joins overlay lines for mjr_overlay(), which copies the text into a fixed
// mjMAXOVERLAY buffer and has glyphs for printable ASCII only.
std::string OverlayText(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) {
    if (!text.empty()) text += '\n';
    for (char c : line) {
      const bool printable = c >= ' ' && c <= '~';
      text += printable ? c : '?';
    }
  }
  // Leave room for the terminator mjr_overlay() appends after the last char.
  const size_t limit = mjMAXOVERLAY - 2;
  if (text.size() > limit) text.resize(limit);
  return text;
}

// Picks a font scale that stays legible as the frame grows.
int FontScaleFor(int height) {
  if (height >= 1080) return mjFONTSCALE_200;
  if (height >= 720) return mjFONTSCALE_150;
  return mjFONTSCALE_100;
}

}  // namespace

VideoRecorder::VideoRecorder(const mjModel* model, const VideoOptions& options)
    : model_(model), options_(options), temp_path_(options.path + ".part") {
  mjv_defaultScene(&scene_);
  mjv_defaultCamera(&camera_);
  mjv_defaultOption(&vis_options_);
  mjr_defaultContext(&render_context_);
}

std::unique_ptr<VideoRecorder> VideoRecorder::Open(const mjModel* model,
                                                   const VideoOptions& options,
                                                   std::string* error) {
  // Cheap checks first, so configuration mistakes are reported even on a
  // machine without a display.
  if (model == nullptr) return Fail(error, "video: model is null");
  if (options.path.empty()) return Fail(error, "video: output path is empty");
  if (options.width <= 0 || options.height <= 0 || options.width % 2 != 0 ||
      options.height % 2 != 0) {
    return Fail(error, "video size " + std::to_string(options.width) + "x" +
                           std::to_string(options.height) +
                           " must be positive and even (H.264 yuv420p)");
  }
  if (!std::isfinite(options.fps) || options.fps <= 0) {
    return Fail(error,
                "video fps must be positive, got " + FormatNumber(options.fps));
  }
  const int off_width = model->vis.global.offwidth;
  const int off_height = model->vis.global.offheight;
  if (options.width > off_width || options.height > off_height) {
    return Fail(error, "video size " + std::to_string(options.width) + "x" +
                           std::to_string(options.height) +
                           " exceeds the model's offscreen buffer " +
                           std::to_string(off_width) + "x" +
                           std::to_string(off_height) +
                           ": add <visual><global offwidth=\"" +
                           std::to_string(options.width) + "\" offheight=\"" +
                           std::to_string(options.height) +
                           "\"/></visual> to the model");
  }
  int track_id = -1;
  if (!options.track_body.empty()) {
    track_id = mj_name2id(model, mjOBJ_BODY, options.track_body.c_str());
    if (track_id < 0) {
      return Fail(error, "video: model has no body named '" +
                             options.track_body + "' to track");
    }
  }

  // From here on the destructor undoes whatever has been set up.
  std::unique_ptr<VideoRecorder> recorder(new VideoRecorder(model, options));

  struct stat info;
  if (stat(options.path.c_str(), &info) == 0 && S_ISDIR(info.st_mode)) {
    return Fail(error, "cannot write " + options.path + ": is a directory");
  }
  // Creating the temporary file up front turns a bad directory or missing
  // permission into an immediate, clear error instead of an ffmpeg failure.
  std::FILE* probe = std::fopen(recorder->temp_path_.c_str(), "wb");
  if (probe == nullptr) {
    return Fail(error,
                "cannot write " + options.path + ": " + ErrnoText(errno));
  }
  std::fclose(probe);
  recorder->temp_created_ = true;

  const std::string ffmpeg = FindOnPath("ffmpeg");
  if (ffmpeg.empty()) {
    return Fail(error, "ffmpeg not found on PATH (install ffmpeg to record)");
  }

  std::string glfw_detail;
  if (!InitGlfwOnce(&glfw_detail)) {
    return Fail(error,
                "cannot open display: run under xvfb-run or set DISPLAY (" +
                    glfw_detail + ")");
  }
  // The window only provides a GL context; all drawing is offscreen.
  glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
  glfwWindowHint(GLFW_DOUBLEBUFFER, GLFW_FALSE);
  recorder->window_ =
      glfwCreateWindow(64, 64, "cascade video", nullptr, nullptr);
  // Hints are global state; reset them so a viewer opened later is visible.
  glfwDefaultWindowHints();
  if (recorder->window_ == nullptr) {
    const char* description = nullptr;
    glfwGetError(&description);
    return Fail(error, std::string("cannot create an OpenGL context: ") +
                           (description != nullptr ? description : "unknown"));
  }

  recorder->MakeCurrent();
  mjv_makeScene(model, &recorder->scene_, std::max(2000, 4 * model->ngeom));
  recorder->scene_made_ = true;
  mjr_makeContext(model, &recorder->render_context_,
                  FontScaleFor(options.height));
  recorder->context_made_ = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &recorder->render_context_);
  const mjrContext& context = recorder->render_context_;
  const bool offscreen_ok = context.currentBuffer == mjFB_OFFSCREEN &&
                            context.offWidth >= options.width &&
                            context.offHeight >= options.height;
  recorder->RestoreCurrent();
  if (!offscreen_ok) {
    // The driver may clamp the buffer below what the model asked for.
    return Fail(error, "OpenGL offscreen buffer unavailable or smaller (" +
                           std::to_string(context.offWidth) + "x" +
                           std::to_string(context.offHeight) +
                           ") than the video size");
  }

  mjvCamera& camera = recorder->camera_;
  if (track_id >= 0) {
    camera.type = mjCAMERA_TRACKING;
    camera.trackbodyid = track_id;
  } else {
    camera.type = mjCAMERA_FREE;
    for (int i = 0; i < 3; ++i) camera.lookat[i] = model->stat.center[i];
  }
  camera.distance = options.distance;
  camera.azimuth = options.azimuth;
  camera.elevation = options.elevation;

  recorder->rgb_.resize(static_cast<size_t>(options.width) *
                        static_cast<size_t>(options.height) * 3);

  // OpenGL rows are bottom-up, hence vflip. stdout goes to /dev/null so the
  // encoder can never interleave output with the program's own stdout. One
  // encoder thread: x264's output depends on its thread count, which it takes
  // from the CPUs the process may use (one under mpirun's core binding), so the
  // same frames would give other bytes elsewhere.
  const std::string command =
      ShellQuote(ffmpeg) +
      " -y -loglevel error -f rawvideo -pix_fmt rgb24 -s " +
      std::to_string(options.width) + "x" + std::to_string(options.height) +
      " -r " + FormatNumber(options.fps) +
      " -i - -vf vflip -c:v libx264 -threads 1 -pix_fmt yuv420p -preset veryfast"
      " -f mp4 " +
      ShellQuote(recorder->temp_path_) + " >/dev/null";
  // "e": close-on-exec, so other children never hold the pipe open and
  // delay ffmpeg's end of input.
  recorder->ffmpeg_ = popen(command.c_str(), "we");
  if (recorder->ffmpeg_ == nullptr) {
    return Fail(error, "cannot start ffmpeg: " + ErrnoText(errno));
  }
  // Unbuffered: each frame is one large write, and nothing is left to flush
  // (and possibly hit a dead pipe) inside pclose().
  std::setvbuf(recorder->ffmpeg_, nullptr, _IONBF, 0);
  return recorder;
}

VideoRecorder::~VideoRecorder() {
  // Closing stdin makes ffmpeg finish and exit; pclose() waits for it.
  if (ffmpeg_ != nullptr) pclose(ffmpeg_);
  if (temp_created_ && !committed_) std::remove(temp_path_.c_str());
  if (window_ != nullptr) {
    MakeCurrent();
    if (context_made_) mjr_freeContext(&render_context_);
    RestoreCurrent();
    glfwDestroyWindow(window_);
  }
  if (scene_made_) mjv_freeScene(&scene_);
}

void VideoRecorder::MakeCurrent() {
  previous_context_ = glfwGetCurrentContext();
  if (previous_context_ != window_) glfwMakeContextCurrent(window_);
}

void VideoRecorder::RestoreCurrent() {
  if (previous_context_ != window_) glfwMakeContextCurrent(previous_context_);
}

bool VideoRecorder::FrameDue(double sim_time) {
  // Slot times come from an integer index, so rounding never accumulates;
  // the slack absorbs a step that lands a hair before a slot.
  constexpr double kSlack = 1e-9;
  const double next_time =
      static_cast<double>(next_frame_index_) / options_.fps;
  if (sim_time + kSlack < next_time) return false;
  next_frame_index_ =
      static_cast<long>(std::floor((sim_time + kSlack) * options_.fps)) + 1;
  return true;
}

void VideoRecorder::AddFrame(const mjData* data,
                             const std::vector<std::string>& overlay_lines) {
  if (data == nullptr || ffmpeg_ == nullptr || !write_error_.empty()) return;

  MakeCurrent();
  // mjv_updateScene takes mjData* for historical reasons; it only reads the
  // state (its scratch use of the mjData stack is undone before it returns).
  mjv_updateScene(model_, const_cast<mjData*>(data), &vis_options_, nullptr,
                  &camera_, mjCAT_ALL, &scene_);
  const mjrRect viewport = {0, 0, options_.width, options_.height};
  mjr_setBuffer(mjFB_OFFSCREEN, &render_context_);
  mjr_render(viewport, &scene_, &render_context_);
  if (!overlay_lines.empty()) {
    const std::string text = OverlayText(overlay_lines);
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, text.c_str(), nullptr,
                &render_context_);
  }
  // Tightly packed rows: the default 4-byte alignment would pad rows whose
  // width * 3 is not a multiple of 4 and overrun the buffer.
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  mjr_readPixels(rgb_.data(), nullptr, viewport, &render_context_);
  RestoreCurrent();

  if (!WriteWithoutSigpipe(ffmpeg_, rgb_.data(), rgb_.size())) {
    write_error_ = "ffmpeg stopped accepting frames for " + options_.path +
                   " after " + std::to_string(frame_count_) + " frames (" +
                   ErrnoText(errno) + ")";
    return;
  }
  ++frame_count_;
}

bool VideoRecorder::Finish(std::string* error) {
  std::string problem;
  if (finished_) {
    problem = "Finish() was already called for " + options_.path;
  } else {
    finished_ = true;
    const int status = pclose(ffmpeg_);
    const int wait_errno = errno;
    ffmpeg_ = nullptr;
    if (!write_error_.empty()) {
      problem = write_error_;
    } else if (frame_count_ == 0) {
      problem = "no frames were recorded for " + options_.path;
    } else if (status == -1) {
      problem = "cannot wait for ffmpeg: " + ErrnoText(wait_errno);
    } else if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      problem = "ffmpeg failed writing " + options_.path + " (" +
                DescribeStatus(status) + ")";
    } else if (std::rename(temp_path_.c_str(), options_.path.c_str()) != 0) {
      problem = "cannot move " + temp_path_ + " to " + options_.path + ": " +
                ErrnoText(errno);
    } else {
      committed_ = true;
      return true;
    }
    // A failed video is never left behind, not even as the temporary file.
    std::remove(temp_path_.c_str());
    temp_created_ = false;
  }
  if (error != nullptr) *error = problem;
  return false;
}

}  // namespace cascade::render
