// Functional-graph analysis against brute force (naive iteration from every state).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "brute_force.hpp"
#include "graph/functional_graph.hpp"

namespace msfam::graph {
namespace {

using testing::naive_follow;

// Compares every output of analyze_functional_graph with the naive reference.
void check_against_brute_force(const std::vector<std::int64_t>& dest) {
  const auto a = analyze_functional_graph(dest);
  const auto k = static_cast<std::int64_t>(dest.size());
  ASSERT_EQ(a.orbit_of.size(), dest.size());

  // Reference cycles keyed by their smallest state.
  std::map<std::int64_t, std::vector<std::int64_t>> ref_basin;  // min cycle state -> states
  std::map<std::int64_t, std::int64_t> ref_tmax;
  std::map<std::int64_t, std::int64_t> ref_period;
  std::int64_t ref_undetermined = 0;
  for (std::int64_t s = 0; s < k; ++s) {
    const auto t = naive_follow(dest, s);
    const auto si = static_cast<std::size_t>(s);
    if (!t.determined) {
      ++ref_undetermined;
      EXPECT_EQ(a.orbit_of[si], -1) << "state " << s;
      EXPECT_EQ(a.transient[si], -1) << "state " << s;
      continue;
    }
    ASSERT_GE(a.orbit_of[si], 0) << "state " << s;
    EXPECT_EQ(a.transient[si], t.transient) << "state " << s;
    const auto& orbit = a.orbits[static_cast<std::size_t>(a.orbit_of[si])];
    const std::set<std::int64_t> got(orbit.states.begin(), orbit.states.end());
    const std::set<std::int64_t> want(t.cycle.begin(), t.cycle.end());
    EXPECT_EQ(got, want) << "state " << s;
    // The entry state is the first cycle state the naive walk reached.
    ASSERT_GE(a.entry_position[si], 0);
    EXPECT_EQ(orbit.states[static_cast<std::size_t>(a.entry_position[si])], t.cycle.front())
        << "state " << s;
    const std::int64_t key = *want.begin();
    ref_basin[key].push_back(s);
    ref_tmax[key] = std::max(ref_tmax[key], t.transient);
    ref_period[key] = static_cast<std::int64_t>(t.cycle.size());
  }
  EXPECT_EQ(a.undetermined, ref_undetermined);
  ASSERT_EQ(a.orbits.size(), ref_basin.size());
  for (std::size_t o = 0; o < a.orbits.size(); ++o) {
    const auto& orb = a.orbits[o];
    // Map order and canonical rotation.
    ASSERT_FALSE(orb.states.empty());
    EXPECT_EQ(orb.states.front(), *std::min_element(orb.states.begin(), orb.states.end()));
    for (std::size_t j = 0; j < orb.states.size(); ++j)
      EXPECT_EQ(dest[static_cast<std::size_t>(orb.states[j])], orb.states[(j + 1) % orb.states.size()]);
    const std::int64_t key = orb.states.front();
    ASSERT_TRUE(ref_basin.count(key)) << "orbit " << o;
    EXPECT_EQ(orb.period(), ref_period[key]);
    EXPECT_EQ(orb.basin_size, static_cast<std::int64_t>(ref_basin[key].size()));
    EXPECT_EQ(orb.transient_max, ref_tmax[key]);
    const auto b = a.basin(o);
    EXPECT_EQ(std::vector<std::int64_t>(b.begin(), b.end()), ref_basin[key]);  // both ascending
    if (o > 0) {
      EXPECT_GE(a.orbits[o - 1].basin_size, orb.basin_size) << "orbits sorted by basin";
    }
  }
}

// Brute-force contraction curve: iterate the whole set with std::set.
std::vector<std::int64_t> naive_contraction(const std::vector<std::int64_t>& dest,
                                            const std::vector<std::int64_t>& starts, std::int64_t steps) {
  std::set<std::int64_t> cur(starts.begin(), starts.end());
  std::vector<std::int64_t> out{static_cast<std::int64_t>(cur.size())};
  for (std::int64_t t = 0; t < steps; ++t) {
    std::set<std::int64_t> nxt;
    for (auto v : cur)
      if (dest[static_cast<std::size_t>(v)] >= 0) nxt.insert(dest[static_cast<std::size_t>(v)]);
    cur = std::move(nxt);
    out.push_back(static_cast<std::int64_t>(cur.size()));
  }
  return out;
}

void check_contraction(const std::vector<std::int64_t>& dest, std::int64_t nstarts) {
  const auto a = analyze_functional_graph(dest);
  std::vector<std::int64_t> starts;
  for (std::int64_t i = 0; i < nstarts; ++i) starts.push_back(i);
  // The automatic end: the last start to settle — on its cycle (transient) or gone
  // (one step after the state with unknown destination).
  std::int64_t t_end = 0;
  for (auto s : starts) {
    const auto t = naive_follow(dest, s);
    t_end = std::max(t_end, t.determined ? t.transient : t.steps_to_unknown + 1);
  }
  const auto curve = contraction_curve(dest, a, starts);
  EXPECT_EQ(static_cast<std::int64_t>(curve.distinct.size()), t_end + 1);
  EXPECT_EQ(curve.distinct, naive_contraction(dest, starts, t_end));
  EXPECT_EQ(curve.starts, nstarts);
  const auto longer = contraction_curve(dest, a, starts, t_end + 7);
  EXPECT_EQ(longer.distinct, naive_contraction(dest, starts, t_end + 7));
}

TEST(FunctionalGraph, UniformRandomMapsMatchBruteForce) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed)
    check_against_brute_force(testing::random_map(3000 + 500 * static_cast<std::int64_t>(seed), seed));
}

