// Making an X display available for offscreen rendering on headless hosts.
//
// VideoRecorder needs an X server for its (hidden) GLFW window. On a machine
// without one, EnsureDisplay() restarts the program under `xvfb-run`, which
// starts a virtual framebuffer X server for the lifetime of the program.
// The CLI calls it only when a video is requested, so runs without a video
// never depend on X or Xvfb.

#ifndef CASCADE_RENDER_DISPLAY_H_
#define CASCADE_RENDER_DISPLAY_H_

namespace cascade::render {

/// Environment marker set before re-executing under xvfb-run; its presence
/// stops a second re-exec if xvfb-run somehow fails to provide DISPLAY.
inline constexpr char kUnderXvfbEnv[] = "CASCADE_UNDER_XVFB";

/// Ensures an X display is available, re-executing the process if needed.
///
/// - DISPLAY set and non-empty: returns true immediately.
/// - DISPLAY unset or empty and CASCADE_UNDER_XVFB unset: sets
///   CASCADE_UNDER_XVFB=1 and replaces the process (execvp) with
///   `xvfb-run -a -s "-screen 0 1280x1024x24" <this program> argv[1..]`,
///   where the program path is resolved from /proc/self/exe. Does not return
///   on success; the restarted program sees DISPLAY set and continues, and
///   xvfb-run passes its exit status back.
/// - Otherwise prints a one-line error to stderr and returns false: either
///   xvfb-run could not be executed (not installed), or CASCADE_UNDER_XVFB
///   is already set yet DISPLAY is still missing.
///
/// Call it early in main(), before starting threads or doing work that
/// would be repeated by the restart; stdout/stderr are flushed before exec.
bool EnsureDisplay(int argc, char** argv);

}  // namespace cascade::render

#endif  // CASCADE_RENDER_DISPLAY_H_
