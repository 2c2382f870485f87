// Files that matter are written atomically: to a temporary sibling, flushed, then renamed
// over the destination, so a crash never leaves a half-written file behind.
#pragma once

#include <string>

namespace cascade::io {

/// Writes `content` to `path` atomically. One-line error naming the file on failure.
bool WriteFileAtomically(const std::string& path, const std::string& content, std::string* error);

/// Reads a whole file. One-line error naming the file on failure.
bool ReadFile(const std::string& path, std::string* content, std::string* error);

}  // namespace cascade::io
