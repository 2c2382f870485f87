#include "cascade/es/evolution_strategy.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <random>
#include <utility>

namespace cascade::es {
namespace {

// splitmix64's finalizer (Steele et al.): a bijective 64-bit mix, so distinct inputs give
// distinct, well-spread seeds even for neighbouring (update, member) counters.
uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Seed of the noise stream `stream` at `update`. Chaining the mix (rather than adding the
// counters) keeps (update, stream) and (update + 1, stream - 1) apart.
uint64_t StreamSeed(uint64_t seed, uint64_t update, uint64_t stream) {
  return SplitMix64(SplitMix64(SplitMix64(seed) ^ update) ^ stream);
}

// Uniform in [0, 1) from the top 53 bits: exactly representable, identical everywhere.
double UnitUniform(std::mt19937_64& gen) { return static_cast<double>(gen() >> 11) * 0x1.0p-53; }

// Standard normals by Box-Muller on std::mt19937_64, whose output sequence the C++
// standard fixes. std::normal_distribution is not used because its algorithm differs
// between standard libraries, which would make runs (and remote workers) disagree.
void FillStandardNormal(uint64_t seed, double* out, size_t n) {
  std::mt19937_64 gen(seed);
  constexpr double kTwoPi = 6.283185307179586476925286766559;
  for (size_t i = 0; i < n; i += 2) {
    const double u1 = 1.0 - UnitUniform(gen);  // (0, 1], so log(u1) is finite.
    const double u2 = UnitUniform(gen);
    const double r = std::sqrt(-2.0 * std::log(u1));
    out[i] = r * std::cos(kTwoPi * u2);
    if (i + 1 < n) out[i + 1] = r * std::sin(kTwoPi * u2);
  }
}

double Norm(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s);
}

bool AllFinite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// Shortest text that reads back as the same double: "0.2", not "0.20000000000000001" or
// a rounded value that hides the difference from a valid one.
std::string ToText(double x) {
  char buffer[32];
  const std::to_chars_result r = std::to_chars(buffer, buffer + sizeof(buffer), x);
  return std::string(buffer, r.ptr);
}
std::string ToText(int x) { return std::to_string(x); }

// Builds "EsOptions.<name> <requirement> (got <value>)".
template <typename T>
bool Fail(std::string* error, const char* name, const char* requirement, T value) {
  if (error != nullptr) {
    *error = std::string("EsOptions.") + name + ' ' + requirement + " (got " + ToText(value) + ')';
  }
  return false;
}

bool InUnitOpen(double x) { return x >= 0 && x < 1; }           // [0, 1)
bool InDecayRange(double x) { return x > 0 && x <= 1; }         // (0, 1]

}  // namespace

bool EsOptions::Validate(std::string* error) const {
  // Written as negated "good" conditions so NaN, which fails every comparison, is rejected.
  if (population < 2) return Fail(error, "population", "must be >= 2", population);
  if (antithetic && population % 2 != 0) {
    return Fail(error, "population", "must be even when antithetic sampling is on", population);
  }
  if (!(std::isfinite(sigma) && sigma > 0)) return Fail(error, "sigma", "must be finite and > 0", sigma);
  if (!InDecayRange(sigma_decay)) return Fail(error, "sigma_decay", "must be in (0, 1]", sigma_decay);
  if (!(sigma_min >= 0 && sigma_min <= sigma)) {
    return Fail(error, "sigma_min", "must be in [0, sigma]", sigma_min);
  }
  if (!(std::isfinite(learning_rate) && learning_rate > 0)) {
    return Fail(error, "learning_rate", "must be finite and > 0", learning_rate);
  }
  if (!InDecayRange(learning_rate_decay)) {
    return Fail(error, "learning_rate_decay", "must be in (0, 1]", learning_rate_decay);
  }
  if (!(learning_rate_min >= 0 && learning_rate_min <= learning_rate)) {
    return Fail(error, "learning_rate_min", "must be in [0, learning_rate]", learning_rate_min);
  }
  if (optimizer != EsOptimizer::kAdam && optimizer != EsOptimizer::kSgd) {
    return Fail(error, "optimizer", "must be kAdam or kSgd", static_cast<int>(optimizer));
  }
  if (!InUnitOpen(momentum)) return Fail(error, "momentum", "must be in [0, 1)", momentum);
  if (!InUnitOpen(adam_beta1)) return Fail(error, "adam_beta1", "must be in [0, 1)", adam_beta1);
  if (!InUnitOpen(adam_beta2)) return Fail(error, "adam_beta2", "must be in [0, 1)", adam_beta2);
  if (!(std::isfinite(adam_epsilon) && adam_epsilon > 0)) {
    return Fail(error, "adam_epsilon", "must be finite and > 0", adam_epsilon);
  }
  if (!(std::isfinite(weight_decay) && weight_decay >= 0)) {
    return Fail(error, "weight_decay", "must be finite and >= 0", weight_decay);
  }
  return true;
}

std::vector<double> CenteredRanks(const std::vector<double>& fitness) {
  const size_t n = fitness.size();
  if (n < 2) return std::vector<double>(n, 0.0);
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return fitness[a] < fitness[b]; });
  std::vector<double> weights(n);
  const double scale = 1.0 / static_cast<double>(n - 1);
  for (size_t begin = 0; begin < n;) {
    size_t end = begin + 1;
    while (end < n && fitness[order[end]] == fitness[order[begin]]) ++end;
    // Ties get the mean of their ranks, so the weights do not depend on which tied member
    // comes first and a constant fitness gives no gradient at all.
    const double rank = 0.5 * static_cast<double>(begin + end - 1);
    for (size_t k = begin; k < end; ++k) weights[order[k]] = rank * scale - 0.5;
    begin = end;
  }
  return weights;
}

