#pragma once
// Naive references for the functional-graph tests: follow every state step by step,
// remembering when each state was first seen, until a state repeats (a cycle) or the
// destination is unknown. O(K · (transient + period)) — fine for thousands of states.
#include <algorithm>
#include <cstdint>
#include <random>
#include <set>
#include <vector>

namespace msfam::graph::testing {

struct NaiveTrajectory {
  bool determined = false;
  std::int64_t transient = -1;      // first time a cycle state is visited
  std::vector<std::int64_t> cycle;  // cycle states in visiting order from the entry state
  std::int64_t steps_to_unknown = -1;  // undetermined: index of the state whose dest is -1
};

inline NaiveTrajectory naive_follow(const std::vector<std::int64_t>& dest, std::int64_t s) {
  std::vector<std::int64_t> first_seen(dest.size(), -1), order;
  NaiveTrajectory t;
  std::int64_t u = s;
  for (std::int64_t time = 0;; ++time) {
    if (first_seen[static_cast<std::size_t>(u)] >= 0) {
      const std::int64_t t0 = first_seen[static_cast<std::size_t>(u)];
      t.determined = true;
      t.transient = t0;
      t.cycle.assign(order.begin() + t0, order.end());
      return t;
    }
    first_seen[static_cast<std::size_t>(u)] = time;
    order.push_back(u);
    const std::int64_t w = dest[static_cast<std::size_t>(u)];
    if (w < 0) {
      t.steps_to_unknown = time;
      return t;
    }
    u = w;
  }
}

/// Uniformly random map on k states; each destination is unknown with probability p_unknown.
inline std::vector<std::int64_t> random_map(std::int64_t k, std::uint64_t seed, double p_unknown = 0.0) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::int64_t> pick(0, k - 1);
  std::bernoulli_distribution unknown(p_unknown);
  std::vector<std::int64_t> d(static_cast<std::size_t>(k));
  for (auto& x : d) x = unknown(rng) ? -1 : pick(rng);
  return d;
}

/// Strongly contracting map like the physics (docs/methods.md §5): a few planted cycles of given
/// periods on the first states; every other state maps to a random EARLIER state, so
/// long trees feed the cycles.
inline std::vector<std::int64_t> contracting_map(std::int64_t k, const std::vector<std::int64_t>& periods,
                                                 std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::int64_t> d(static_cast<std::size_t>(k));
  std::int64_t next = 0;
  for (const auto p : periods) {
    for (std::int64_t j = 0; j < p; ++j) d[static_cast<std::size_t>(next + j)] = next + (j + 1) % p;
    next += p;
  }
  for (std::int64_t i = next; i < k; ++i) {
    // Bias toward recent states: long chains (large transients).
    std::uniform_int_distribution<std::int64_t> back(std::max<std::int64_t>(0, i - 5), i - 1);
    d[static_cast<std::size_t>(i)] = back(rng);
  }
  // Shuffle the labels so the structure is not visible in the ids.
  std::vector<std::int64_t> perm(static_cast<std::size_t>(k));
  for (std::int64_t i = 0; i < k; ++i) perm[static_cast<std::size_t>(i)] = i;
  std::shuffle(perm.begin(), perm.end(), rng);
  std::vector<std::int64_t> out(static_cast<std::size_t>(k));
  for (std::int64_t i = 0; i < k; ++i)
    out[static_cast<std::size_t>(perm[static_cast<std::size_t>(i)])] = perm[static_cast<std::size_t>(d[static_cast<std::size_t>(i)])];
  return out;
}

/// Random permutation: every state on a cycle.
inline std::vector<std::int64_t> permutation_map(std::int64_t k, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::int64_t> d(static_cast<std::size_t>(k));
  for (std::int64_t i = 0; i < k; ++i) d[static_cast<std::size_t>(i)] = i;
  std::shuffle(d.begin(), d.end(), rng);
  return d;
}

}  // namespace msfam::graph::testing
