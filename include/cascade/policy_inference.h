// cascade policy inference: load a cascade policy file (JSON) and evaluate the motion
// policy pi_y. Self-contained: C++17 standard library only, one header, no other files.
// Copy it into a real-time controller; the cascade library uses this same code, so the
// outputs match the library bit for bit.
//
//   cascade::policy::Policy p;
//   std::string error;
//   if (!cascade::policy::LoadPolicyFile("policy.json", &p, &error)) { /* report */ }
//   std::vector<double> scratch(p.ScratchSize()), action(p.output_count());
//   p.Evaluate(features, action.data(), scratch.data());   // no allocation
//
// File layout (format "cascade-policy", version 1):
//   robot, features[] (names), input_offset[], input_scale[]  (s_norm = (s - offset) * scale),
//   outputs[] ({joint, coefficient, lo, hi}: action = lo + (hi - lo) * sigmoid(z)),
//   layers[] ({inputs, outputs, activation: "relu" | "sigmoid", weights (row-major
//   outputs x inputs), biases}), step_duration, plus free-form metadata.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace cascade::policy {

inline constexpr int kPolicyFormatVersion = 1;
/// Widest layer a policy file may declare (robot.toml's policy.hidden has the same bound).
inline constexpr int kMaxLayerWidth = 4096;

/// One fully connected layer: y = act(W x + b), W row-major (outputs x inputs).
struct Layer {
  int inputs = 0;
  int outputs = 0;
  bool relu = true;  ///< ReLU when true, sigmoid when false.
  std::vector<double> weights;
  std::vector<double> biases;
};

/// One action entry: Bezier coefficient `coefficient` (1..M-1) of a policy-driven joint.
struct OutputSpec {
  std::string joint;
  int coefficient = 1;
  double lo = 0;
  double hi = 1;
};

/// The motion policy: normalisation, the MLP, and the map from (0, 1) to joint ranges.
struct Policy {
  std::string robot;
  std::vector<std::string> features;
  std::vector<double> input_offset;
  std::vector<double> input_scale;
  std::vector<OutputSpec> outputs;
  std::vector<Layer> layers;
  double step_duration = 0;

  int input_count() const { return layers.empty() ? 0 : layers.front().inputs; }
  int output_count() const { return layers.empty() ? 0 : layers.back().outputs; }

  /// Doubles of scratch space Evaluate needs.
  size_t ScratchSize() const {
    size_t widest = 0;
    for (const Layer& l : layers) widest = std::max<size_t>(widest, static_cast<size_t>(std::max(l.inputs, l.outputs)));
    return 2 * widest;
  }

  /// Number of weights and biases.
  size_t ParameterCount() const {
    size_t n = 0;
    for (const Layer& l : layers) n += l.weights.size() + l.biases.size();
    return n;
  }

  /// Evaluates pi_y: `features` (input_count) -> `action` (output_count), mapped into the
  /// output ranges. `scratch` must hold ScratchSize() doubles. Allocation-free.
  void Evaluate(const double* features_in, double* action, double* scratch) const {
    const size_t half = ScratchSize() / 2;
    double* a = scratch;
    double* b = scratch + half;
    const int n_in = input_count();
    for (int i = 0; i < n_in; ++i) a[i] = (features_in[i] - input_offset[i]) * input_scale[i];
    for (const Layer& l : layers) {
      for (int o = 0; o < l.outputs; ++o) {
        double z = l.biases[o];
        const double* w = l.weights.data() + static_cast<size_t>(o) * l.inputs;
        for (int i = 0; i < l.inputs; ++i) z += w[i] * a[i];
        b[o] = l.relu ? (z > 0 ? z : 0) : 1.0 / (1.0 + std::exp(-z));
      }
      std::swap(a, b);
    }
    for (int o = 0; o < output_count(); ++o) action[o] = outputs[o].lo + (outputs[o].hi - outputs[o].lo) * a[o];
  }
};

namespace detail {

// A minimal JSON reader: enough for policy files (objects, arrays, numbers, strings,
// booleans, null). Numbers go through strtod, which rounds correctly, so the weights
// written with 17 significant digits come back bit for bit.
struct Json {
  enum Kind { kNull, kBool, kNumber, kString, kArray, kObject } kind = kNull;
  bool boolean = false;
  double number = 0;
  std::string text;
  std::vector<Json> items;
  std::vector<std::pair<std::string, Json>> members;

  const Json* Find(const std::string& key) const {
    for (const auto& m : members) {
      if (m.first == key) return &m.second;
    }
    return nullptr;
  }
};

class JsonParser {
 public:
  explicit JsonParser(const std::string& s) : s_(s) {}

  bool Parse(Json* out, std::string* error) {
    if (!Value(out, 0)) {
      *error = "invalid JSON near byte " + std::to_string(pos_) + (problem_.empty() ? "" : ": " + problem_);
      return false;
    }
    Space();
    if (pos_ != s_.size()) {
      *error = "trailing characters after JSON at byte " + std::to_string(pos_);
      return false;
    }
    return true;
  }