std::unique_ptr<EvolutionStrategy> EvolutionStrategy::Create(std::vector<double> initial_parameters,
                                                             const EsOptions& options, std::string* error) {
  if (!options.Validate(error)) return nullptr;
  if (initial_parameters.empty()) {
    *error = "EvolutionStrategy: initial parameters are empty";
    return nullptr;
  }
  for (size_t i = 0; i < initial_parameters.size(); ++i) {
    if (!std::isfinite(initial_parameters[i])) {
      *error = "EvolutionStrategy: initial parameter " + std::to_string(i) + " is not finite";
      return nullptr;
    }
  }
  return std::unique_ptr<EvolutionStrategy>(new EvolutionStrategy(std::move(initial_parameters), options));
}

EvolutionStrategy::EvolutionStrategy(std::vector<double> initial_parameters, const EsOptions& options)
    : options_(options), theta_(std::move(initial_parameters)) {
  const size_t d = theta_.size();
  adam_m_.assign(d, 0.0);
  adam_v_.assign(d, 0.0);
  sgd_velocity_.assign(d, 0.0);
  gradient_.assign(d, 0.0);
  sigma_ = options_.sigma;
  learning_rate_ = options_.learning_rate;
  const size_t n = static_cast<size_t>(options_.population);
  noise_.assign(n, std::vector<double>(d));
  candidates_.assign(n, std::vector<double>(d));
}

void EvolutionStrategy::FillPerturbation(uint64_t update, int member, double* out) const {
  if (member < 0 || member >= options_.population) {
    // Only a caller's bug gets here (members come from the population it configured).
    std::fprintf(stderr, "EvolutionStrategy: member %d is outside [0, %d)\n", member, options_.population);
    std::abort();
  }
  // An antithetic pair shares one stream; the odd member takes its mirror image.
  const uint64_t stream = static_cast<uint64_t>(options_.antithetic ? member / 2 : member);
  const size_t d = theta_.size();
  FillStandardNormal(StreamSeed(options_.seed, update, stream), out, d);
  if (options_.antithetic && member % 2 == 1) {
    for (size_t j = 0; j < d; ++j) out[j] = -out[j];
  }
}

std::vector<double> EvolutionStrategy::Perturbation(uint64_t update, int member) const {
  std::vector<double> eps(theta_.size());
  FillPerturbation(update, member, eps.data());
  return eps;
}

std::vector<double> EvolutionStrategy::Candidate(uint64_t update, int member) const {
  std::vector<double> x = Perturbation(update, member);
  for (size_t j = 0; j < x.size(); ++j) x[j] = theta_[j] + sigma_ * x[j];
  return x;
}

