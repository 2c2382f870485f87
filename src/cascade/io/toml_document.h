// A parsed TOML file kept as it was read, behind an opaque handle: a robot description holds
// its robot.toml this way so that each layer reads its own section ([regulator], [stand],
// [reward], [termination]) with its own field list, and the lower layers never see the
// structs of the upper ones. Reading a section: io::ReadSection in toml_fields.h.
#pragma once

#include <memory>
#include <string>

namespace cascade::io {

class TomlDocument {
 public:
  /// An empty document: every section reads as its defaults.
  TomlDocument();

  /// Parses `text`; `name` (the file) prefixes every message. On failure returns false
  /// with "<name>:<line>: <problem>" and leaves `out` as it was.
  static bool Parse(const std::string& text, const std::string& name, TomlDocument* out, std::string* error);

  /// The file the document was read from (as given to Parse), for messages.
  const std::string& name() const;

  /// Sets a value at a dotted key ("regulator.torso"), adding tables on the way: an
  /// override that then reads like the file's own value. Copies share nothing afterwards.
  void Set(const std::string& key, bool value);
  void Set(const std::string& key, double value);

  struct Contents;
  /// The parsed tables; only io's readers and writers look inside.
  const Contents& contents() const { return *contents_; }

 private:
  std::shared_ptr<const Contents> contents_;  // Shared between copies until one is Set.
};

}  // namespace cascade::io
