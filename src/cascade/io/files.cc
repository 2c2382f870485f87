#include "cascade/io/files.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

namespace cascade::io {

bool CheckOutputFile(const std::string& path, const std::vector<std::string>& inputs, bool replace,
                     std::string* error) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status link = fs::symlink_status(path, ec);
  if (fs::is_symlink(link)) {
    *error = path + ": is a symbolic link; give the file it points to (a write would replace the link)";
    return false;
  }
  if (fs::is_directory(link)) {
    *error = path + ": is a directory, not a file";
    return false;
  }
  if (!fs::exists(link)) return true;
  for (const std::string& input : inputs) {
    if (!input.empty() && fs::equivalent(path, input, ec)) {
      *error = path + ": is also an input (" + input + "); write the output elsewhere";
      return false;
    }
  }
  if (!replace) {
    *error = path + ": exists: pass --force to replace it";
    return false;
  }
  return true;
}

namespace {

struct CrashPlan {
  std::string point;  // Empty: no crash planned.
  long count = 1;
};

const CrashPlan& PlannedCrash() {
  static const CrashPlan plan = [] {
    CrashPlan p;
    const char* env = std::getenv("CASCADE_CRASH_AT");
    if (env == nullptr || *env == '\0') return p;
    std::string text(env);
    const size_t colon = text.find(':');
    p.point = text.substr(0, colon);
    if (colon != std::string::npos) p.count = std::max(1L, std::strtol(text.c_str() + colon + 1, nullptr, 10));
    return p;
  }();
  return plan;
}

}  // namespace

void CrashPoint(const char* point) {
  const CrashPlan& plan = PlannedCrash();
  if (plan.point.empty() || plan.point != point) return;
  static std::atomic<long> passes{0};
  if (++passes == plan.count) ::kill(::getpid(), SIGKILL);
}

bool WriteFileAtomically(const std::string& link_or_path, const std::string& content, std::string* error) {
  // Through a symbolic link to the file it names: renaming over the link would replace the
  // link itself (and, as root, a link to /dev/stdout would replace /dev/stdout).
  std::error_code ec;
  std::string path = link_or_path;
  if (std::filesystem::is_symlink(link_or_path, ec)) {
    path = std::filesystem::weakly_canonical(link_or_path, ec).string();
    if (ec || !(std::filesystem::is_regular_file(path, ec) || !std::filesystem::exists(path, ec))) {
      *error = link_or_path + ": is a symbolic link to something other than a file; give a file";
      return false;
    }
  }
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) {
    *error = path + ": cannot write (" + std::strerror(errno) + ")";
    return false;
  }
  // Written in two halves, with a crash point between them (a torn temporary file).
  const size_t half = content.size() / 2;
  size_t written = 0;
  bool halfway = false;
  while (written < content.size()) {
    if (!halfway && written >= half) {
      halfway = true;
      CrashPoint("atomic-write-half");
    }
    const size_t chunk = halfway ? content.size() - written : half - written;
    const ssize_t n = ::write(fd, content.data() + written, chunk);
    if (n < 0) {
      if (errno == EINTR) continue;
      *error = path + ": write failed (" + std::strerror(errno) + ")";
      ::close(fd);
      ::unlink(tmp.c_str());
      return false;
    }
    written += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    *error = path + ": cannot flush (" + std::strerror(errno) + ")";
    ::unlink(tmp.c_str());
    return false;
  }
  CrashPoint("atomic-write");  // Whole temporary file, not yet renamed.
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    *error = path + ": cannot replace (" + std::strerror(errno) + ")";
    ::unlink(tmp.c_str());
    return false;
  }
  return true;
}

namespace {

// The pid of "<file>.tmp.<pid>", or 0 when the name is not of that form.
long TemporaryOwner(const std::string& name) {
  const size_t at = name.rfind(".tmp.");
  if (at == std::string::npos || at + 5 >= name.size()) return 0;
  const std::string digits = name.substr(at + 5);
  if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }) ||
      digits.size() > 9) {
    return 0;
  }
  return std::stol(digits);
}

bool Running(long pid) { return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM; }

}  // namespace

int RemoveDeadTemporaries(const std::string& folder, bool recursive) {
  namespace fs = std::filesystem;
  std::error_code ec;
  int removed = 0;
  const auto visit = [&](const fs::directory_entry& e) {
    std::error_code ignored;
    if (!e.is_regular_file(ignored)) return;
    const long pid = TemporaryOwner(e.path().filename().string());
    if (pid > 0 && !Running(pid) && fs::remove(e.path(), ignored)) ++removed;
  };
  if (recursive) {
    for (const fs::directory_entry& e : fs::recursive_directory_iterator(folder, ec)) visit(e);
  } else {
    for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) visit(e);
  }
  return removed;
}

bool ReadFile(const std::string& path, std::string* content, std::string* error) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    *error = path + ": is a directory, not a file";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open (" + std::strerror(errno) + ")";
    return false;
  }
  std::ostringstream text;
  text << in.rdbuf();
  *content = text.str();
  return true;
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);
}

FileLock::FileLock(FileLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }

FileLock& FileLock::operator=(FileLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

bool FileLock::Acquire(const std::string& path, long* holder, std::string* error) {
  *holder = 0;
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    *error = path + ": cannot open the lock file (" + std::strerror(errno) + ")";
    return false;
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int why = errno;
    char text[32] = {};
    const ssize_t n = ::pread(fd, text, sizeof(text) - 1, 0);
    if (n > 0) *holder = std::strtol(text, nullptr, 10);
    ::close(fd);
    if (why != EWOULDBLOCK) *error = path + ": cannot lock (" + std::strerror(why) + ")";
    return false;
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  // Without the PID the lock still holds; only a refused second process would miss it.
  const bool recorded =
      ::ftruncate(fd, 0) == 0 && ::pwrite(fd, pid.data(), pid.size(), 0) == static_cast<ssize_t>(pid.size());
  (void)recorded;
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
  return true;
}

}  // namespace cascade::io
