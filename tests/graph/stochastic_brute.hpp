#pragma once
// Brute-force references for analyze_stochastic (see test_stochastic_brute.cpp).
#include <gtest/gtest.h>

#include <map>
#include <numeric>
#include <random>
#include <set>
#include <vector>

#include <Eigen/Dense>

#include "graph/stochastic_map.hpp"

namespace msfam::graph::testing {

/// K states; each has 1..3 observed destinations with counts 1..5. Most destinations
/// are "downhill" (smaller ids, within 20) so there are transients and closed classes;
/// some are uphill so transient SCCs larger than one state appear; ~2 % dead ends; and
/// every 70 states a planted closed block of 2..5 states (a cycle, sometimes with a
/// chord, so periods other than 1 occur).
inline TransitionCounts random_counts(std::int64_t k, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> nout(1, 3), cnt(1, 5), near(-20, 3), block(2, 5);
  std::bernoulli_distribution dead(0.02), chord(0.5);
  TransitionCounts c;
  c.states = k;
  auto add = [&](std::int64_t i, std::int64_t j) {
    c.from.push_back(i);
    c.to.push_back(j);
    c.count.push_back(cnt(rng));
  };
  std::vector<char> planted(static_cast<std::size_t>(k), 0);
  for (std::int64_t base = 40; base + 5 < k; base += 70) {
    const int sz = block(rng);
    for (int q = 0; q < sz; ++q) {
      planted[static_cast<std::size_t>(base + q)] = 1;
      add(base + q, base + (q + 1) % sz);
    }
    if (sz > 2 && chord(rng)) add(base + 1, base);
  }
  for (std::int64_t i = 0; i < k; ++i) {
    if (planted[static_cast<std::size_t>(i)] || dead(rng)) continue;
    const int m = nout(rng);
    for (int r = 0; r < m; ++r) add(i, std::clamp<std::int64_t>(i + near(rng), 0, k - 1));
  }
  return c;
}

/// Returns the analysis so callers can check the map exercised what it should.
inline StochasticAnalysis check_stochastic_against_brute_force(const TransitionCounts& c) {
  const auto k = static_cast<std::size_t>(c.states);
  // Dense probabilities.
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k));
  for (std::size_t e = 0; e < c.from.size(); ++e) p(c.from[e], c.to[e]) += static_cast<double>(c.count[e]);
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    if (p.row(i).sum() > 0) p.row(i) /= p.row(i).sum();
  std::vector<std::vector<std::size_t>> out(k);
  for (std::size_t i = 0; i < k; ++i)
    for (std::size_t j = 0; j < k; ++j)
      if (p(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) > 0) out[i].push_back(j);
  // reach[i][j]: j reachable from i in >= 0 steps (BFS from each state).
  std::vector<std::vector<char>> reach(k, std::vector<char>(k, 0));
  for (std::size_t s = 0; s < k; ++s) {
    std::vector<std::size_t> q{s};
    reach[s][s] = 1;
    for (std::size_t h = 0; h < q.size(); ++h)
      for (auto j : out[q[h]])
        if (!reach[s][j]) {
          reach[s][j] = 1;
          q.push_back(j);
        }
  }
  const auto a = analyze_stochastic(c);
  EXPECT_TRUE(a.absorption_solved) << a.message;
  if (!a.absorption_solved) return a;
  // SCCs: same component iff mutually reachable.
  for (std::size_t i = 0; i < k; ++i)
    for (std::size_t j = 0; j < k; ++j)
      EXPECT_EQ(a.component[i] == a.component[j], reach[i][j] && reach[j][i]) << i << " " << j;
  // Closed: everything reachable from i reaches back to i.
  std::vector<char> closed(k, 1);
  for (std::size_t i = 0; i < k; ++i)
    for (std::size_t j = 0; j < k; ++j)
      if (reach[i][j] && !reach[j][i]) closed[i] = 0;
  for (std::size_t i = 0; i < k; ++i) EXPECT_EQ(a.class_of[i] >= 0, closed[i] == 1) << i;
  if (::testing::Test::HasFailure()) return a;
  // Periods: gcd of return times n <= 3|C| of the class's first state.
  for (const auto& cl : a.classes) {
    const auto u = static_cast<std::size_t>(cl.states.front());
    if (out[u].empty()) {
      EXPECT_FALSE(cl.observed);
      continue;
    }
    std::int64_t g = 0;
    std::vector<char> cur(k, 0), nxt(k, 0);
    cur[u] = 1;
    for (std::int64_t n = 1; n <= 3 * static_cast<std::int64_t>(cl.states.size()); ++n) {
      std::fill(nxt.begin(), nxt.end(), 0);
      for (std::size_t v = 0; v < k; ++v)
        if (cur[v])
          for (auto w : out[v]) nxt[w] = 1;
      std::swap(cur, nxt);
      if (cur[u]) g = std::gcd(g, n);
    }
    EXPECT_EQ(cl.period, g) << "class of " << u;
  }
  // Dense absorbing-chain solve: B = (I − Q)^{-1} R, τ = (I − Q)^{-1} 1.
  std::vector<Eigen::Index> tr;
  for (std::size_t i = 0; i < k; ++i)
    if (!closed[i]) tr.push_back(static_cast<Eigen::Index>(i));
  const auto nt = static_cast<Eigen::Index>(tr.size());
  const auto nc = static_cast<Eigen::Index>(a.classes.size());
  Eigen::MatrixXd m = Eigen::MatrixXd::Identity(nt, nt), r = Eigen::MatrixXd::Zero(nt, nc);
  for (Eigen::Index x = 0; x < nt; ++x)
    for (Eigen::Index y = 0; y < static_cast<Eigen::Index>(k); ++y) {
      const double pxy = p(tr[static_cast<std::size_t>(x)], y);
      if (pxy == 0) continue;
      const auto yi = static_cast<std::size_t>(y);
      if (!closed[yi]) {
        const auto ty = std::lower_bound(tr.begin(), tr.end(), y) - tr.begin();
        m(x, ty) -= pxy;
      } else {
        r(x, a.class_of[yi]) += pxy;
      }
    }
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(m);
  const Eigen::MatrixXd b = lu.solve(r);
  const Eigen::VectorXd tau = lu.solve(Eigen::VectorXd::Ones(nt));
  for (Eigen::Index x = 0; x < nt; ++x) {
    const auto i = tr[static_cast<std::size_t>(x)];
    for (Eigen::Index cl = 0; cl < nc; ++cl)
      EXPECT_NEAR(a.absorption_at(i, static_cast<std::size_t>(cl)), b(x, cl), 1e-10) << i;
    EXPECT_NEAR(a.expected_steps[static_cast<std::size_t>(i)], tau(x), 1e-8 * (1 + std::abs(tau(x)))) << i;
  }
  EXPECT_LT(a.max_row_sum_error, 1e-10);
  return a;
}

}  // namespace msfam::graph::testing