TEST(FunctionalGraph, RandomMapsWithUnknownDestinationsMatchBruteForce) {
  for (std::uint64_t seed = 11; seed <= 14; ++seed)
    check_against_brute_force(testing::random_map(4000, seed, 0.002));
}

TEST(FunctionalGraph, ContractingMapsWithLongTransientsMatchBruteForce) {
  check_against_brute_force(testing::contracting_map(5000, {1}, 21));
  check_against_brute_force(testing::contracting_map(5000, {1, 2, 7, 30}, 22));
  check_against_brute_force(testing::contracting_map(3000, {3, 3, 3, 100}, 23));
}

TEST(FunctionalGraph, PermutationsAreAllCycles) {
  const auto d = testing::permutation_map(2000, 31);
  check_against_brute_force(d);
  const auto a = analyze_functional_graph(d);
  std::int64_t total = 0;
  for (const auto& o : a.orbits) {
    EXPECT_EQ(o.basin_size, o.period());
    EXPECT_EQ(o.transient_max, 0);
    total += o.period();
  }
  EXPECT_EQ(total, 2000);
}

TEST(FunctionalGraph, HandExample) {
  // 0 -> 1 -> 2 -> 3 -> 2 (period-2 orbit {2,3}); 4 -> 4; 5 -> 0; 6 -> unknown; 7 -> 6.
  const std::vector<std::int64_t> d{1, 2, 3, 2, 4, 0, -1, 6};
  const auto a = analyze_functional_graph(d);
  ASSERT_EQ(a.orbits.size(), 2u);
  EXPECT_EQ(a.orbits[0].states, (std::vector<std::int64_t>{2, 3}));
  EXPECT_EQ(a.orbits[0].basin_size, 5);  // 0,1,2,3,5 — the orbit's own states included
  EXPECT_EQ(a.orbits[0].transient_max, 3);  // state 5: 5 -> 0 -> 1 -> 2
  EXPECT_EQ(a.orbits[1].states, (std::vector<std::int64_t>{4}));
  EXPECT_EQ(a.orbits[1].basin_size, 1);
  EXPECT_EQ(a.transient, (std::vector<std::int64_t>{2, 1, 0, 0, 0, 3, -1, -1}));
  EXPECT_EQ(a.undetermined, 2);
  EXPECT_EQ(a.entry_position[5], 0);  // enters at state 2
  EXPECT_EQ(a.entry_position[3], 1);
}

TEST(FunctionalGraph, RejectsOutOfRangeDestinations) {
  const std::vector<std::int64_t> bad{1, 0, 3};
  EXPECT_THROW((void)analyze_functional_graph(bad), std::invalid_argument);
  const std::vector<std::int64_t> neg{-2};
  EXPECT_THROW((void)analyze_functional_graph(neg), std::invalid_argument);
  const std::vector<std::int64_t> empty;
  const auto a = analyze_functional_graph(empty);
  EXPECT_TRUE(a.orbits.empty());
}

TEST(FunctionalGraph, ContractionCurveMatchesBruteForce) {
  check_contraction(testing::random_map(3000, 41), 3000);
  check_contraction(testing::random_map(3000, 42, 0.003), 2000);  // starts = a prefix
  check_contraction(testing::contracting_map(4000, {1, 5}, 43), 4000);
  check_contraction(testing::contracting_map(4000, {2, 2}, 44), 1500);
}

// 10^6-state path into a fixed point and a 10^6-cycle: the walk must not recurse.
TEST(FunctionalGraph, MillionStatePathAndCycle) {
  const std::int64_t k = 1'000'000;
  std::vector<std::int64_t> path(static_cast<std::size_t>(k));
  for (std::int64_t i = 0; i < k; ++i) path[static_cast<std::size_t>(i)] = std::min(i + 1, k - 1);
  auto a = analyze_functional_graph(path);
  ASSERT_EQ(a.orbits.size(), 1u);
  EXPECT_EQ(a.orbits[0].states, (std::vector<std::int64_t>{k - 1}));
  EXPECT_EQ(a.orbits[0].transient_max, k - 1);
  EXPECT_EQ(a.orbits[0].basin_size, k);
  EXPECT_EQ(a.transient[0], k - 1);
  std::vector<std::int64_t> cycle(static_cast<std::size_t>(k));
  for (std::int64_t i = 0; i < k; ++i) cycle[static_cast<std::size_t>(i)] = (i + 1) % k;
  a = analyze_functional_graph(cycle);
  ASSERT_EQ(a.orbits.size(), 1u);
  EXPECT_EQ(a.orbits[0].period(), k);
  EXPECT_EQ(a.orbits[0].transient_max, 0);
}

}  // namespace
}  // namespace msfam::graph
