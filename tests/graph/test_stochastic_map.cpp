// Stochastic maps: SCCs and closed classes on hand-made graphs, absorption probabilities
// and expected steps against hand-solved values, and consistency with the functional
// analysis when the map is deterministic.
#include <gtest/gtest.h>

#include <set>

#include "brute_force.hpp"
#include "graph/functional_graph.hpp"
#include "graph/stochastic_map.hpp"

namespace msfam::graph {
namespace {

TransitionCounts make_counts(std::int64_t k, const std::vector<std::array<std::int64_t, 3>>& e) {
  TransitionCounts c;
  c.states = k;
  for (const auto& [f, t, n] : e) {
    c.from.push_back(f);
    c.to.push_back(t);
    c.count.push_back(n);
  }
  return c;
}

std::vector<std::vector<std::int64_t>> class_states(const StochasticAnalysis& a) {
  std::vector<std::vector<std::int64_t>> out;
  for (const auto& c : a.classes) out.push_back(c.states);
  return out;
}

// Deterministic structure test: SCCs, closed classes and their periods.
TEST(StochasticMap, SccAndClosedClassesOfAHandGraph) {
  const auto c = make_counts(16, {
      {0, 1, 1}, {1, 2, 1}, {2, 0, 1}, {2, 3, 1},  // {0,1,2}: transient SCC
      {3, 4, 1}, {4, 3, 1},                        // {3,4}: closed, period 2
      {5, 6, 1}, {6, 7, 1}, {7, 5, 1}, {5, 5, 1},  // {5,6,7}: closed, cycles 3 and 1 -> period 1
      {8, 0, 1}, {8, 5, 1},                        // 8: transient singleton
      {9, 10, 1}, {10, 11, 1}, {11, 9, 1},         // {9,10,11}: closed, period 3
      {12, 13, 1}, {13, 12, 1}, {12, 14, 1}, {14, 15, 1}, {15, 13, 1},  // cycles 2 and 4 -> period 2
  });
  const auto a = analyze_stochastic(c, {.absorption = false});
  EXPECT_EQ(a.components, 6);  // {0,1,2} {3,4} {5,6,7} {8} {9,10,11} {12..15}
  auto same = [&](std::int64_t x, std::int64_t y) { return a.component[x] == a.component[y]; };
  EXPECT_TRUE(same(0, 1) && same(1, 2) && same(3, 4) && same(5, 6) && same(6, 7));
  EXPECT_TRUE(same(12, 13) && same(13, 14) && same(14, 15) && same(9, 11));
  EXPECT_FALSE(same(2, 3) || same(0, 8) || same(8, 5) || same(4, 5) || same(11, 12));
  EXPECT_EQ(class_states(a), (std::vector<std::vector<std::int64_t>>{
                                 {3, 4}, {5, 6, 7}, {9, 10, 11}, {12, 13, 14, 15}}));
  EXPECT_EQ(a.classes[0].period, 2);
  EXPECT_EQ(a.classes[1].period, 1);
  EXPECT_EQ(a.classes[2].period, 3);
  EXPECT_EQ(a.classes[3].period, 2);
  for (const auto& cl : a.classes) EXPECT_TRUE(cl.observed);
  for (std::int64_t s : {0, 1, 2, 8}) EXPECT_EQ(a.class_of[static_cast<std::size_t>(s)], -1) << s;
  EXPECT_EQ(a.transient_states(), 4);
  EXPECT_TRUE(a.splitting);  // 2, 5, 8 and 12 have two destinations each
}

// Hand-solved absorbing chain.
// States 0..4: gambler's ruin with P(i -> i+1) = 1/3, P(i -> i-1) = 2/3, 0 and 4
// absorbing: P(end in {4} | i) = (2^i − 1)/15, and the expected duration τ solves
// τ1 = 1 + τ2/3, τ2 = 1 + 2τ1/3 + τ3/3, τ3 = 1 + 2τ2/3 -> τ = (11/5, 18/5, 17/5).
// State 5 -> 5 (1/2), 6 (1/4), 7 (1/4): P({6}) = P({7,8}) = 1/2, τ5 = 2.
// 6 -> 6; 7 <-> 8 (period 2). 9: no observed transition (dead end). 10 -> 9 (3/4),
// 10 -> 0 (1/4), τ10 = 1. The 1 -> 0 count is split over two entries (aggregation).
TEST(StochasticMap, AbsorptionProbabilitiesMatchHandSolution) {
  const auto c = make_counts(11, {
      {0, 0, 5}, {1, 0, 1}, {1, 0, 1}, {1, 2, 1}, {2, 1, 4}, {2, 3, 2}, {3, 2, 2}, {3, 4, 1},
      {4, 4, 3}, {5, 5, 2}, {5, 6, 1}, {5, 7, 1}, {6, 6, 1}, {7, 8, 4}, {8, 7, 4},
      {10, 9, 3}, {10, 0, 1}, {3, 1, 0},  // a zero count is ignored
  });
  const auto a = analyze_stochastic(c);
  ASSERT_TRUE(a.absorption_solved) << a.message;
  ASSERT_EQ(class_states(a), (std::vector<std::vector<std::int64_t>>{{0}, {4}, {6}, {7, 8}, {9}}));
  EXPECT_EQ(a.classes[3].period, 2);
  EXPECT_FALSE(a.classes[4].observed);
  EXPECT_EQ(a.classes[4].period, 0);
  EXPECT_EQ(a.components, 8);  // {0} {1,2,3} {4} {5} {6} {7,8} {9} {10}
  EXPECT_EQ(a.edges, 16);
  const double tol = 1e-12;
  const double p4[] = {0.0, 1.0 / 15, 3.0 / 15, 7.0 / 15, 1.0};
  for (int i = 0; i <= 4; ++i) {
    EXPECT_NEAR(a.absorption_at(i, 1), p4[i], tol) << i;
    EXPECT_NEAR(a.absorption_at(i, 0), 1.0 - p4[i], tol) << i;
    for (std::size_t cl = 2; cl < 5; ++cl) EXPECT_NEAR(a.absorption_at(i, cl), 0.0, tol);
  }
  EXPECT_NEAR(a.expected_steps[1], 11.0 / 5, tol);
  EXPECT_NEAR(a.expected_steps[2], 18.0 / 5, tol);
  EXPECT_NEAR(a.expected_steps[3], 17.0 / 5, tol);
  EXPECT_NEAR(a.absorption_at(5, 2), 0.5, tol);
  EXPECT_NEAR(a.absorption_at(5, 3), 0.5, tol);
  EXPECT_NEAR(a.expected_steps[5], 2.0, tol);
  EXPECT_NEAR(a.absorption_at(10, 4), 0.75, tol);
  EXPECT_NEAR(a.absorption_at(10, 0), 0.25, tol);
  EXPECT_NEAR(a.expected_steps[10], 1.0, tol);
  EXPECT_EQ(a.expected_steps[7], 0.0);
  EXPECT_LT(a.max_row_sum_error, tol);
  EXPECT_LT(a.residual, tol);
}

// A deterministic map read as counts: closed classes are exactly the periodic orbits
// (period = T), dead ends are the unknown destinations, and absorption is 0/1 basin
// membership.
TEST(StochasticMap, FunctionalMapClassesAreItsOrbits) {
  const auto dest = testing::random_map(3000, 7, 0.002);
  const auto f = analyze_functional_graph(dest);
  const auto s = analyze_stochastic(counts_from_functional(dest));
  ASSERT_TRUE(s.absorption_solved) << s.message;
  EXPECT_FALSE(s.splitting);
  std::set<std::vector<std::int64_t>> orbit_sets;
  for (const auto& o : f.orbits) {
    auto v = o.states;
    std::sort(v.begin(), v.end());
    orbit_sets.insert(v);
  }
  std::set<std::vector<std::int64_t>> observed_classes;
  std::size_t dead_ends = 0;
  for (const auto& c : s.classes) {
    if (!c.observed) {
      ++dead_ends;
      EXPECT_EQ(dest[static_cast<std::size_t>(c.states.front())], -1);
      continue;
    }
    observed_classes.insert(c.states);
  }
  EXPECT_EQ(observed_classes, orbit_sets);
  EXPECT_EQ(dead_ends, static_cast<std::size_t>(std::count(dest.begin(), dest.end(), -1)));
  for (std::size_t i = 0; i < dest.size(); ++i) {
    const std::int64_t o = f.orbit_of[i];
    if (o < 0) continue;
    const auto cls = s.class_of[static_cast<std::size_t>(f.orbits[static_cast<std::size_t>(o)].states.front())];
    EXPECT_NEAR(s.absorption_at(static_cast<std::int64_t>(i), static_cast<std::size_t>(cls)), 1.0, 1e-12);
    EXPECT_NEAR(s.expected_steps[i], static_cast<double>(f.transient[i]), 1e-9);
  }
  for (const auto& c : s.classes)
    if (c.observed) {
      const auto o = f.orbit_of[static_cast<std::size_t>(c.states.front())];
      EXPECT_EQ(c.period, f.orbits[static_cast<std::size_t>(o)].period());
    }
}

TEST(StochasticMap, RejectsBadCounts) {
  EXPECT_THROW((void)analyze_stochastic(make_counts(3, {{0, 3, 1}})), std::invalid_argument);
  EXPECT_THROW((void)analyze_stochastic(make_counts(3, {{-1, 0, 1}})), std::invalid_argument);
  EXPECT_THROW((void)analyze_stochastic(make_counts(3, {{0, 1, -1}})), std::invalid_argument);
  auto c = make_counts(3, {{0, 1, 1}});
  c.count.push_back(2);
  EXPECT_THROW((void)analyze_stochastic(c), std::invalid_argument);
}

TEST(StochasticMap, MemoryGuardSkipsTheSolve) {
  const auto c = make_counts(4, {{0, 1, 1}, {0, 2, 1}, {1, 1, 1}, {2, 2, 1}, {3, 3, 1}});
  const auto a = analyze_stochastic(c, {.absorption = true, .max_absorption_entries = 5});
  EXPECT_FALSE(a.absorption_solved);
  EXPECT_TRUE(a.absorption.empty());
  EXPECT_EQ(a.classes.size(), 3u);
}

// Boost's strong_components at 10^6 states along one path (DFS depth 10^6): must not
// overflow the stack. The chain 0 -> 1 -> ... -> K-1 -> K-1 has K SCCs and one closed
// class; closing the chain gives one SCC of period K. The absorbing-chain solve is
// checked on a 10^5 chain (expected steps K-1-i); at 10^6 it is in bench/graph.
TransitionCounts chain(std::int64_t k) {
  TransitionCounts c;
  c.states = k;
  for (std::int64_t i = 0; i < k; ++i) {
    c.from.push_back(i);
    c.to.push_back(std::min(i + 1, k - 1));
    c.count.push_back(1);
  }
  return c;
}

TEST(StochasticMap, MillionStateChainIsSafe) {
  const std::int64_t k = 1'000'000;
  auto c = chain(k);
  auto a = analyze_stochastic(c, {.absorption = false});
  EXPECT_EQ(a.components, k);
  ASSERT_EQ(a.classes.size(), 1u);
  EXPECT_EQ(a.classes[0].states, (std::vector<std::int64_t>{k - 1}));
  c.to.back() = 0;
  a = analyze_stochastic(c, {.absorption = false});
  EXPECT_EQ(a.components, 1);
  ASSERT_EQ(a.classes.size(), 1u);
  EXPECT_EQ(a.classes[0].period, k);
}

TEST(StochasticMap, LongChainAbsorption) {
  const std::int64_t k = 100'000;
  const auto a = analyze_stochastic(chain(k));
  ASSERT_TRUE(a.absorption_solved) << a.message;
  for (std::int64_t i : {std::int64_t{0}, std::int64_t{1}, k / 2, k - 2})
    EXPECT_NEAR(a.expected_steps[static_cast<std::size_t>(i)], static_cast<double>(k - 1 - i), 1e-6);
  EXPECT_NEAR(a.absorption_at(0, 0), 1.0, 1e-12);
}

}  // namespace
}  // namespace msfam::graph
