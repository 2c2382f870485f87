// Files that matter are written atomically: to a temporary sibling, flushed, then renamed
// over the destination, so a crash never leaves a half-written file behind.
#pragma once

#include <string>
#include <vector>

namespace cascade::io {

/// Writes `content` to `path` atomically. One-line error naming the file on failure.
bool WriteFileAtomically(const std::string& path, const std::string& content, std::string* error);

/// Checks, before anything is computed, that writing the file `path` destroys nothing by
/// accident: it is none of `inputs` (the same file under any name), not a directory, not a
/// symbolic link (an atomic write would replace the link itself, not write through it),
/// and, unless `replace`, not an existing file. One-line error naming the path and the way
/// out ("... exists: pass --force to replace it").
bool CheckOutputFile(const std::string& path, const std::vector<std::string>& inputs, bool replace,
                     std::string* error);

/// Removes the temporaries ("<file>.tmp.<pid>") that atomic writes of processes no longer
/// running left in `folder` (and its subfolders with `recursive`): a write killed before
/// its rename. A live process's temporary is kept. Returns how many were removed.
int RemoveDeadTemporaries(const std::string& folder, bool recursive);

/// Reads a whole file. One-line error naming the file on failure.
bool ReadFile(const std::string& path, std::string* content, std::string* error);

/// A fault-injection hook for the robustness tests (tests/robustness/): when the
/// environment variable CASCADE_CRASH_AT is "<point>" or "<point>:<n>", the n-th pass (the
/// first by default) through CrashPoint(point) kills the process with SIGKILL, as kill -9
/// or a power cut would at that moment. Unset, it costs one comparison.
void CrashPoint(const char* point);

/// An exclusive advisory lock (flock) on a file, held for the object's life and released
/// by the kernel when the process dies, however it dies. The file holds the holder's PID.
class FileLock {
 public:
  FileLock() = default;
  ~FileLock();
  FileLock(FileLock&& other) noexcept;
  FileLock& operator=(FileLock&& other) noexcept;
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

  /// Creates `path` if needed and locks it without waiting. When another process holds
  /// it, returns false and sets `holder` to its PID as the file records it (0: unknown);
  /// on other failures `error` says why.
  bool Acquire(const std::string& path, long* holder, std::string* error);
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

}  // namespace cascade::io
