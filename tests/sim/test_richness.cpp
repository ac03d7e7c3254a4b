// Richness estimators (sim/richness.hpp) against hand-computed values, and the adaptive
// stop of the enumeration (sim/enumerate.hpp): deterministic check points, --trials as a
// cap, the same result for any thread count.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/enumerate.hpp"
#include "sim/richness.hpp"

namespace msfam::sim {
namespace {

TEST(Richness, ChaoWithDoubletons) {
  // counts 1,1,1,2,2,5: n = 12, S_obs = 6, f1 = 3, f2 = 2.
  // Good–Turing: f1/n = 3/12 = 0.25.
  // Chao1 = 6 + 3²/(2·2) = 8.25.  q = f1/f2 = 1.5:
  // var = 2 (1.5²/2 + 1.5³ + 1.5⁴/4) = 2 (1.125 + 3.375 + 1.265625) = 11.53125.
  // T = 2.25, K = exp(1.96 sqrt(ln(1 + 11.53125/5.0625))) = exp(1.96·1.0895733) = 8.45...
  // interval [6 + 2.25/K, 6 + 2.25 K] = [6.2659014, 25.0390099].
  const Richness r = richness({1, 1, 1, 2, 2, 5, 0});
  EXPECT_EQ(r.sample, 12);
  EXPECT_EQ(r.observed, 6);
  EXPECT_EQ(r.f1, 3);
  EXPECT_EQ(r.f2, 2);
  EXPECT_DOUBLE_EQ(r.unseen_mass, 0.25);
  EXPECT_DOUBLE_EQ(r.chao1, 8.25);
  EXPECT_DOUBLE_EQ(r.chao1_variance, 11.53125);
  EXPECT_NEAR(r.chao1_sd, std::sqrt(11.53125), 1e-12);
  EXPECT_NEAR(r.chao1_lower, 6.2659014, 1e-6);
  EXPECT_NEAR(r.chao1_upper, 25.0390099, 1e-6);
}

TEST(Richness, BiasCorrectedWithoutDoubletons) {
  // counts 1,1,1,3: n = 6, S_obs = 4, f1 = 3, f2 = 0, a = (n−1)/n = 5/6.
  // Chao1 = 4 + a·3·2/2 = 4 + 2.5 = 6.5.
  // var = a·3 + a²·3·5²/4 − a²·3⁴/(4·6.5) = 2.5 + 13.0208333 − 2.1634615 = 13.3573718.
  const Richness r = richness({1, 3, 1, 1});
  EXPECT_EQ(r.f2, 0);
  EXPECT_DOUBLE_EQ(r.unseen_mass, 0.5);
  EXPECT_DOUBLE_EQ(r.chao1, 6.5);
  EXPECT_NEAR(r.chao1_variance, 13.3573718, 1e-7);
  EXPECT_NEAR(r.chao1_lower, 4.3074430, 1e-6);
  EXPECT_NEAR(r.chao1_upper, 24.3289693, 1e-6);
}

TEST(Richness, NoSingletonsMeansNothingUnseen) {
  // counts 2,3,4: f1 = 0 → unseen mass 0, Chao1 = S_obs = 3 with zero variance.
  const Richness r = richness({2, 3, 4});
  EXPECT_DOUBLE_EQ(r.unseen_mass, 0.0);
  EXPECT_DOUBLE_EQ(r.chao1, 3.0);
  EXPECT_DOUBLE_EQ(r.chao1_sd, 0.0);
  EXPECT_DOUBLE_EQ(r.chao1_lower, 3.0);
  EXPECT_DOUBLE_EQ(r.chao1_upper, 3.0);
}

TEST(Richness, EmptySampleIsAllUnseen) {
  const Richness r = richness({});
  EXPECT_EQ(r.sample, 0);
  EXPECT_DOUBLE_EQ(r.unseen_mass, 1.0);
  EXPECT_DOUBLE_EQ(r.chao1, 0.0);
}

TEST(Richness, AllSingletonsWithoutDoubletons) {
  // counts 1,1: n = 2, f1 = 2, a = 1/2: Chao1 = 2 + 0.5·2·1/2 = 2.5.
  // var = 0.5·1 + 0.25·2·9/4 − 0.25·16/(4·2.5) = 0.5 + 1.125 − 0.4 = 1.225.
  const Richness r = richness({1, 1});
  EXPECT_DOUBLE_EQ(r.unseen_mass, 1.0);
  EXPECT_DOUBLE_EQ(r.chao1, 2.5);
  EXPECT_NEAR(r.chao1_variance, 1.225, 1e-12);
}

EnumerationOptions n4(double eps, std::int64_t cap, int threads) {
  EnumerationOptions o;
  o.n = 4;
  o.seed = 3;
  o.trial_end = cap;
  o.threads = threads;
  o.protocol = ProtocolOptions::named("fast");
  o.until_complete = eps;
  o.check_interval = 64;
  return o;
}

TEST(AdaptiveEnumeration, StopsAtACheckPointIdenticallyForAnyThreadCount) {
  // N = 4 at γ = 0 has 6 states (docs/methods.md §4). eps = 0.02: the stop comes once fewer than
  // 2% of the MS packings so far are states seen exactly once, and at least 1/eps = 50
  // MS packings were found.
  const EnumerationResult one = enumerate(n4(0.02, 20000, 1));
  const EnumerationResult two = enumerate(n4(0.02, 20000, 2));
  ASSERT_TRUE(one.complete);
  EXPECT_LT(one.trials.size(), 20000u);
  EXPECT_EQ(one.trials.size() % 64, 0u);
  EXPECT_LT(state_richness(one.catalog).unseen_mass, 0.02);
  EXPECT_GE(one.ms_packings, 50);
  EXPECT_EQ(one.catalog.distinct_polarized(), 6);
  EXPECT_EQ(one.catalog.distinct(), 3);
  // the stop fired at the first check point below eps, not later
  const auto curve = richness_curve(one, 64);
  ASSERT_FALSE(curve.empty());
  EXPECT_EQ(curve.back().trials, static_cast<std::int64_t>(one.trials.size()));
  for (std::size_t k = 0; k + 1 < curve.size(); ++k)
    EXPECT_TRUE(curve[k].states.unseen_mass >= 0.02 || curve[k].ms_packings < 50) << k;
  // thread count does not matter
  ASSERT_EQ(one.trials.size(), two.trials.size());
  ASSERT_EQ(one.catalog.states().size(), two.catalog.states().size());
  for (std::size_t k = 0; k < one.catalog.states().size(); ++k) {
    EXPECT_EQ(one.catalog.states()[k].count, two.catalog.states()[k].count);
    EXPECT_EQ(one.catalog.states()[k].first_trial, two.catalog.states()[k].first_trial);
  }
}

TEST(AdaptiveEnumeration, TrialsCapTheRun) {
  // An unreachable eps: the run goes to the cap and says it is not complete. (All six
  // N = 4 states are seen twice within 64 trials, so f1/n = 0 early: only the n ≥ 1/eps
  // guard keeps that from stopping the run.)
  const EnumerationResult r = enumerate(n4(1e-9, 200, 2));
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(r.trials.size(), 200u);
  // and a fixed run gives the same catalog as the capped adaptive one
  const EnumerationResult fixed = enumerate(n4(0, 200, 1));
  EXPECT_EQ(fixed.catalog.distinct_polarized(), r.catalog.distinct_polarized());
  EXPECT_EQ(fixed.ms_packings, r.ms_packings);
}

}  // namespace
}  // namespace msfam::sim
