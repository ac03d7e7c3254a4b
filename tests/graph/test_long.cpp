// Long validation (ctest label `long`, not run by default): the brute-force comparisons
// of the fast suite over many more seeds and larger maps.
#include <gtest/gtest.h>

#include "brute_force.hpp"
#include "graph/functional_graph.hpp"
#include "stochastic_brute.hpp"

namespace msfam::graph {
namespace {

TEST(LongFunctionalGraph, ManyRandomMapsAndContractionCurves) {
  for (std::uint64_t seed = 100; seed < 160; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const auto k = static_cast<std::int64_t>(1000 + 97 * (seed % 50));
    const auto dest = seed % 3 == 0   ? testing::random_map(k, seed, 0.001 * static_cast<double>(seed % 5))
                      : seed % 3 == 1 ? testing::contracting_map(k, {1, 2, static_cast<std::int64_t>(seed % 7 + 1)}, seed)
                                      : testing::permutation_map(k, seed);
    const auto a = analyze_functional_graph(dest);
    std::int64_t total = 0;
    for (const auto& o : a.orbits) total += o.basin_size;
    EXPECT_EQ(total + a.undetermined, k);
    for (std::int64_t s = 0; s < k; s += 7) {
      const auto t = testing::naive_follow(dest, s);
      ASSERT_EQ(a.transient[static_cast<std::size_t>(s)], t.determined ? t.transient : -1) << s;
    }
    // Contraction against set iteration, starts = every third state.
    std::vector<std::int64_t> starts;
    for (std::int64_t i = 0; i < k; i += 3) starts.push_back(i);
    const auto curve = contraction_curve(dest, a, starts, 60);
    std::set<std::int64_t> cur(starts.begin(), starts.end());
    for (std::size_t t = 0; t < curve.distinct.size(); ++t) {
      ASSERT_EQ(curve.distinct[t], static_cast<std::int64_t>(cur.size())) << "t = " << t;
      std::set<std::int64_t> nxt;
      for (auto v : cur)
        if (dest[static_cast<std::size_t>(v)] >= 0) nxt.insert(dest[static_cast<std::size_t>(v)]);
      cur = std::move(nxt);
    }
  }
}

TEST(LongStochasticBruteForce, ManyRandomMaps) {
  for (std::uint64_t seed = 100; seed < 140; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    testing::check_stochastic_against_brute_force(testing::random_counts(400, seed));
  }
}

}  // namespace
}  // namespace msfam::graph
