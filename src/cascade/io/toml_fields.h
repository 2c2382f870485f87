// Reading plain config structs from TOML through a field visitor: a struct lists its
// fields once (a Visit function calling visitor(key, field)); this reader consumes the keys
// it is asked for, reports a wrong type as "<file>: <key>: expected ...", and afterwards
// reports the first key nobody asked for as unknown, so typos never pass silently.
// Used by robot descriptions and training configs.
#pragma once

#include <toml++/toml.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cascade/io/toml_document.h"

namespace cascade::io {

/// The first problem found in a file, kept as the one line "<file>: <key>: <problem>" that
/// every reader of robot.toml and config.toml reports.
class FileProblems {
 public:
  explicit FileProblems(std::string file) : file_(std::move(file)) {}
  /// Records the problem unless an earlier one is recorded; returns false, so that a check
  /// can end with `return problems.Fail(...)`.
  bool Fail(const std::string& key, const std::string& problem) {
    if (error_.empty()) error_ = file_ + ": " + key + ": " + problem;
    return false;
  }
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

 private:
  std::string file_;
  std::string error_;
};

// Reads fields from a parsed table; remembers which keys it consumed so that every other
// key in the file can be reported as unknown.
class TomlFieldReader {
 public:
  TomlFieldReader(const toml::table& root, std::string file) : root_(root), problems_(std::move(file)) {}
  virtual ~TomlFieldReader() = default;

  void operator()(const std::string& key, std::string& out) {
    Read(key, [&](const toml::node& n) {
      if (auto s = n.value_exact<std::string>()) {
        out = *s;
        return true;
      }
      return false;
    }, "a string");
  }
  // No key of any file takes nan or an infinity: they are refused where they are read.
  void operator()(const std::string& key, double& out) {
    std::string expected = "a number";
    Read(key, [&](const toml::node& n) {
      if (!n.is_number()) return false;
      const double x = *n.value<double>();
      if (!std::isfinite(x)) {
        expected = NotFinite(x);
        return false;
      }
      out = x;
      return true;
    }, expected);
  }
  void operator()(const std::string& key, int& out) {
    std::string expected = "an integer";
    Read(key, [&](const toml::node& n) {
      const std::optional<int64_t> i = n.value_exact<int64_t>();
      if (!i) {
        expected += NotAnInteger(n);
        return false;
      }
      if (*i < std::numeric_limits<int>::min() || *i > std::numeric_limits<int>::max()) {
        expected += " within +-" + std::to_string(std::numeric_limits<int>::max()) + " (got " + std::to_string(*i) + ")";
        return false;
      }
      out = static_cast<int>(*i);
      return true;
    }, expected);
  }
  void operator()(const std::string& key, uint64_t& out) {
    std::string expected = "an integer >= 0";
    Read(key, [&](const toml::node& n) {
      const std::optional<int64_t> i = n.value_exact<int64_t>();
      if (!i) expected += NotAnInteger(n);
      if (i && *i < 0) expected += " (got " + std::to_string(*i) + ")";
      if (!i || *i < 0) return false;
      out = static_cast<uint64_t>(*i);
      return true;
    }, expected);
  }
  void operator()(const std::string& key, bool& out) {
    Read(key, [&](const toml::node& n) {
      if (auto b = n.value_exact<bool>()) {
        out = *b;
        return true;
      }
      return false;
    }, "true or false");
  }
  void operator()(const std::string& key, std::vector<std::string>& out) {
    Read(key, [&](const toml::node& n) {
      const toml::array* a = n.as_array();
      if (!a) return false;
      std::vector<std::string> values;
      for (const toml::node& e : *a) {
        auto s = e.value_exact<std::string>();
        if (!s) return false;
        values.push_back(*s);
      }
      out = std::move(values);
      return true;
    }, "an array of strings");
  }
  void operator()(const std::string& key, std::vector<double>& out) {
    Read(key, [&](const toml::node& n) {
      const toml::array* a = n.as_array();
      if (!a) return false;
      std::vector<double> values;
      for (const toml::node& e : *a) {
        if (!e.is_number() || !std::isfinite(*e.value<double>())) return false;
        values.push_back(*e.value<double>());
      }
      out = std::move(values);
      return true;
    }, "an array of finite numbers");
  }
  template <size_t N>
  void operator()(const std::string& key, std::array<double, N>& out) {
    Read(key, [&](const toml::node& n) {
      const toml::array* a = n.as_array();
      if (!a || a->size() != N) return false;
      for (size_t i = 0; i < N; ++i) {
        if (!(*a)[i].is_number() || !std::isfinite(*(*a)[i].value<double>())) return false;
        out[i] = *(*a)[i].value<double>();
      }
      return true;
    }, "an array of " + std::to_string(N) + " finite numbers");
  }
  void Map(const std::string& key, std::map<std::string, double>& out) {
    const toml::table* t = Table(key);
    if (!t) return;
    out.clear();
    for (const auto& [name, node] : *t) {
      std::string full = key + "." + std::string(name.str());
      (*this)(full, out[std::string(name.str())]);
    }
  }
  template <class T, class F>
  void Map(const std::string& key, std::map<std::string, T>& out, F visit) {
    const toml::table* t = Table(key);
    if (!t) return;
    out.clear();
    for (const auto& [name, node] : *t) {
      std::string full = key + "." + std::string(name.str());
      if (!node.is_table()) {
        Fail(full, "expected a table");
        continue;
      }
      visit(*this, full + ".", out[std::string(name.str())]);
    }
  }
  template <class T, class F>
  void Array(const std::string& key, std::vector<T>& out, F visit) {
    toml::node_view<const toml::node> n = root_.at_path(key);
    if (!n) return;
    const toml::array* a = n.as_array();
    if (!a || !a->is_array_of_tables()) {
      Fail(key, "expected an array of tables ([[" + key + "]])");
      return;
    }
    out.assign(a->size(), T{});
    for (size_t i = 0; i < a->size(); ++i) {
      visit(*this, key + "[" + std::to_string(i) + "].", out[i]);
    }
  }

