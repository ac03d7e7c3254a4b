// Random stochastic maps against brute force: SCCs and closed classes from the full
// reachability relation, periods from return times, absorption probabilities and
// expected steps from a dense LU solve of the absorbing chain. Small K (hundreds) keeps
// the O(K·E) references fast; the `long` suite (test_long.cpp) runs many more seeds.
#include "stochastic_brute.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace msfam::graph {
namespace {

TEST(StochasticBruteForce, RandomMapsMatchReachabilityAndDenseSolve) {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const auto a = testing::check_stochastic_against_brute_force(testing::random_counts(250, seed));
    // The maps must exercise the interesting cases: several closed classes (some with
    // more than one state), dead ends, and transient SCCs larger than one state.
    EXPECT_GE(a.classes.size(), 3u);
    EXPECT_TRUE(std::any_of(a.classes.begin(), a.classes.end(), [](const auto& c) { return c.states.size() > 1; }));
    EXPECT_TRUE(std::any_of(a.classes.begin(), a.classes.end(), [](const auto& c) { return !c.observed; }));
    EXPECT_TRUE(std::any_of(a.classes.begin(), a.classes.end(), [](const auto& c) { return c.period > 1; }));
    EXPECT_GT(a.transient_states(), 100);
    std::vector<int> size(static_cast<std::size_t>(a.components), 0);
    bool big_transient_scc = false;
    for (std::size_t i = 0; i < a.component.size(); ++i)
      if (++size[static_cast<std::size_t>(a.component[i])] > 1 && a.class_of[i] < 0) big_transient_scc = true;
    EXPECT_TRUE(big_transient_scc);
  }
}

}  // namespace
}  // namespace msfam::graph
