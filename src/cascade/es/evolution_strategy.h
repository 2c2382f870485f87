// Evolution Strategies (Salimans et al. 2017, "Evolution Strategies as a Scalable
// Alternative to Reinforcement Learning") for maximizing a black-box function of a
// parameter vector. The optimizer sees only vectors of doubles: it knows nothing of
// robots, MuJoCo or episodes (docs/architecture.md).
//
// Every perturbation is a pure function of (seed, update, member), so a run does not
// depend on the order or the thread in which candidates are evaluated, and a remote
// worker can regenerate its candidate from those three numbers: workers exchange
// seeds and returns only, never parameter vectors.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace cascade::es {

/// The step rule applied to the ES gradient estimate.
enum class EsOptimizer {
  kAdam,  ///< Adam (Kingma & Ba) with bias correction, as in Salimans et al.'s code.
  kSgd,   ///< Gradient ascent, optionally with momentum (EsOptions::momentum).
};

/// Settings of an EvolutionStrategy. Defaults are the paper's Table 3 where it gives a value
/// and Salimans et al.'s otherwise. Check with Validate(); the constructor does.
struct EsOptions {
  /// Number of perturbations (= fitness evaluations) per update. With antithetic sampling
  /// they come in mirrored pairs, so the default 24 is 12 noise vectors, each used as +eps
  /// and -eps. Must be >= 2, and even when `antithetic` is true.
  int population = 24;
  double sigma = 0.1;              ///< Initial standard deviation of the perturbations.
  double sigma_decay = 0.9999;     ///< sigma *= sigma_decay after every update; in (0, 1].
  double sigma_min = 1e-4;         ///< sigma never decays below this; in [0, sigma].
  double learning_rate = 0.01;     ///< Initial step size of the optimizer.
  double learning_rate_decay = 0.9999;  ///< learning_rate *= this after every update; in (0, 1].
  double learning_rate_min = 1e-4;      ///< learning_rate never decays below this; in [0, learning_rate].
  /// Mirrored sampling: member 2k is theta + sigma*eps_k and member 2k+1 is theta - sigma*eps_k.
  bool antithetic = true;
  /// Centred-rank fitness shaping (CenteredRanks): the update depends only on the order
  /// of the fitness values, not their scale. When false the weights are fitness - mean.
  bool centered_rank = true;
  EsOptimizer optimizer = EsOptimizer::kAdam;  ///< Step rule.
  double momentum = 0;             ///< kSgd only: velocity = m*velocity + (1-m)*g; in [0, 1).
  double adam_beta1 = 0.9;         ///< kAdam: decay of the first-moment estimate; in [0, 1).
  double adam_beta2 = 0.999;       ///< kAdam: decay of the second-moment estimate; in [0, 1).
  double adam_epsilon = 1e-8;      ///< kAdam: added to sqrt(v) to avoid division by zero; > 0.
  /// L2 coefficient: the gradient estimate becomes g - weight_decay * theta (Salimans et al.'s
  /// l2coeff), pulling the parameters toward 0. >= 0.
  double weight_decay = 0;
  /// Fixes every perturbation. Always explicit, never taken from the clock; 0 is an
  /// ordinary seed.
  uint64_t seed = 1;

  /// Returns true when every option is in range; otherwise false and, if `error` is not
  /// null, a message naming the first bad option and its value.
  bool Validate(std::string* error) const;
};

/// Summary of one update, EvolutionStrategy::last_stats() after Tell (one row of a training log).
struct UpdateStats {
  uint64_t update = 0;        ///< Index of the update these numbers describe (0-based).
  double mean_fitness = 0;    ///< Mean of the population's fitness.
  double max_fitness = 0;     ///< Largest fitness in the population.
  double min_fitness = 0;     ///< Smallest fitness in the population.
  int best_member = 0;        ///< Member index with max_fitness (the first one on ties).
  double sigma = 0;           ///< sigma the candidates were sampled with (before decay).
  double learning_rate = 0;   ///< Step size used for this update (before decay).
  double gradient_norm = 0;   ///< Euclidean norm of the gradient estimate (after weight decay).
  double step_norm = 0;       ///< Euclidean norm of the change applied to theta.
};

