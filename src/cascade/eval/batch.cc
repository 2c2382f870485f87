#include "cascade/eval/batch.h"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "cascade/control/motion_policy.h"
#include "cascade/eval/wire.h"
#include "cascade/parallel/cluster.h"
#include "cascade/parallel/message.h"
#include "cascade/parallel/worker_pool.h"

namespace cascade::eval {
namespace {

using parallel::Cluster;
using parallel::Put;
using parallel::PutString;
using parallel::Take;
using parallel::TakeString;

// Longest first, ties by index: the last runs to start are short, so threads (and ranks)
// finish together. Only the schedule depends on this; every result goes to its own slot.
std::vector<size_t> LongestFirst(const std::vector<Scenario>& scenarios) {
  std::vector<size_t> order(scenarios.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return scenarios[a].duration > scenarios[b].duration; });
  return order;
}

// The runs rank `rank` of `ranks` takes: every ranks-th of the longest-first order, so each
// rank gets long and short runs alike; listed by index, so the first failure a rank reports
// is its lowest-index one, as in one process (RunBatchHere orders its own runs).
std::vector<size_t> ShareOf(const std::vector<Scenario>& scenarios, int rank, int ranks) {
  const std::vector<size_t> order = LongestFirst(scenarios);
  std::vector<size_t> mine;
  for (size_t k = static_cast<size_t>(rank); k < order.size(); k += static_cast<size_t>(ranks)) {
    mine.push_back(order[k]);
  }
  std::sort(mine.begin(), mine.end());
  return mine;
}

// `failed_index` (when given) gets the index of the scenario whose error is returned.
bool RunBatchHere(const robot::RobotAsset& robot, const policy::Policy& policy, const std::vector<Scenario>& scenarios,
                  const BatchOptions& options, std::vector<EvalResult>* results, std::string* error,
                  size_t* failed_index = nullptr) {
  const size_t n = scenarios.size();
  std::vector<EvalResult> out(n);
  if (n == 0) {
    *results = std::move(out);
    return true;
  }
  const std::vector<size_t> order = LongestFirst(scenarios);
  double total_seconds = 0;
  for (const Scenario& s : scenarios) total_seconds += s.duration;

  EvalOptions eval = options.eval;
  eval.observers.clear();
  std::vector<std::string> errors(n);
  std::vector<char> failed(n, 0);
  std::mutex mutex;  // Guards the progress counters and the callback.
  int done = 0;
  double simulated = 0, scheduled_done = 0;
  const auto start = std::chrono::steady_clock::now();

  parallel::WorkerPool pool(parallel::ThreadsFor(options.threads, n));
  pool.Run(n, [&](size_t k, int /*worker*/) {
    {
      const size_t i = order[k];
      EvalResult r;
      if (!RunScenario(robot, policy, scenarios[i], eval, &r, &errors[i])) {
        failed[i] = 1;
      } else if (!options.keep_samples && std::find(options.keep_samples_of.begin(), options.keep_samples_of.end(),
                                                    i) == options.keep_samples_of.end()) {
        r.samples = {};
      }
      const double survived = failed[i] ? 0.0 : r.summary.time_survived_s;
      out[i] = std::move(r);
      const std::lock_guard<std::mutex> lock(mutex);
      ++done;
      simulated += survived;
      scheduled_done += scenarios[i].duration;
      if (options.progress) {
        BatchProgress p;
        p.done = done;
        p.total = static_cast<int>(n);
        p.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        // Runs that fell early were cheap: the rate is of seconds actually simulated, the
        // work left is every remaining second scheduled (a pessimistic estimate).
        p.eta_s = simulated > 0 ? (total_seconds - scheduled_done) * p.elapsed_s / simulated : NAN;
        if (done == p.total) p.eta_s = 0;
        p.label = scenarios[i].name;
        options.progress(p);
      }
    }
  });

  for (size_t i = 0; i < n; ++i) {
    if (failed[i]) {
      *error = errors[i];
      if (failed_index) *failed_index = i;
      return false;
    }
  }
  *results = std::move(out);
  return true;
}

// ---- Across the ranks of an MPI job --------------------------------------------------------

constexpr char kBatch = 'B';  // A batch of evaluation runs (the leader's message).

// What a rank checks that it loaded the leader's robot: its description, its MJCF text and
// every file the MJCF names (meshes, includes), so another machine's copy cannot differ.
uint64_t Fingerprint(const robot::RobotAsset& robot) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a.
  auto add = [&h](const std::string& text) {
    for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  };
  add(robot.model_xml);
  add(robot::WriteDescription(robot.description));
  const std::filesystem::path folder = std::filesystem::path(robot.model_path).parent_path();
  for (const std::string& file : robot::ModelAssetFiles(robot.model_xml)) {
    std::ifstream in(folder / file, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    add(file);
    add(bytes.str());
  }
  return h;
}

// Everything a rank needs to run its share: the robot (by its robot.toml, on a shared file
// system, checked by fingerprint), the policy's text, the options and every scenario.
std::string EncodeBatch(const robot::RobotAsset& robot, const policy::Policy& policy,
                        const std::vector<Scenario>& scenarios, const BatchOptions& options) {
  std::string out(1, kBatch);
  PutString(&out, robot.description_path);
  Put(&out, static_cast<uint64_t>(robot.set.size()));
  for (const auto& [key, value] : robot.set) {
    PutString(&out, key);
    Put(&out, value);
  }
  Put(&out, Fingerprint(robot));
  PutString(&out, control::PolicyText(policy, nullptr));
  Put(&out, static_cast<int32_t>(options.threads));
  Put(&out, options.eval.sample_period);
  Put(&out, options.eval.tracking_start);
  PutString(&out, options.eval.policy_path);
  Put(&out, static_cast<uint8_t>(options.eval.record_time_series));
  Put(&out, static_cast<uint8_t>(options.keep_samples));
  Put(&out, static_cast<uint64_t>(options.keep_samples_of.size()));
  for (size_t k : options.keep_samples_of) Put(&out, static_cast<uint64_t>(k));
  Put(&out, static_cast<uint64_t>(scenarios.size()));
  for (const Scenario& s : scenarios) EncodeScenario(s, &out);
  return out;
}

struct DecodedBatch {
  std::string description_path, policy_text;
  std::map<std::string, double> set;
  uint64_t fingerprint = 0;
  BatchOptions options;
  std::vector<Scenario> scenarios;
};

bool DecodeBatch(const std::string& in, DecodedBatch* b) {
  size_t at = 1;
  int32_t threads = 0;
  uint8_t record = 0, keep = 0;
  uint64_t kept = 0, count = 0, values = 0;
  if (!TakeString(in, &at, &b->description_path) || !Take(in, &at, &values) || values > in.size()) return false;
  for (uint64_t k = 0; k < values; ++k) {
    std::string key;
    double value = 0;
    if (!TakeString(in, &at, &key) || !Take(in, &at, &value)) return false;
    b->set[key] = value;
  }
  if (!Take(in, &at, &b->fingerprint) || !TakeString(in, &at, &b->policy_text) || !Take(in, &at, &threads) ||
      !Take(in, &at, &b->options.eval.sample_period) || !Take(in, &at, &b->options.eval.tracking_start) ||
      !TakeString(in, &at, &b->options.eval.policy_path) || !Take(in, &at, &record) || !Take(in, &at, &keep) ||
      !Take(in, &at, &kept) || kept > in.size()) {
    return false;
  }
  b->options.threads = threads;
  b->options.eval.record_time_series = record != 0;
  b->options.keep_samples = keep != 0;
  for (uint64_t k = 0, index = 0; k < kept; ++k) {
    if (!Take(in, &at, &index)) return false;
    b->options.keep_samples_of.push_back(static_cast<size_t>(index));
  }
  if (!Take(in, &at, &count) || count > in.size()) return false;
  b->scenarios.resize(count);
  for (Scenario& s : b->scenarios) {
    if (!DecodeScenario(in, &at, &s)) return false;
  }
  return at == in.size();
}

// This rank's share of a batch: its runs, on its threads. The answer is a status byte, then
// the failed scenario's index and error, or the results in share order.
std::string RunShare(const robot::RobotAsset& robot, const policy::Policy& policy,
                     const std::vector<Scenario>& scenarios, const BatchOptions& options, int rank, int ranks,
                     const BatchProgressCallback& progress) {
  const std::vector<size_t> share = ShareOf(scenarios, rank, ranks);
  std::vector<Scenario> mine;
  BatchOptions local = options;
  local.keep_samples_of.clear();
  local.progress = progress;
  for (size_t i : share) {
    const auto& keep = options.keep_samples_of;
    if (std::find(keep.begin(), keep.end(), i) != keep.end()) local.keep_samples_of.push_back(mine.size());
    mine.push_back(scenarios[i]);
  }
  std::vector<EvalResult> results;
  std::string error, out;
  size_t failed = 0;
  if (!RunBatchHere(robot, policy, mine, local, &results, &error, &failed)) {
    Put(&out, uint8_t{0});
    Put(&out, static_cast<uint64_t>(share[failed]));
    PutString(&out, error);
    return out;
  }
  Put(&out, uint8_t{1});
  for (const EvalResult& r : results) EncodeResult(r, &out);
  return out;
}

bool RunBatchOnRanks(const robot::RobotAsset& robot, const policy::Policy& policy,
                     const std::vector<Scenario>& scenarios, const BatchOptions& options,
                     std::vector<EvalResult>* results, std::string* error) {
  const int ranks = Cluster::size();
  std::string batch = EncodeBatch(robot, policy, scenarios, options);
  Cluster::Broadcast(&batch);
  std::vector<std::string> all;
  std::string mine;
  try {
    mine = RunShare(robot, policy, scenarios, options, 0, ranks, options.progress);
  } catch (const std::exception& e) {
    // The other ranks wait in Gather: end the job rather than leave them there.
    Cluster::Abort(std::string("evaluation runs: ") + e.what());
  }
  Cluster::Gather(mine, &all);
  std::vector<EvalResult> out(scenarios.size());
  // As in one process, the error of the first scenario by index that failed.
  uint64_t first_failed = scenarios.size();
  for (int rank = 0; rank < ranks; ++rank) {
    const std::string& bytes = all[static_cast<size_t>(rank)];
    size_t at = 0;
    uint8_t ok = 0;
    if (!Take(bytes, &at, &ok)) Cluster::Abort(fmt::format("rank {} sent no results for its evaluation runs", rank));
    if (!ok) {
      uint64_t index = 0;
      std::string message;
      if (!Take(bytes, &at, &index) || !TakeString(bytes, &at, &message)) {
        Cluster::Abort(fmt::format("rank {} sent a malformed error for its evaluation runs", rank));
      }
      if (index < first_failed) {
        first_failed = index;
        *error = message;
      }
      continue;
    }
    for (size_t i : ShareOf(scenarios, rank, ranks)) {
      if (!DecodeResult(bytes, &at, &out[i])) {
        Cluster::Abort(fmt::format("rank {} sent malformed results for its evaluation runs", rank));
      }
    }
    if (at != bytes.size()) Cluster::Abort(fmt::format("rank {} sent more results than it had runs", rank));
  }
  if (first_failed < scenarios.size()) return false;
  *results = std::move(out);
  return true;
}

}  // namespace