  /// Reports the first key in the file that no field consumed, leaving out the top-level
  /// sections named in `others` (read by their own readers).
  void CheckUnknown(std::initializer_list<const char*> others = {}) { Walk(root_, "", others); }
  /// Reports the first key of the top-level section `section` that no field consumed.
  void CheckUnknownIn(const std::string& section) {
    toml::node_view<const toml::node> n = root_[section];
    if (!n) return;
    if (const toml::table* t = n.as_table()) {
      Walk(*t, section + ".");
    } else {
      Fail(section, "expected a table ([" + section + "])");
    }
  }

  const std::string& error() const { return problems_.error(); }

 protected:
  static std::string NotFinite(double x) {
    std::ostringstream text;
    text << x;
    return "a finite number (got " + text.str() + ")";
  }
  // Why a number was not taken as an integer: TOML reads 1e12 and 3.0 as floats.
  static std::string NotAnInteger(const toml::node& n) {
    const std::optional<double> x = n.value_exact<double>();
    if (!x) return "";
    std::ostringstream text;
    text << *x;
    return " (got the floating-point number " + text.str() +
           "; write whole numbers without a decimal point or exponent)";
  }
  /// Reads `key` when present: `parse` converts the node and returns false on a bad value.
  template <class F>
  void Read(const std::string& key, F parse, const std::string& expected) {
    toml::node_view<const toml::node> n = root_.at_path(key);
    if (!n) return;  // Absent: keep the default.
    used_.insert(key);
    if (!parse(*n.node())) Fail(key, "expected " + expected);
  }
  const toml::table* Table(const std::string& key) {
    toml::node_view<const toml::node> n = root_.at_path(key);
    if (!n) return nullptr;
    if (!n.is_table()) {
      Fail(key, "expected a table");
      return nullptr;
    }
    return n.as_table();
  }
  void Walk(const toml::table& t, const std::string& prefix, std::initializer_list<const char*> skip = {}) {
    for (const auto& [name, node] : t) {
      std::string key = prefix + std::string(name.str());
      if (used_.count(key)) continue;
      bool skipped = false;
      for (const char* s : skip) skipped = skipped || key == s;
      if (skipped) continue;
      if (const toml::table* sub = node.as_table()) {
        Walk(*sub, key + ".");
      } else if (const toml::array* a = node.as_array(); a && a->is_array_of_tables()) {
        for (size_t i = 0; i < a->size(); ++i) {
          Walk(*(*a)[i].as_table(), key + "[" + std::to_string(i) + "].");
        }
      } else {
        Fail(key, "unknown key");
      }
    }
  }
  /// Records the first failure.
  void Fail(const std::string& key, const std::string& problem) { problems_.Fail(key, problem); }

  const toml::table& root_;
  FileProblems problems_;
  std::set<std::string> used_;
};

struct TomlDocument::Contents {
  std::string name;
  toml::table root;
};

/// Reads the section `section` of `document` into a default-constructed Spec through
/// `visit(reader, spec)` (a struct's one field list, with full keys "section.key"), and
/// reports a wrong type or a key of that section nobody read. On failure returns false with
/// "<file>: <key>: <problem>" and leaves `out` as it was.
template <class Spec, class Visit>
bool ReadSection(const TomlDocument& document, const std::string& section, Visit visit, Spec* out, std::string* error) {
  Spec spec;
  TomlFieldReader reader(document.contents().root, document.name());
  visit(reader, spec);
  if (reader.error().empty()) reader.CheckUnknownIn(section);
  if (!reader.error().empty()) {
    *error = reader.error();
    return false;
  }
  *out = spec;
  return true;
}

/// For a section already read without error once (at load): reads it again, and treats a
/// failure as a caller's bug (the description was not checked), aborting with the message.
template <class Spec, class Source>
Spec ReadCheckedSection(bool (*read)(const Source&, Spec*, std::string*), const Source& source) {
  Spec spec;
  std::string error;
  if (!read(source, &spec, &error)) {
    std::fprintf(stderr, "cascade: %s (the description's sections are read at load)\n", error.c_str());
    std::abort();
  }
  return spec;
}

}  // namespace cascade::io