/// Everything that changes during a run, so that a run can be checkpointed and resumed
/// bit for bit: EvolutionStrategy::state() then Restore() on a new instance built with the
/// same options continues exactly as the original would. Plain data; the caller serializes.
/// All vectors have the problem's dimension except best_theta, which is empty until a
/// fitness has been seen.
struct EsState {
  std::vector<double> theta;         ///< Current mean of the search distribution.
  std::vector<double> adam_m;        ///< Adam first-moment estimate (zeros under kSgd).
  std::vector<double> adam_v;        ///< Adam second-moment estimate (zeros under kSgd).
  std::vector<double> sgd_velocity;  ///< SGD momentum velocity (zeros under kAdam).
  double sigma = 0;                  ///< Current (decayed) perturbation scale.
  double learning_rate = 0;          ///< Current (decayed) step size.
  uint64_t update = 0;               ///< Number of completed updates; also the next noise index.
  std::vector<double> best_theta;    ///< Parameters of the best fitness seen so far.
  double best_fitness = -std::numeric_limits<double>::infinity();  ///< Best fitness seen so far.
};

/// Centred-rank fitness shaping: the smallest fitness maps to -0.5, the largest to +0.5,
/// the others linearly by rank in between; tied values share their mean rank, so equal
/// fitness gives equal weight (a flat function gives all zeros). The weights sum to 0 and
/// do not change under any strictly increasing transform of the fitness. Fewer than 2
/// values carry no order: all zeros.
std::vector<double> CenteredRanks(const std::vector<double>& fitness);

/// Evolution Strategies maximizing a black-box function f(theta), used either as an
/// ask/tell loop (the caller evaluates the candidates, possibly in parallel or on other
/// machines) or through the one-call Optimize().
///
///   std::unique_ptr<EvolutionStrategy> es = EvolutionStrategy::Create(x0, options, &error);
///   for (int u = 0; u < updates; ++u) {
///     const auto& candidates = es->Ask();
///     std::vector<double> fitness(candidates.size());
///     for (size_t i = 0; i < candidates.size(); ++i) fitness[i] = f(candidates[i]);
///     if (!es->Tell(fitness, &error)) ...;
///   }
///
/// Errors follow the library's one model (docs/architecture.md, "Errors"): what can fail on
/// its input returns false (or null) with one line in `*error` and changes nothing; a broken
/// precondition that only a caller's bug can cause (a member index out of range) aborts
/// with a message. Nothing throws. Const methods do not modify shared state and may be
/// called from several threads.
class EvolutionStrategy {
 public:
  /// Starts the search at `initial_parameters`; null with `*error` when the options do not
  /// validate, or the parameters are empty or not finite.
  static std::unique_ptr<EvolutionStrategy> Create(std::vector<double> initial_parameters, const EsOptions& options,
                                                   std::string* error);

  /// The population of the current update: options().population vectors, member i being
  /// theta() + sigma() * Perturbation(update(), i). The reference stays valid (and the
  /// contents unchanged) until the next Tell() or Restore().
  const std::vector<std::vector<double>>& Ask();

  /// Takes one fitness per member of Ask()'s population, same order (the order in which
  /// they were computed does not matter), and performs one update: shaped weights w_i,
  /// gradient g = 1/(n sigma) sum_i w_i eps_i - weight_decay * theta, an Adam or SGD step of
  /// size learning_rate along g, then sigma and learning_rate decay toward their minimums.
  /// Also updates the best candidate seen; last_stats() describes the update. False with
  /// `*error` when the size is not options().population or a value is not finite; nothing
  /// changes in that case.
  bool Tell(const std::vector<double>& fitness, std::string* error);

