#include "cascade/eval/wire.h"

#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <type_traits>

namespace cascade::eval {
namespace {

// One Visit per struct serves both directions: the fields are listed once (below).
template <class A> void Visit(A& a, PushSpec& p);
template <class A> void Visit(A& a, Scenario& s);
template <class A> void Visit(A& a, Summary& s);
template <class A> void Visit(A& a, Sample& s);
template <class A> void Visit(A& a, EvalResult& r);

class Writer {
 public:
  explicit Writer(std::string* out) : out_(*out) {}
  template <class T>
  void operator()(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void operator()(const std::string& s) {
    (*this)(static_cast<uint64_t>(s.size()));
    out_.append(s);
  }
  void operator()(const std::map<std::string, double>& values) {
    (*this)(static_cast<uint64_t>(values.size()));
    for (const auto& [key, value] : values) (*this)(key), (*this)(value);
  }
  template <class T>
  void operator()(const std::vector<T>& items) {
    (*this)(static_cast<uint64_t>(items.size()));
    if constexpr (std::is_trivially_copyable_v<T>) {
      out_.append(reinterpret_cast<const char*>(items.data()), items.size() * sizeof(T));
    } else {
      for (const T& item : items) {
        if constexpr (std::is_same_v<T, std::string>) {
          (*this)(item);
        } else {
          Visit(*this, const_cast<T&>(item));  // Writer only reads.
        }
      }
    }
  }

 private:
  std::string& out_;
};

class Reader {
 public:
  Reader(const std::string& in, size_t at) : in_(in), at_(at) {}
  bool ok() const { return ok_; }
  size_t at() const { return at_; }
  template <class T>
  void operator()(T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (!Have(sizeof(T))) return;
    std::memcpy(&value, in_.data() + at_, sizeof(T));
    at_ += sizeof(T);
  }
  void operator()(std::string& s) {
    uint64_t n = 0;
    (*this)(n);
    if (!Have(n)) return;
    s.assign(in_, at_, n);
    at_ += n;
  }
  void operator()(std::map<std::string, double>& values) {
    uint64_t n = 0;
    (*this)(n);
    if (!ok_ || n > in_.size()) {  // Every entry takes at least a byte.
      ok_ = false;
      return;
    }
    values.clear();
    for (uint64_t k = 0; k < n && ok_; ++k) {
      std::string key;
      double value = 0;
      (*this)(key), (*this)(value);
      values[key] = value;
    }
  }
  template <class T>
  void operator()(std::vector<T>& items) {
    uint64_t n = 0;
    (*this)(n);
    if (!ok_ || n > in_.size()) {  // Every element takes at least a byte.
      ok_ = false;
      return;
    }
    items.assign(n, T{});
    if constexpr (std::is_trivially_copyable_v<T>) {
      if (!Have(n * sizeof(T))) return;
      std::memcpy(static_cast<void*>(items.data()), in_.data() + at_, n * sizeof(T));
      at_ += n * sizeof(T);
    } else {
      for (T& item : items) {
        if constexpr (std::is_same_v<T, std::string>) {
          (*this)(item);
        } else {
          Visit(*this, item);
        }
      }
    }
  }

 private:
  bool Have(uint64_t n) {
    if (ok_ && at_ <= in_.size() && n <= in_.size() - at_) return true;
    ok_ = false;
    return false;
  }
  const std::string& in_;
  size_t at_;
  bool ok_ = true;
};

// Plain-number structs (terrain, mismatch, noise, keyframes, gait statistics, step samples)
// travel whole; these list the fields of the rest. A field added to one of them must be
// added here, or the reports of an MPI job lose it (the MPI report test compares them).
template <class A>
void Visit(A& a, PushSpec& p) {
  a(p.start), a(p.duration), a(p.force), a(p.frame), a(p.body);
}

template <class A>
void Visit(A& a, Scenario& s) {
  a(s.name), a(s.description), a(s.source), a(s.duration), a(s.command), a(s.pushes), a(s.terrain),
      a(s.mismatch), a(s.noise), a(s.actuator_delay), a(s.seed);
}

template <class A>
void Visit(A& a, Summary& s) {
  a(s.robot), a(s.scenario), a(s.scenario_source), a(s.policy), a(s.duration_s), a(s.fell), a(s.unstable),
      a(s.time_survived_s), a(s.steps), a(s.policy_queries), a(s.tracked_steps), a(s.tracking_start_s), a(s.vx_rmse),
      a(s.vy_rmse), a(s.yaw_rmse), a(s.vx_max_error), a(s.vy_max_error), a(s.yaw_max_error), a(s.mean_step_duration_s),
      a(s.final_position), a(s.distance_m), a(s.pushes), a(s.terrain), a(s.gait), a(s.robot_set);
}

template <class A>
void Visit(A& a, Sample& s) {
  a(s.t), a(s.position), a(s.rpy), a(s.velocity), a(s.vbar_x), a(s.vbar_y), a(s.step_vx), a(s.step_vy),
      a(s.command), a(s.stance), a(s.phase), a(s.steps), a(s.push_force), a(s.q), a(s.qd), a(s.q_ref),
      a(s.torque);
}

template <class A>
void Visit(A& a, EvalResult& r) {
  Visit(a, r.summary);
  Visit(a, r.scenario);
  a(r.joints), a(r.samples), a(r.step_samples);
}

}  // namespace

void EncodeScenario(const Scenario& scenario, std::string* out) {
  Writer w(out);
  Visit(w, const_cast<Scenario&>(scenario));  // Writer only reads.
}

bool DecodeScenario(const std::string& bytes, size_t* at, Scenario* out) {
  Reader r(bytes, *at);
  Scenario s;
  Visit(r, s);
  if (!r.ok()) return false;
  *out = std::move(s);
  *at = r.at();
  return true;
}

void EncodeResult(const EvalResult& result, std::string* out) {
  Writer w(out);
  Visit(w, const_cast<EvalResult&>(result));  // Writer only reads.
}

bool DecodeResult(const std::string& bytes, size_t* at, EvalResult* out) {
  Reader r(bytes, *at);
  EvalResult result;
  Visit(r, result);
  if (!r.ok()) return false;
  *out = std::move(result);
  *at = r.at();
  return true;
}

}  // namespace cascade::eval