 private:
  void Space() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\n' || s_[pos_] == '\r' || s_[pos_] == '\t')) ++pos_;
  }
  bool Literal(const char* word) {
    const std::string w(word);
    if (s_.compare(pos_, w.size(), w) != 0) return false;
    pos_ += w.size();
    return true;
  }
  bool String(std::string* out) {
    if (pos_ >= s_.size() || s_[pos_] != '"') return false;
    ++pos_;
    out->clear();
    while (pos_ < s_.size() && s_[pos_] != '"') {
      char c = s_[pos_++];
      if (c == '\\') {
        if (pos_ >= s_.size()) return false;
        const char e = s_[pos_++];
        switch (e) {
          case 'n': c = '\n'; break;
          case 't': c = '\t'; break;
          case 'r': c = '\r'; break;
          case 'b': c = '\b'; break;
          case 'f': c = '\f'; break;
          case 'u':  // Policy files are ASCII; keep \uXXXX escapes as '?'.
            if (pos_ + 4 > s_.size()) return false;
            pos_ += 4;
            c = '?';
            break;
          default: c = e;
        }
      }
      out->push_back(c);
    }
    if (pos_ >= s_.size()) return false;
    ++pos_;
    return true;
  }
  bool Value(Json* v, int depth) {
    if (depth > 64) {
      problem_ = "nested too deeply";
      return false;
    }
    Space();
    if (pos_ >= s_.size()) {
      problem_ = "unexpected end (truncated file?)";
      return false;
    }
    const char c = s_[pos_];
    if (c == '{') {
      v->kind = Json::kObject;
      ++pos_;
      Space();
      if (pos_ < s_.size() && s_[pos_] == '}') {
        ++pos_;
        return true;
      }
      while (true) {
        Space();
        std::pair<std::string, Json> member;
        if (!String(&member.first)) return false;
        Space();
        if (pos_ >= s_.size() || s_[pos_] != ':') return false;
        ++pos_;
        if (v->Find(member.first) != nullptr) {
          problem_ = "duplicate key \"" + member.first + "\"";
          return false;
        }
        if (!Value(&member.second, depth + 1)) return false;
        v->members.push_back(std::move(member));
        Space();
        if (pos_ < s_.size() && s_[pos_] == ',') {
          ++pos_;
          continue;
        }
        if (pos_ < s_.size() && s_[pos_] == '}') {
          ++pos_;
          return true;
        }
        return false;
      }
    }
    if (c == '[') {
      v->kind = Json::kArray;
      ++pos_;
      Space();
      if (pos_ < s_.size() && s_[pos_] == ']') {
        ++pos_;
        return true;
      }
      while (true) {
        Json item;
        if (!Value(&item, depth + 1)) return false;
        v->items.push_back(std::move(item));
        Space();
        if (pos_ < s_.size() && s_[pos_] == ',') {
          ++pos_;
          continue;
        }
        if (pos_ < s_.size() && s_[pos_] == ']') {
          ++pos_;
          return true;
        }
        return false;
      }
    }
    if (c == '"') {
      v->kind = Json::kString;
      return String(&v->text);
    }
    if (Literal("true")) {
      v->kind = Json::kBool;
      v->boolean = true;
      return true;
    }
    if (Literal("false")) {
      v->kind = Json::kBool;
      return true;
    }
    if (Literal("null")) return true;
    const char* start = s_.c_str() + pos_;
    char* end = nullptr;
    v->number = std::strtod(start, &end);
    if (end == start) return false;
    v->kind = Json::kNumber;
    pos_ += static_cast<size_t>(end - start);
    return true;
  }

  const std::string& s_;
  size_t pos_ = 0;
  std::string problem_;
};

inline bool Numbers(const Json* j, std::vector<double>* out) {
  if (!j || j->kind != Json::kArray) return false;
  out->clear();
  for (const Json& item : j->items) {
    if (item.kind != Json::kNumber || !std::isfinite(item.number)) return false;
    out->push_back(item.number);
  }
  return true;
}

inline bool Number(const Json* j, double* out) {
  if (!j || j->kind != Json::kNumber || !std::isfinite(j->number)) return false;
  *out = j->number;
  return true;
}

// A whole number in [lo, hi]; checked before any conversion (a cast of a double out of
// int's range is undefined).
inline bool Integer(const Json* j, int lo, int hi, int* out) {
  double x = 0;
  if (!Number(j, &x) || x != std::floor(x) || x < lo || x > hi) return false;
  *out = static_cast<int>(x);
  return true;
}

}  // namespace detail