void EvolutionStrategy::GenerateCandidates() {
  if (candidates_ready_) return;
  const size_t d = theta_.size();
  for (int i = 0; i < options_.population; ++i) {
    std::vector<double>& eps = noise_[static_cast<size_t>(i)];
    std::vector<double>& x = candidates_[static_cast<size_t>(i)];
    FillPerturbation(update_, i, eps.data());
    for (size_t j = 0; j < d; ++j) x[j] = theta_[j] + sigma_ * eps[j];
  }
  candidates_ready_ = true;
}

const std::vector<std::vector<double>>& EvolutionStrategy::Ask() {
  GenerateCandidates();
  return candidates_;
}

bool EvolutionStrategy::Tell(const std::vector<double>& fitness, std::string* error) {
  const size_t n = static_cast<size_t>(options_.population);
  if (fitness.size() != n) {
    *error = "EvolutionStrategy::Tell: expected " + std::to_string(n) + " fitness values, got " +
             std::to_string(fitness.size());
    return false;
  }
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(fitness[i])) {
      *error = "EvolutionStrategy::Tell: fitness of member " + std::to_string(i) + " is not finite";
      return false;
    }
  }
  GenerateCandidates();
  const size_t d = theta_.size();

  UpdateStats stats;
  stats.update = update_;
  stats.sigma = sigma_;
  stats.learning_rate = learning_rate_;
  const auto best = std::max_element(fitness.begin(), fitness.end());  // First of equals.
  stats.best_member = static_cast<int>(best - fitness.begin());
  stats.max_fitness = *best;
  stats.min_fitness = *std::min_element(fitness.begin(), fitness.end());
  stats.mean_fitness = std::accumulate(fitness.begin(), fitness.end(), 0.0) / static_cast<double>(n);
  if (stats.max_fitness > best_fitness_) {
    best_fitness_ = stats.max_fitness;
    best_theta_ = candidates_[static_cast<size_t>(stats.best_member)];
  }

  std::vector<double> weights;
  if (options_.centered_rank) {
    weights = CenteredRanks(fitness);
  } else {
    // Subtracting the mean is a baseline: it leaves the expected gradient unchanged and
    // removes the part of the variance due to the fitness offset.
    weights.resize(n);
    for (size_t i = 0; i < n; ++i) weights[i] = fitness[i] - stats.mean_fitness;
  }

  std::fill(gradient_.begin(), gradient_.end(), 0.0);
  for (size_t i = 0; i < n; ++i) {
    const std::vector<double>& eps = noise_[i];
    for (size_t j = 0; j < d; ++j) gradient_[j] += weights[i] * eps[j];
  }
  const double scale = 1.0 / (static_cast<double>(n) * sigma_);
  for (size_t j = 0; j < d; ++j) gradient_[j] = gradient_[j] * scale - options_.weight_decay * theta_[j];
  stats.gradient_norm = Norm(gradient_);

  double step_sq = 0;
  if (options_.optimizer == EsOptimizer::kAdam) {
    // Bias-corrected step size as in Salimans et al.'s Adam; t counts steps from 1.
    const double t = static_cast<double>(update_ + 1);
    const double b1 = options_.adam_beta1;
    const double b2 = options_.adam_beta2;
    const double a = learning_rate_ * std::sqrt(1.0 - std::pow(b2, t)) / (1.0 - std::pow(b1, t));
    for (size_t j = 0; j < d; ++j) {
      const double g = gradient_[j];
      adam_m_[j] = b1 * adam_m_[j] + (1.0 - b1) * g;
      adam_v_[j] = b2 * adam_v_[j] + (1.0 - b2) * g * g;
      const double step = a * adam_m_[j] / (std::sqrt(adam_v_[j]) + options_.adam_epsilon);
      theta_[j] += step;
      step_sq += step * step;
    }
  } else {
    // Salimans et al.'s momentum form: velocity is an exponential average of the gradient,
    // so the momentum setting does not change the step's scale.
    const double mu = options_.momentum;
    for (size_t j = 0; j < d; ++j) {
      sgd_velocity_[j] = mu * sgd_velocity_[j] + (1.0 - mu) * gradient_[j];
      const double step = learning_rate_ * sgd_velocity_[j];
      theta_[j] += step;
      step_sq += step * step;
    }
  }
  stats.step_norm = std::sqrt(step_sq);

  sigma_ = std::max(sigma_ * options_.sigma_decay, options_.sigma_min);
  learning_rate_ = std::max(learning_rate_ * options_.learning_rate_decay, options_.learning_rate_min);
  ++update_;
  candidates_ready_ = false;
  last_stats_ = stats;
  return true;
}