  /// Records a fitness the caller computed for any parameter vector (typically f(theta())
  /// without noise), so best_theta() can include points other than candidates. False with
  /// `*error` when the size differs from dimension(); ignores NaN.
  bool RecordEvaluation(const std::vector<double>& parameters, double fitness, std::string* error);

  /// Runs `updates` ask/evaluate/tell rounds with `f` (evaluated sequentially) and also
  /// evaluates theta() before the first and after every update, which costs one extra call
  /// per update. `*best` gets the best parameters seen, candidates and means alike; false
  /// with `*error` when `f` returned a non-finite value for a candidate.
  bool Optimize(const std::function<double(const std::vector<double>&)>& f, int updates, std::vector<double>* best,
                std::string* error);

  /// The unit-variance noise of `member` at `update` (sign included: -eps for the odd member
  /// of an antithetic pair). A pure function of (options().seed, update, member): any
  /// process with the same options and dimension regenerates it bit for bit, in any order.
  /// Needs 0 <= member < options().population (else a bug: it aborts).
  std::vector<double> Perturbation(uint64_t update, int member) const;

  /// Writes Perturbation(update, member) into `out`, which must hold dimension() doubles;
  /// allocates nothing.
  void FillPerturbation(uint64_t update, int member, double* out) const;

  /// theta() + sigma() * Perturbation(update, member). With update == update() this is
  /// Ask()[member]; a worker that has replayed the run to the current update rebuilds its
  /// candidate from (update, member) alone.
  std::vector<double> Candidate(uint64_t update, int member) const;

  /// Copy of everything that changes during the run (see EsState).
  EsState state() const;

  /// Continues from a saved state. False with `*error` (leaving this instance unchanged)
  /// when the vector sizes differ from dimension() or a scalar is out of range.
  bool Restore(const EsState& state, std::string* error);

  /// Current mean of the search distribution (dimension() values).
  const std::vector<double>& theta() const { return theta_; }
  /// Current perturbation standard deviation.
  double sigma() const { return sigma_; }
  /// Current step size.
  double learning_rate() const { return learning_rate_; }
  /// Number of completed updates (Tell calls); the index of the noise Ask() uses.
  uint64_t update() const { return update_; }
  /// Best fitness seen by Tell or RecordEvaluation; -infinity before any.
  double best_fitness() const { return best_fitness_; }
  /// Parameters that scored best_fitness(); empty before any fitness was seen.
  const std::vector<double>& best_theta() const { return best_theta_; }
  /// Number of parameters.
  int dimension() const { return static_cast<int>(theta_.size()); }
  /// The validated options this instance runs with.
  const EsOptions& options() const { return options_; }
  /// Statistics of the last Tell(); all zeros before the first.
  const UpdateStats& last_stats() const { return last_stats_; }

 private:
  EvolutionStrategy(std::vector<double> initial_parameters, const EsOptions& options);
  // Fills noise_ and candidates_ for update_ unless they already are.
  void GenerateCandidates();

  EsOptions options_;
  std::vector<double> theta_;
  std::vector<double> adam_m_;
  std::vector<double> adam_v_;
  std::vector<double> sgd_velocity_;
  double sigma_ = 0;
  double learning_rate_ = 0;
  uint64_t update_ = 0;
  std::vector<double> best_theta_;
  double best_fitness_ = -std::numeric_limits<double>::infinity();
  UpdateStats last_stats_;

  // Cache of the current update's population, so Tell() does not regenerate the noise.
  // noise_[i] is Perturbation(update_, i); candidates_[i] = theta_ + sigma_ * noise_[i].
  bool candidates_ready_ = false;
  std::vector<std::vector<double>> noise_;
  std::vector<std::vector<double>> candidates_;
  std::vector<double> gradient_;  // Scratch for Tell(), kept to avoid reallocating.
};

}  // namespace cascade::es