/// Parses policy text. On failure returns false with a one-line reason in `error`.
inline bool ParsePolicy(const std::string& text, Policy* out, std::string* error) {
  using detail::Json;
  Json root;
  detail::JsonParser parser(text);
  if (!parser.Parse(&root, error)) return false;
  auto fail = [&](const std::string& what) {
    *error = what;
    return false;
  };
  if (root.kind != Json::kObject) return fail("policy file is not a JSON object");
  const Json* format = root.Find("format");
  if (!format || format->kind != Json::kString || format->text != "cascade-policy") {
    return fail("not a cascade policy file (\"format\" is not \"cascade-policy\")");
  }
  int version = 0;
  if (!detail::Integer(root.Find("version"), 0, 1 << 20, &version)) return fail("missing or bad \"version\"");
  if (version != kPolicyFormatVersion) {
    return fail("unsupported policy version " + std::to_string(version) + " (this reader knows " +
                std::to_string(kPolicyFormatVersion) + ")");
  }
  Policy p;
  const Json* robot = root.Find("robot");
  if (!robot || robot->kind != Json::kString) return fail("missing \"robot\"");
  p.robot = robot->text;
  const Json* features = root.Find("features");
  if (!features || features->kind != Json::kArray) return fail("missing \"features\"");
  for (const Json& f : features->items) {
    if (f.kind != Json::kString) return fail("\"features\" must hold strings");
    p.features.push_back(f.text);
  }
  if (!detail::Numbers(root.Find("input_offset"), &p.input_offset)) return fail("bad \"input_offset\"");
  if (!detail::Numbers(root.Find("input_scale"), &p.input_scale)) return fail("bad \"input_scale\"");
  if (!detail::Number(root.Find("step_duration"), &p.step_duration) || !(p.step_duration > 0)) {
    return fail("bad \"step_duration\"");
  }
  const Json* outputs = root.Find("outputs");
  if (!outputs || outputs->kind != Json::kArray) return fail("missing \"outputs\"");
  for (const Json& o : outputs->items) {
    OutputSpec spec;
    const Json* joint = o.Find("joint");
    const std::string where = "output " + std::to_string(p.outputs.size());
    if (!joint || joint->kind != Json::kString || !detail::Integer(o.Find("coefficient"), 0, 5, &spec.coefficient) ||
        !detail::Number(o.Find("lo"), &spec.lo) || !detail::Number(o.Find("hi"), &spec.hi)) {
      return fail(where + " needs joint, coefficient (0..5), lo and hi (finite numbers)");
    }
    if (!(spec.lo < spec.hi)) return fail(where + ": lo must be below hi");
    spec.joint = joint->text;
    p.outputs.push_back(spec);
  }
  const Json* layers = root.Find("layers");
  if (!layers || layers->kind != Json::kArray || layers->items.empty()) return fail("missing \"layers\"");
  for (const Json& l : layers->items) {
    Layer layer;
    const Json* activation = l.Find("activation");
    const std::string where = "layer " + std::to_string(p.layers.size());
    if (!detail::Integer(l.Find("inputs"), 1, kMaxLayerWidth, &layer.inputs) ||
        !detail::Integer(l.Find("outputs"), 1, kMaxLayerWidth, &layer.outputs) || !activation ||
        activation->kind != Json::kString) {
      return fail(where + " needs inputs and outputs (whole numbers 1.." + std::to_string(kMaxLayerWidth) +
                  ") and activation");
    }
    if (activation->text != "relu" && activation->text != "sigmoid") return fail(where + ": unknown activation");
    layer.relu = activation->text == "relu";
    if (!detail::Numbers(l.Find("weights"), &layer.weights) || !detail::Numbers(l.Find("biases"), &layer.biases)) {
      return fail(where + ": bad weights or biases");
    }
    if (layer.inputs <= 0 || layer.outputs <= 0 ||
        layer.weights.size() != static_cast<size_t>(layer.inputs) * static_cast<size_t>(layer.outputs) ||
        layer.biases.size() != static_cast<size_t>(layer.outputs)) {
      return fail(where + ": weights/biases do not match " + std::to_string(layer.outputs) + " x " +
                  std::to_string(layer.inputs));
    }
    if (!p.layers.empty() && p.layers.back().outputs != layer.inputs) {
      return fail(where + ": takes " + std::to_string(layer.inputs) + " inputs, previous layer gives " +
                  std::to_string(p.layers.back().outputs));
    }
    p.layers.push_back(std::move(layer));
  }
  if (p.layers.back().relu) return fail("the output layer must be sigmoid");
  const size_t n_in = static_cast<size_t>(p.input_count());
  if (p.features.size() != n_in || p.input_offset.size() != n_in || p.input_scale.size() != n_in) {
    return fail("features, input_offset and input_scale must each have " + std::to_string(n_in) + " entries");
  }
  if (p.outputs.size() != static_cast<size_t>(p.output_count())) {
    return fail("\"outputs\" lists " + std::to_string(p.outputs.size()) + " entries, the network gives " +
                std::to_string(p.output_count()));
  }
  *out = std::move(p);
  return true;
}

/// Reads and parses a policy file; errors name the file.
inline bool LoadPolicyFile(const std::string& path, Policy* out, std::string* error) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    *error = path + ": is a directory, not a policy file";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open policy file";
    return false;
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (!ParsePolicy(text.str(), out, error)) {
    *error = path + ": " + *error;
    return false;
  }
  return true;
}

}  // namespace cascade::policy
