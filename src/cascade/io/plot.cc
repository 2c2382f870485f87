#include "cascade/io/plot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "cascade/io/files.h"

extern char** environ;

namespace cascade::io {

std::string GnuplotQuote(const std::string& s) {
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string GnuplotPngTerminal(int width, int height) {
  const std::string size = std::to_string(width) + "," + std::to_string(height);
  return "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
         "  set terminal pngcairo size " + size + " font 'Sans,10'\n"
         "} else {\n"
         "  set terminal png size " + size + "\n"
         "}\n";
}

bool RunGnuplot(const std::string& folder, const std::string& script, const std::vector<std::string>& outputs,
                std::string* error) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::string dir = fs::absolute(folder, ec).string();
  const std::string script_path = fs::absolute(fs::path(dir) / script, ec).string();
  const std::string err_path = dir + "/.gnuplot.err";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  // `cd` inside gnuplot rather than chdir here: the caller's working directory is shared.
  std::vector<std::string> args = {"gnuplot", "-e", "cd " + GnuplotQuote(dir), script_path};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int spawn = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  const std::string missing = "gnuplot not found on PATH (install gnuplot-nox)";
  std::string problem;
  if (spawn != 0) {
    problem = spawn == ENOENT ? missing : std::string("cannot start gnuplot: ") + std::strerror(spawn);
  } else {
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      std::string messages, ignored;
      ReadFile(err_path, &messages, &ignored);
      const size_t first = messages.find_first_not_of("\n ");
      messages = first == std::string::npos ? "" : messages.substr(first);
      problem = WIFEXITED(status) && WEXITSTATUS(status) == 127
                    ? missing
                    : "gnuplot failed: " + messages.substr(0, messages.find('\n'));
    }
  }
  for (const std::string& out : outputs) {
    const std::string part = dir + "/" + out + ".part";
    if (problem.empty() && std::rename(part.c_str(), (dir + "/" + out).c_str()) != 0) {
      problem = out + ": not drawn (" + std::strerror(errno) + ")";
    }
  }
  fs::remove(err_path, ec);
  if (!problem.empty()) {
    for (const std::string& out : outputs) fs::remove(dir + "/" + out + ".part", ec);
    *error = script_path + ": " + problem;
    return false;
  }
  return true;
}

}  // namespace cascade::io