bool RunBatch(const robot::RobotAsset& robot, const policy::Policy& policy, const std::vector<Scenario>& scenarios,
              const BatchOptions& options, std::vector<EvalResult>* results, std::string* error) {
  if (Cluster::size() > 1 && Cluster::leader() && !scenarios.empty()) {
    return RunBatchOnRanks(robot, policy, scenarios, options, results, error);
  }
  return RunBatchHere(robot, policy, scenarios, options, results, error);
}

struct BatchServer::Loaded {
  std::string description_path;
  uint64_t fingerprint = 0;
  robot::RobotAsset robot;
};

BatchServer::BatchServer() = default;
BatchServer::~BatchServer() = default;

bool BatchServer::Handle(const std::string& message) {
  if (message.empty() || message[0] != kBatch) return false;
  DecodedBatch b;
  if (!DecodeBatch(message, &b)) Cluster::Abort("a malformed batch of evaluation runs from rank 0");
  if (!loaded_ || loaded_->description_path != b.description_path || loaded_->robot.set != b.set ||
      loaded_->fingerprint != b.fingerprint) {
    auto loaded = std::make_unique<Loaded>();
    std::string error;
    if (!robot::LoadRobot(b.description_path, b.set, &loaded->robot, &error)) {
      Cluster::Abort("cannot load the robot of rank 0's report (a rank needs its files on a shared file system): " +
                     error);
    }
    loaded->description_path = b.description_path;
    loaded->fingerprint = Fingerprint(loaded->robot);
    if (loaded->fingerprint != b.fingerprint) {
      Cluster::Abort(b.description_path + ": differs from rank 0's robot (its robot.toml or MJCF is not the same file "
                                          "on every machine)");
    }
    loaded_ = std::move(loaded);
  }
  policy::Policy policy;
  std::string error;
  if (!policy::ParsePolicy(b.policy_text, &policy, &error)) Cluster::Abort("rank 0's policy: " + error);
  std::string mine;
  try {
    mine = RunShare(loaded_->robot, policy, b.scenarios, b.options, Cluster::rank(), Cluster::size(), {});
  } catch (const std::exception& e) {
    Cluster::Abort(std::string("evaluation runs: ") + e.what());
  }
  std::vector<std::string> ignored;
  Cluster::Gather(mine, &ignored);
  return true;
}

}  // namespace cascade::eval
