#include "cascade/render/display.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace cascade::render {
namespace {

bool IsSet(const char* name) {
  const char* value = std::getenv(name);
  return value != nullptr && value[0] != '\0';
}

// Resolves the running executable. /proc/self/exe cannot be passed on
// as-is: xvfb-run is a shell script, so in its child the link would name
// the shell, not this program.
std::string SelfExecutable(const char* fallback) {
  std::vector<char> buffer(4096);
  const ssize_t length =
      readlink("/proc/self/exe", buffer.data(), buffer.size() - 1);
  if (length > 0) {
    return std::string(buffer.data(), static_cast<size_t>(length));
  }
  return fallback != nullptr ? fallback : "";
}

}  // namespace

bool EnsureDisplay(int argc, char** argv) {
  if (IsSet("DISPLAY")) return true;
  if (IsSet(kUnderXvfbEnv)) {
    std::fprintf(stderr,
                 "error: %s is set but DISPLAY is not: xvfb-run did not "
                 "provide a display\n",
                 kUnderXvfbEnv);
    return false;
  }

  const char* argv0 = (argc > 0 && argv != nullptr) ? argv[0] : nullptr;
  std::vector<std::string> args = {
      "xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", SelfExecutable(argv0)};
  for (int i = 1; i < argc; ++i) args.emplace_back(argv[i]);
  std::vector<char*> exec_args;
  exec_args.reserve(args.size() + 1);
  for (std::string& arg : args) exec_args.push_back(arg.data());
  exec_args.push_back(nullptr);

  setenv(kUnderXvfbEnv, "1", 1);
  // Buffered output would otherwise be lost when exec replaces the process.
  std::fflush(nullptr);
  execvp("xvfb-run", exec_args.data());

  // Only reached if exec failed; undo the marker so nothing else is misled.
  const int err = errno;
  unsetenv(kUnderXvfbEnv);
  std::fprintf(stderr,
               "error: no DISPLAY and cannot run xvfb-run (%s): install xvfb "
               "or set DISPLAY\n",
               std::strerror(err));
  return false;
}

}  // namespace cascade::render
