// Tests for cascade::es::EvolutionStrategy on standard test functions (sphere, Rosenbrock,
// Rastrigin) and for the properties training relies on: determinism from the seed alone,
// regenerable perturbations, fitness shaping, decay schedules and exact resume.
#include "cascade/es/evolution_strategy.h"
#include "cascade/math/angle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

namespace cascade::es {
namespace {

using Vec = std::vector<double>;
using Objective = std::function<double(const Vec&)>;

using math::kPi;

// Maximized forms (the ES maximizes): each has its optimum value 0.
double Sphere(const Vec& x) { return -std::inner_product(x.begin(), x.end(), x.begin(), 0.0); }

double Rosenbrock(const Vec& x) {
  const double a = 1 - x[0];
  const double b = x[1] - x[0] * x[0];
  return -(a * a + 100 * b * b);
}

double Rastrigin(const Vec& x) {
  double f = 10.0 * static_cast<double>(x.size());
  for (double v : x) f += v * v - 10 * std::cos(2 * kPi * v);
  return -f;
}

// Bitwise comparison: "same result" here means the same bits, not merely close.
bool BitEqual(const Vec& a, const Vec& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// A strategy that must start; the test program stops when it does not.
std::unique_ptr<EvolutionStrategy> Make(Vec x0, const EsOptions& options) {
  std::string error;
  std::unique_ptr<EvolutionStrategy> es = EvolutionStrategy::Create(std::move(x0), options, &error);
  if (!es) {
    ADD_FAILURE() << error;
    std::abort();
  }
  return es;
}

// Tell that must succeed; the update's statistics.
UpdateStats Tell(EvolutionStrategy& es, const Vec& fitness) {
  std::string error;
  EXPECT_TRUE(es.Tell(fitness, &error)) << error;
  return es.last_stats();
}

// One ask/evaluate/tell round, evaluating members in reverse when asked to.
UpdateStats Step(EvolutionStrategy& es, const Objective& f, bool reverse = false) {
  const std::vector<Vec>& candidates = es.Ask();
  Vec fitness(candidates.size());
  for (size_t k = 0; k < candidates.size(); ++k) {
    const size_t i = reverse ? candidates.size() - 1 - k : k;
    fitness[i] = f(candidates[i]);
  }
  return Tell(es, fitness);
}

void RunUpdates(EvolutionStrategy& es, const Objective& f, int updates) {
  for (int u = 0; u < updates; ++u) Step(es, f);
}

double Distance(const Vec& a, const Vec& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

EsOptions SphereOptions() {
  EsOptions o;  // Table 3 defaults otherwise (population 24, Adam).
  o.learning_rate = 0.05;
  o.sigma = 0.1;
  return o;
}

// --- Standard functions -------------------------------------------------------------

TEST(EvolutionStrategyTest, SphereReachesOptimumWithinBudget) {
  // 10-D from 3 in every coordinate: f(x0) = -90. With seed 1 the mean first exceeds
  // -1e-3 at update 148; the budget of 300 leaves about a factor two.
  const std::unique_ptr<EvolutionStrategy> es_owner = Make(Vec(10, 3.0), SphereOptions());
  EvolutionStrategy& es = *es_owner;
  int reached = -1;
  for (int u = 1; u <= 300 && reached < 0; ++u) {
    Step(es, Sphere);
    if (Sphere(es.theta()) > -1e-3) reached = u;
  }
  EXPECT_GT(reached, 0) << "f(theta) = " << Sphere(es.theta()) << " after 300 updates";
}

TEST(EvolutionStrategyTest, OptimizeReturnsBestParametersSeen) {
  const std::unique_ptr<EvolutionStrategy> es_owner = Make(Vec(10, 3.0), SphereOptions());
  EvolutionStrategy& es = *es_owner;
  int calls = 0;
  Vec best;
  std::string error;
  ASSERT_TRUE(es.Optimize(
      [&](const Vec& x) {
        ++calls;
        return Sphere(x);
      },
      300, &best, &error))
      << error;
  EXPECT_EQ(es.update(), 300u);
  EXPECT_EQ(calls, 300 * 24 + 301);  // The population each update, plus theta 301 times.
  EXPECT_TRUE(BitEqual(best, es.best_theta()));
  EXPECT_EQ(Sphere(best), es.best_fitness());
  EXPECT_GT(es.best_fitness(), -1e-3);
}

TEST(EvolutionStrategyTest, RosenbrockConvergesToOneOne) {
  // The narrow curved valley needs sigma to shrink: Gaussian smoothing with a fixed
  // sigma = 0.05 moves the smoothed optimum to x ~ 0.5, so sigma decays by 0.995 per
  // update (to 1e-3). Adam then still zig-zags along the valley for a while: seed 1 is
  // 0.08 from (1, 1) after 500 updates and 0.001 after 1000 (seeds 0-7: at most 0.03).
  EsOptions o;
  o.population = 50;
  o.sigma = 0.05;
  o.sigma_decay = 0.995;
  o.sigma_min = 1e-3;
  o.learning_rate = 0.02;
  o.learning_rate_decay = 0.999;
  const std::unique_ptr<EvolutionStrategy> es_owner = Make({-1.2, 1.0}, o);
  EvolutionStrategy& es = *es_owner;
  RunUpdates(es, Rosenbrock, 1000);
  EXPECT_LT(Distance(es.theta(), {1.0, 1.0}), 0.05) << "theta = (" << es.theta()[0] << ", " << es.theta()[1] << ")";
}

TEST(EvolutionStrategyTest, RastriginLargeSigmaEscapesLocalOptima) {
  // A large sigma smooths the cosine ripples away (their amplitude is scaled by
  // exp(-2 pi^2 sigma^2) ~ 0.007 at sigma = 0.5), so the ES follows the quadratic bowl to
  // the global optimum 0 while sigma slowly shrinks. Seed 1 reaches f ~ 0.001 after 1000
  // updates; the bound is 1.
  EsOptions o;
  o.population = 50;
  o.sigma = 0.5;
  o.sigma_decay = 0.9995;
  o.sigma_min = 1e-3;
  o.learning_rate = 0.05;
  o.learning_rate_decay = 0.999;
  o.learning_rate_min = 1e-3;
  const Vec x0(5, 2.5);
  const std::unique_ptr<EvolutionStrategy> es_owner = Make(x0, o);
  EvolutionStrategy& es = *es_owner;
  RunUpdates(es, Rastrigin, 1000);
  EXPECT_GT(Rastrigin(es.theta()), -1.0);

  // Plain gradient ascent from the same start stops in the nearest local optimum (about
  // 2 in every coordinate, f ~ -20): the comparison the ES is meant to win.
  Vec x = x0;
  for (int k = 0; k < 5000; ++k) {
    for (double& v : x) v -= 1e-3 * (2 * v + 20 * kPi * std::sin(2 * kPi * v));
  }
  EXPECT_LT(Rastrigin(x), -10.0);
}

// --- Determinism --------------------------------------------------------------------

TEST(EvolutionStrategyTest, SameSeedGivesBitIdenticalTheta) {
  const std::unique_ptr<EvolutionStrategy> a_owner = Make(Vec(10, 3.0), SphereOptions());
  EvolutionStrategy& a = *a_owner;
  const std::unique_ptr<EvolutionStrategy> b_owner = Make(Vec(10, 3.0), SphereOptions());
  EvolutionStrategy& b = *b_owner;
  RunUpdates(a, Sphere, 50);
  RunUpdates(b, Sphere, 50);
  EXPECT_TRUE(BitEqual(a.theta(), b.theta()));
}

TEST(EvolutionStrategyTest, EvaluationOrderDoesNotMatter) {
  const std::unique_ptr<EvolutionStrategy> forward_owner = Make(Vec(10, 3.0), SphereOptions());
  EvolutionStrategy& forward = *forward_owner;
  const std::unique_ptr<EvolutionStrategy> reverse_owner = Make(Vec(10, 3.0), SphereOptions());
  EvolutionStrategy& reverse = *reverse_owner;
  for (int u = 0; u < 50; ++u) {
    Step(forward, Sphere, /*reverse=*/false);
    Step(reverse, Sphere, /*reverse=*/true);
  }
  EXPECT_TRUE(BitEqual(forward.theta(), reverse.theta()));

  // No generator state is shared between members: asking for them backwards (as threads
  // finishing in any order would) regenerates the same noise.
  const int n = forward.options().population;
  std::vector<Vec> backwards(static_cast<size_t>(n));
  for (int i = n - 1; i >= 0; --i) backwards[static_cast<size_t>(i)] = forward.Perturbation(7, i);
  for (int i = 0; i < n; ++i) EXPECT_TRUE(BitEqual(backwards[static_cast<size_t>(i)], forward.Perturbation(7, i)));
}

TEST(EvolutionStrategyTest, DifferentSeedGivesDifferentTheta) {
  EsOptions other = SphereOptions();
  other.seed = 2;
  const std::unique_ptr<EvolutionStrategy> a_owner = Make(Vec(10, 3.0), SphereOptions());
  EvolutionStrategy& a = *a_owner;
  const std::unique_ptr<EvolutionStrategy> b_owner = Make(Vec(10, 3.0), other);
  EvolutionStrategy& b = *b_owner;
  RunUpdates(a, Sphere, 50);
  RunUpdates(b, Sphere, 50);
  EXPECT_FALSE(BitEqual(a.theta(), b.theta()));
}

TEST(EvolutionStrategyTest, SeedZeroIsAnOrdinaryReproducibleSeed) {
  EsOptions zero = SphereOptions();
  zero.seed = 0;
  const std::unique_ptr<EvolutionStrategy> a_owner = Make(Vec(10, 3.0), zero);
  EvolutionStrategy& a = *a_owner;
  const std::unique_ptr<EvolutionStrategy> b_owner = Make(Vec(10, 3.0), zero);
  EvolutionStrategy& b = *b_owner;
  const std::unique_ptr<EvolutionStrategy> one_owner = Make(Vec(10, 3.0), SphereOptions());
  EvolutionStrategy& one = *one_owner;
  EXPECT_TRUE(BitEqual(a.Perturbation(0, 0), b.Perturbation(0, 0)));
  EXPECT_FALSE(BitEqual(a.Perturbation(0, 0), one.Perturbation(0, 0)));
}

TEST(EvolutionStrategyTest, PerturbationRegeneratesAskedCandidates) {
  const std::unique_ptr<EvolutionStrategy> es_owner = Make(Vec(10, 3.0), SphereOptions());
  EvolutionStrategy& es = *es_owner;
  // A "remote worker": a fresh instance that has seen none of the run.
  const std::unique_ptr<EvolutionStrategy> worker_owner = Make(Vec(10, 0.0), SphereOptions());
  const EvolutionStrategy& worker = *worker_owner;
  for (int u = 0; u < 5; ++u) {
    const std::vector<Vec> candidates = es.Ask();
    for (int i = 0; i < es.options().population; ++i) {
      const Vec eps = es.Perturbation(es.update(), i);
      Vec expected(eps.size());
      for (size_t j = 0; j < eps.size(); ++j) expected[j] = es.theta()[j] + es.sigma() * eps[j];
      EXPECT_TRUE(BitEqual(candidates[static_cast<size_t>(i)], expected)) << "update " << u << " member " << i;
      EXPECT_TRUE(BitEqual(es.Candidate(es.update(), i), expected));
      EXPECT_TRUE(BitEqual(worker.Perturbation(es.update(), i), eps));
    }
    Step(es, Sphere);
  }
  // A member outside the population is a caller's bug: it aborts, naming the member.
  EXPECT_DEATH(es.Perturbation(0, 24), "member 24 is outside \\[0, 24\\)");
  EXPECT_DEATH(es.Perturbation(0, -1), "member -1 is outside");
}

TEST(EvolutionStrategyTest, PerturbationsAreStandardNormal) {
  // 24 members x 1000 coordinates of one update: mean ~0 and variance ~1 (the standard
  // errors are 0.009 and 0.013 for the 12 independent vectors).
  const std::unique_ptr<EvolutionStrategy> es_owner = Make(Vec(1000, 0.0), EsOptions{});
  const EvolutionStrategy& es = *es_owner;
  double sum = 0;
  double sum_sq = 0;
  for (int i = 0; i < 24; i += 2) {
    for (double e : es.Perturbation(3, i)) {
      sum += e;
      sum_sq += e * e;
    }
  }
  EXPECT_NEAR(sum / 12000, 0.0, 0.04);
  EXPECT_NEAR(sum_sq / 12000, 1.0, 0.06);
}

TEST(EvolutionStrategyTest, AntitheticPairsAreSymmetricAroundTheta) {
  const std::unique_ptr<EvolutionStrategy> es_owner = Make({0.3, -1.0, 2.0, 5.0}, EsOptions{});
  EvolutionStrategy& es = *es_owner;
  Step(es, Sphere);  // Away from the initial state.
  const std::vector<Vec>& c = es.Ask();
  for (size_t k = 0; 2 * k + 1 < c.size(); ++k) {
    Vec minus = es.Perturbation(es.update(), static_cast<int>(2 * k + 1));
    for (double& e : minus) e = -e;
    EXPECT_TRUE(BitEqual(minus, es.Perturbation(es.update(), static_cast<int>(2 * k))));
    for (size_t j = 0; j < es.theta().size(); ++j) {
      EXPECT_NEAR(0.5 * (c[2 * k][j] + c[2 * k + 1][j]), es.theta()[j], 1e-12);
      EXPECT_NE(c[2 * k][j], es.theta()[j]);
    }
  }

  // Without antithetic sampling consecutive members are independent.
  EsOptions plain;
  plain.antithetic = false;
  const std::unique_ptr<EvolutionStrategy> independent_owner = Make({0.3, -1.0, 2.0, 5.0}, plain);
  const EvolutionStrategy& independent = *independent_owner;
  Vec minus = independent.Perturbation(0, 1);
  for (double& e : minus) e = -e;
  EXPECT_FALSE(BitEqual(minus, independent.Perturbation(0, 0)));
}

// --- Fitness shaping ----------------------------------------------------------------

TEST(CenteredRanksTest, WeightsLieInHalfIntervalAndSumToZero) {
  const Vec fitness = {3.0, -1e6, 42.0, 0.5, 7.0, -2.0, 1e9};
  const Vec w = CenteredRanks(fitness);
  ASSERT_EQ(w.size(), fitness.size());
  for (double v : w) {
    EXPECT_GE(v, -0.5);
    EXPECT_LE(v, 0.5);
  }
  EXPECT_DOUBLE_EQ(w[1], -0.5);  // Smallest.
  EXPECT_DOUBLE_EQ(w[6], 0.5);   // Largest.
  EXPECT_DOUBLE_EQ(w[3], -0.5 + 2.0 / 6);  // Third smallest: rank 2 of 0..6.
  EXPECT_NEAR(std::accumulate(w.begin(), w.end(), 0.0), 0.0, 1e-12);
}

TEST(CenteredRanksTest, TiesShareTheirMeanRank) {
  const Vec w = CenteredRanks({1.0, 5.0, 1.0, 9.0});
  EXPECT_DOUBLE_EQ(w[0], w[2]);
  EXPECT_DOUBLE_EQ(w[0], -0.5 + 0.5 / 3);  // Ranks 0 and 1 averaged, over n - 1 = 3.
  EXPECT_EQ(CenteredRanks(Vec(6, 2.5)), Vec(6, 0.0));
  EXPECT_EQ(CenteredRanks({1.0}), Vec{0.0});  // One value has no order.
  EXPECT_TRUE(CenteredRanks({}).empty());
}

TEST(CenteredRanksTest, MonotoneTransformOfFitnessGivesIdenticalUpdates) {
  const std::unique_ptr<EvolutionStrategy> plain_owner = Make(Vec(10, 3.0), SphereOptions());
  EvolutionStrategy& plain = *plain_owner;
  const std::unique_ptr<EvolutionStrategy> scaled_owner = Make(Vec(10, 3.0), SphereOptions());
  EvolutionStrategy& scaled = *scaled_owner;
  RunUpdates(plain, Sphere, 30);
  RunUpdates(scaled, [](const Vec& x) { return 10 * Sphere(x) + 3; }, 30);
  EXPECT_TRUE(BitEqual(plain.theta(), scaled.theta()));

  // Without the shaping the raw scale reaches the gradient, so the same pair differs.
  EsOptions raw = SphereOptions();
  raw.centered_rank = false;
  raw.optimizer = EsOptimizer::kSgd;
  raw.learning_rate = 1e-4;
  const std::unique_ptr<EvolutionStrategy> raw_plain_owner = Make(Vec(10, 3.0), raw);
  EvolutionStrategy& raw_plain = *raw_plain_owner;
  const std::unique_ptr<EvolutionStrategy> raw_scaled_owner = Make(Vec(10, 3.0), raw);
  EvolutionStrategy& raw_scaled = *raw_scaled_owner;
  RunUpdates(raw_plain, Sphere, 5);
  RunUpdates(raw_scaled, [](const Vec& x) { return 10 * Sphere(x) + 3; }, 5);
  EXPECT_FALSE(BitEqual(raw_plain.theta(), raw_scaled.theta()));
}

// --- Schedules, statistics, state ---------------------------------------------------

TEST(EvolutionStrategyTest, SigmaAndLearningRateDecayAndStopAtMinimum) {
  EsOptions o;
  o.sigma = 0.1;
  o.sigma_decay = 0.5;
  o.sigma_min = 0.01;
  o.learning_rate = 0.2;
  o.learning_rate_decay = 0.8;
  o.learning_rate_min = 0.1;
  const std::unique_ptr<EvolutionStrategy> es_owner = Make(Vec(3, 1.0), o);
  EvolutionStrategy& es = *es_owner;
  const Vec sigma = {0.1, 0.05, 0.025, 0.0125, 0.01, 0.01, 0.01};
  const Vec rate = {0.2, 0.16, 0.128, 0.1024, 0.1, 0.1, 0.1};
  for (size_t u = 0; u < sigma.size(); ++u) {
    EXPECT_DOUBLE_EQ(es.sigma(), sigma[u]) << "update " << u;
    EXPECT_DOUBLE_EQ(es.learning_rate(), rate[u]) << "update " << u;
    const UpdateStats s = Step(es, Sphere);
    EXPECT_DOUBLE_EQ(s.sigma, sigma[u]);  // Stats report the values the update used.
    EXPECT_DOUBLE_EQ(s.learning_rate, rate[u]);
  }

  // The Table 3 defaults: one update multiplies both by 0.9999.
  const std::unique_ptr<EvolutionStrategy> table3_owner = Make(Vec(3, 1.0), EsOptions{});
  EvolutionStrategy& table3 = *table3_owner;
  Step(table3, Sphere);
  EXPECT_DOUBLE_EQ(table3.sigma(), 0.1 * 0.9999);
  EXPECT_DOUBLE_EQ(table3.learning_rate(), 0.01 * 0.9999);
}

TEST(EvolutionStrategyTest, TellReportsFitnessStatisticsAndBest) {
  const std::unique_ptr<EvolutionStrategy> es_owner = Make(Vec(2, 0.0), EsOptions{});
  EvolutionStrategy& es = *es_owner;
  Vec fitness(24);
  for (size_t i = 0; i < fitness.size(); ++i) fitness[i] = static_cast<double>(i % 5) - 1.0;  // -1..3.
  const Vec best_candidate = es.Ask()[4];  // First member with the maximum, 3.
  const UpdateStats s = Tell(es, fitness);
  EXPECT_EQ(s.update, 0u);
  EXPECT_EQ(es.update(), 1u);
  EXPECT_DOUBLE_EQ(s.max_fitness, 3.0);
  EXPECT_DOUBLE_EQ(s.min_fitness, -1.0);
  EXPECT_DOUBLE_EQ(s.mean_fitness, std::accumulate(fitness.begin(), fitness.end(), 0.0) / 24);
  EXPECT_EQ(s.best_member, 4);
  EXPECT_GT(s.gradient_norm, 0.0);
  EXPECT_GT(s.step_norm, 0.0);
  EXPECT_EQ(es.last_stats().best_member, 4);
  EXPECT_EQ(es.best_fitness(), 3.0);
  EXPECT_TRUE(BitEqual(es.best_theta(), best_candidate));
}

TEST(EvolutionStrategyTest, RestoredStateResumesBitIdentically) {
  const std::unique_ptr<EvolutionStrategy> original_owner = Make(Vec(10, 3.0), SphereOptions());
  EvolutionStrategy& original = *original_owner;
  RunUpdates(original, Sphere, 20);
  const EsState saved = original.state();
  RunUpdates(original, Sphere, 20);

  const std::unique_ptr<EvolutionStrategy> resumed_owner = Make(Vec(10, 3.0), SphereOptions());
  EvolutionStrategy& resumed = *resumed_owner;
  std::string error;
  ASSERT_TRUE(resumed.Restore(saved, &error)) << error;
  EXPECT_EQ(resumed.update(), 20u);
  RunUpdates(resumed, Sphere, 20);
  EXPECT_TRUE(BitEqual(resumed.theta(), original.theta()));
  EXPECT_TRUE(BitEqual(resumed.best_theta(), original.best_theta()));
  EXPECT_EQ(resumed.best_fitness(), original.best_fitness());
  EXPECT_EQ(resumed.sigma(), original.sigma());
  EXPECT_EQ(resumed.learning_rate(), original.learning_rate());
}

TEST(EvolutionStrategyTest, RestoreRejectsMismatchedState) {
  const std::unique_ptr<EvolutionStrategy> es_owner = Make(Vec(10, 3.0), SphereOptions());
  EvolutionStrategy& es = *es_owner;
  EsState bad = es.state();
  bad.adam_v.pop_back();
  std::string error;
  EXPECT_FALSE(es.Restore(bad, &error)) << "Restore accepted a short adam_v";
  EXPECT_NE(error.find("adam_v"), std::string::npos) << error;
  bad = es.state();
  bad.sigma = 0;
  error.clear();
  EXPECT_FALSE(es.Restore(bad, &error));
  EXPECT_NE(error.find("sigma"), std::string::npos) << error;
  EXPECT_EQ(es.update(), 0u);
  EXPECT_EQ(es.sigma(), 0.1);  // Unchanged by the failed restores.
}

// --- Optimizers and weight decay ----------------------------------------------------

TEST(EvolutionStrategyTest, SgdAndAdamBothImproveSphere) {
  // From f = -90, 100 updates each; seed 1 ends at -0.02 (Adam), -3e-4 (SGD) and -0.03
  // (SGD, momentum 0.9).
  for (EsOptimizer optimizer : {EsOptimizer::kAdam, EsOptimizer::kSgd}) {
    EsOptions o = SphereOptions();
    o.optimizer = optimizer;
    const std::unique_ptr<EvolutionStrategy> es_owner = Make(Vec(10, 3.0), o);
    EvolutionStrategy& es = *es_owner;
    RunUpdates(es, Sphere, 100);
    EXPECT_GT(Sphere(es.theta()), -1.0) << (optimizer == EsOptimizer::kAdam ? "Adam" : "SGD");
  }
  EsOptions momentum = SphereOptions();
  momentum.optimizer = EsOptimizer::kSgd;
  momentum.momentum = 0.9;
  const std::unique_ptr<EvolutionStrategy> es_owner = Make(Vec(10, 3.0), momentum);
  EvolutionStrategy& es = *es_owner;
  RunUpdates(es, Sphere, 100);
  EXPECT_GT(Sphere(es.theta()), -1.0) << "SGD with momentum";
}

TEST(EvolutionStrategyTest, WeightDecayPullsThetaTowardZeroOnFlatFunction) {
  // A constant fitness ties every member, so the shaped weights are all 0 and the only
  // gradient is -weight_decay * theta: SGD then shrinks theta by (1 - lr * wd) per update.
  const auto flat = [](const Vec&) { return 1.0; };
  const Vec x0 = {2.0, -4.0, 0.5};
  EsOptions o;
  o.optimizer = EsOptimizer::kSgd;
  o.learning_rate = 0.1;
  o.learning_rate_decay = 1.0;
  o.weight_decay = 0.5;
  const std::unique_ptr<EvolutionStrategy> sgd_owner = Make(x0, o);
  EvolutionStrategy& sgd = *sgd_owner;
  RunUpdates(sgd, flat, 10);
  for (size_t j = 0; j < x0.size(); ++j) EXPECT_NEAR(sgd.theta()[j], x0[j] * std::pow(0.95, 10), 1e-12);

  o.optimizer = EsOptimizer::kAdam;
  o.learning_rate = 0.01;  // Adam moves ~lr per update whatever the gradient's size.
  const std::unique_ptr<EvolutionStrategy> adam_owner = Make(x0, o);
  EvolutionStrategy& adam = *adam_owner;
  RunUpdates(adam, flat, 10);
  for (size_t j = 0; j < x0.size(); ++j) {
    EXPECT_LT(std::abs(adam.theta()[j]), std::abs(x0[j]));
    EXPECT_EQ(std::signbit(adam.theta()[j]), std::signbit(x0[j]));  // Toward 0, not past it.
  }

  o.weight_decay = 0;  // And without decay a flat function moves nothing.
  const std::unique_ptr<EvolutionStrategy> none_owner = Make(x0, o);
  EvolutionStrategy& none = *none_owner;
  RunUpdates(none, flat, 10);
  EXPECT_TRUE(BitEqual(none.theta(), x0));
}

// --- Validation ---------------------------------------------------------------------

TEST(EsOptionsTest, DefaultsAreTable3AndValid) {
  const EsOptions o;
  EXPECT_EQ(o.population, 24);
  EXPECT_EQ(o.sigma, 0.1);
  EXPECT_EQ(o.sigma_decay, 0.9999);
  EXPECT_EQ(o.sigma_min, 1e-4);
  EXPECT_EQ(o.learning_rate, 0.01);
  EXPECT_EQ(o.learning_rate_decay, 0.9999);
  EXPECT_EQ(o.learning_rate_min, 1e-4);
  EXPECT_TRUE(o.antithetic);
  EXPECT_TRUE(o.centered_rank);
  std::string error;
  EXPECT_TRUE(o.Validate(&error)) << error;
  EXPECT_TRUE(o.Validate(nullptr));
}

TEST(EsOptionsTest, InvalidOptionsAreRejectedNamingTheOption) {
  struct Case {
    std::function<void(EsOptions&)> mutate;
    std::string expected;  // Must appear in the message: the option and the bad value.
  };
  const std::vector<Case> cases = {
      {[](EsOptions& o) { o.population = 1; }, "EsOptions.population must be >= 2 (got 1)"},
      {[](EsOptions& o) { o.population = 23; }, "EsOptions.population must be even"},
      {[](EsOptions& o) { o.sigma = -0.5; }, "EsOptions.sigma must be finite and > 0 (got -0.5)"},
      {[](EsOptions& o) { o.sigma = NAN; }, "EsOptions.sigma "},
      {[](EsOptions& o) { o.sigma_decay = 1.5; }, "EsOptions.sigma_decay must be in (0, 1] (got 1.5)"},
      {[](EsOptions& o) { o.sigma_min = 0.2; }, "EsOptions.sigma_min must be in [0, sigma] (got 0.2)"},
      {[](EsOptions& o) { o.learning_rate = 0; }, "EsOptions.learning_rate must be finite and > 0 (got 0)"},
      {[](EsOptions& o) { o.learning_rate_decay = 0; }, "EsOptions.learning_rate_decay "},
      {[](EsOptions& o) { o.learning_rate_min = -1; }, "EsOptions.learning_rate_min "},
      {[](EsOptions& o) { o.momentum = 1; }, "EsOptions.momentum must be in [0, 1) (got 1)"},
      {[](EsOptions& o) { o.adam_beta1 = -0.1; }, "EsOptions.adam_beta1 "},
      {[](EsOptions& o) { o.adam_beta2 = 1; }, "EsOptions.adam_beta2 "},
      {[](EsOptions& o) { o.adam_epsilon = 0; }, "EsOptions.adam_epsilon "},
      {[](EsOptions& o) { o.weight_decay = -1e-3; }, "EsOptions.weight_decay must be finite and >= 0 (got -0.001)"},
      {[](EsOptions& o) { o.optimizer = static_cast<EsOptimizer>(7); }, "EsOptions.optimizer "},
  };
  for (const Case& c : cases) {
    EsOptions o;
    c.mutate(o);
    std::string error;
    EXPECT_FALSE(o.Validate(&error)) << c.expected;
    EXPECT_NE(error.find(c.expected), std::string::npos) << "message: " << error;
    std::string create_error;
    EXPECT_EQ(EvolutionStrategy::Create(Vec(3, 0.0), o, &create_error), nullptr) << "Create accepted: " << c.expected;
    EXPECT_EQ(create_error, error);
  }

  // An odd population is fine without antithetic sampling.
  EsOptions odd;
  odd.population = 23;
  odd.antithetic = false;
  EXPECT_TRUE(odd.Validate(nullptr));
}

TEST(EvolutionStrategyTest, RejectsBadParametersAndFitness) {
  std::string error;
  EXPECT_EQ(EvolutionStrategy::Create(Vec{}, EsOptions{}, &error), nullptr);
  EXPECT_NE(error.find("empty"), std::string::npos) << error;
  EXPECT_EQ(EvolutionStrategy::Create(Vec{1.0, INFINITY}, EsOptions{}, &error), nullptr);
  EXPECT_NE(error.find("initial parameter 1 is not finite"), std::string::npos) << error;
  EsOptions odd_population;
  odd_population.population = 23;
  EXPECT_EQ(EvolutionStrategy::Create(Vec{1.0}, odd_population, &error), nullptr);
  EXPECT_NE(error.find("population"), std::string::npos) << error;

  const std::unique_ptr<EvolutionStrategy> es_owner = Make(Vec(3, 1.0), EsOptions{});
  EvolutionStrategy& es = *es_owner;
  EXPECT_FALSE(es.Tell(Vec(23, 0.0), &error));
  EXPECT_NE(error.find("expected 24 fitness values, got 23"), std::string::npos) << error;
  Vec fitness(24, 0.0);
  fitness[5] = NAN;
  EXPECT_FALSE(es.Tell(fitness, &error));
  EXPECT_NE(error.find("member 5 is not finite"), std::string::npos) << error;
  EXPECT_EQ(es.update(), 0u);  // Nothing changed.
  EXPECT_TRUE(BitEqual(es.theta(), Vec(3, 1.0)));
  EXPECT_FALSE(es.RecordEvaluation(Vec(2, 0.0), 1.0, &error));
  EXPECT_NE(error.find("expected 3 parameters, got 2"), std::string::npos) << error;
}

}  // namespace
}  // namespace cascade::es