bool EvolutionStrategy::RecordEvaluation(const std::vector<double>& parameters, double fitness, std::string* error) {
  if (parameters.size() != theta_.size()) {
    *error = "EvolutionStrategy::RecordEvaluation: expected " + std::to_string(theta_.size()) + " parameters, got " +
             std::to_string(parameters.size());
    return false;
  }
  if (fitness > best_fitness_) {  // False for NaN, which is therefore ignored.
    best_fitness_ = fitness;
    best_theta_ = parameters;
  }
  return true;
}

bool EvolutionStrategy::Optimize(const std::function<double(const std::vector<double>&)>& f, int updates,
                                 std::vector<double>* best, std::string* error) {
  // theta_ always has dimension() values, so recording it cannot fail.
  RecordEvaluation(theta_, f(theta_), error);
  std::vector<double> fitness(static_cast<size_t>(options_.population));
  for (int u = 0; u < updates; ++u) {
    const std::vector<std::vector<double>>& candidates = Ask();
    for (size_t i = 0; i < candidates.size(); ++i) fitness[i] = f(candidates[i]);
    if (!Tell(fitness, error)) return false;
    RecordEvaluation(theta_, f(theta_), error);
  }
  *best = best_theta_;
  return true;
}

EsState EvolutionStrategy::state() const {
  EsState s;
  s.theta = theta_;
  s.adam_m = adam_m_;
  s.adam_v = adam_v_;
  s.sgd_velocity = sgd_velocity_;
  s.sigma = sigma_;
  s.learning_rate = learning_rate_;
  s.update = update_;
  s.best_theta = best_theta_;
  s.best_fitness = best_fitness_;
  return s;
}

bool EvolutionStrategy::Restore(const EsState& s, std::string* error) {
  const size_t d = theta_.size();
  auto size_ok = [d, error](const char* name, const std::vector<double>& v) {
    if (v.size() != d) {
      *error = std::string("EvolutionStrategy::Restore: EsState.") + name + " has " + std::to_string(v.size()) +
               " values, expected " + std::to_string(d);
      return false;
    }
    if (!AllFinite(v)) {
      *error = std::string("EvolutionStrategy::Restore: EsState.") + name + " has a non-finite value";
      return false;
    }
    return true;
  };
  if (!size_ok("theta", s.theta) || !size_ok("adam_m", s.adam_m) || !size_ok("adam_v", s.adam_v) ||
      !size_ok("sgd_velocity", s.sgd_velocity) || (!s.best_theta.empty() && !size_ok("best_theta", s.best_theta))) {
    return false;
  }
  if (!(std::isfinite(s.sigma) && s.sigma > 0)) {
    *error = "EvolutionStrategy::Restore: EsState.sigma must be finite and > 0 (got " + ToText(s.sigma) + ")";
    return false;
  }
  if (!(std::isfinite(s.learning_rate) && s.learning_rate > 0)) {
    *error = "EvolutionStrategy::Restore: EsState.learning_rate must be finite and > 0 (got " +
             ToText(s.learning_rate) + ")";
    return false;
  }
  theta_ = s.theta;
  adam_m_ = s.adam_m;
  adam_v_ = s.adam_v;
  sgd_velocity_ = s.sgd_velocity;
  sigma_ = s.sigma;
  learning_rate_ = s.learning_rate;
  update_ = s.update;
  best_theta_ = s.best_theta;
  best_fitness_ = s.best_theta.empty() ? -std::numeric_limits<double>::infinity() : s.best_fitness;
  last_stats_ = UpdateStats{};
  candidates_ready_ = false;
  return true;
}

}  // namespace cascade::es
