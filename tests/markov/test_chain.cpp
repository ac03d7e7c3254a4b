// Tests of Markov chains from transition counts (markov/chain.hpp).
#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "markov/chain.hpp"

namespace mk = msfam::markov;

TEST(Chain, TwoStateChainFromCounts) {
  // counts 0→0: 3, 0→1: 1, 1→0: 2, 1→1: 2  ⇒  P = [[3/4, 1/4], [1/2, 1/2]],
  // π = (b, a)/(a + b) with a = 1/4, b = 1/2  ⇒  π = (2/3, 1/3).
  const auto c = mk::chain_from_counts(0, {0, 0, 1, 1}, {0, 1, 0, 1}, {3, 1, 2, 2});
  EXPECT_EQ(c.states, 2);
  EXPECT_EQ(c.observations, 8);
  EXPECT_DOUBLE_EQ(c.P.coeff(0, 1), 0.25);
  const auto d = mk::stationary_direct(c);
  EXPECT_NEAR(d.pi[0], 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(d.pi[1], 1.0 / 3.0, 1e-12);
  EXPECT_LT(d.residual, 1e-15);
  const auto p = mk::stationary_power(c);
  EXPECT_TRUE(p.converged);
  EXPECT_NEAR(p.pi[0], 2.0 / 3.0, 1e-12);
}

TEST(Chain, BirthDeathChainHandSolved) {
  // P = [[1/2, 1/2, 0], [1/4, 1/2, 1/4], [0, 1/2, 1/2]] ⇒ π = (1/4, 1/2, 1/4) (detailed
  // balance: π0/2 = π1/4, π1/4 = π2/2). Repeated pairs in the input are summed.
  const auto c = mk::chain_from_counts(3, {0, 0, 1, 1, 1, 2, 2, 1}, {0, 1, 0, 1, 2, 1, 2, 1},
                                       {2, 2, 1, 1, 1, 2, 2, 1});
  const auto d = mk::stationary_direct(c);
  EXPECT_NEAR(d.pi[0], 0.25, 1e-12);
  EXPECT_NEAR(d.pi[1], 0.50, 1e-12);
  EXPECT_NEAR(d.pi[2], 0.25, 1e-12);
  EXPECT_EQ(d.closed_classes, 1);
  EXPECT_EQ(d.transient, 0);
}

TEST(Chain, ReducibleChainWithCycleTransientAndDeadEnd) {
  // 0 → 1 or 3 (1/2 each), transient; {1, 2} a deterministic 2-cycle (periodic closed
  // class); 3 absorbing; 4 never observed (dead end of the data → self-loop).
  // Uniform start: a_{1,2} = (2 + 1/2)/5, a_3 = (1 + 1/2)/5, a_4 = 1/5; π on the cycle is
  // split evenly: π = (0, 1/4, 1/4, 3/10, 1/5).
  const auto c = mk::chain_from_counts(5, {0, 0, 1, 2, 3}, {1, 3, 2, 1, 3}, {5, 5, 7, 7, 2});
  EXPECT_EQ(c.observed, (std::vector<std::uint8_t>{1, 1, 1, 1, 0}));
  const auto cl = mk::chain_classes(c);
  EXPECT_EQ(cl.closed_classes, 3);
  EXPECT_EQ(cl.transient, 1);
  EXPECT_EQ(cl.closed_id[0], -1);
  EXPECT_EQ(cl.closed_id[1], cl.closed_id[2]);
  const std::vector<double> expect = {0, 0.25, 0.25, 0.3, 0.2};
  const auto d = mk::stationary_direct(c);
  const auto p = mk::stationary_power(c);
  EXPECT_TRUE(p.converged);
  EXPECT_TRUE(p.lazy);  // the 2-cycle has period 2
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(d.pi[i], expect[i], 1e-12) << i;
    EXPECT_NEAR(p.pi[i], expect[i], 1e-12) << i;
  }
  EXPECT_EQ(d.pi[0], 0.0);  // transient: exactly zero in the direct solve
  EXPECT_EQ(mk::significant_states(d.pi, 1e-6), 4);
  // A start distribution concentrated on 0 splits 1/2 - 1/2.
  Eigen::VectorXd p0 = Eigen::VectorXd::Zero(5);
  p0[0] = 1;
  const auto d0 = mk::stationary_direct(c, p0);
  EXPECT_NEAR(d0.pi[1] + d0.pi[2], 0.5, 1e-12);
  EXPECT_NEAR(d0.pi[3], 0.5, 1e-12);
  EXPECT_NEAR(d0.pi[4], 0.0, 1e-15);
}

TEST(Chain, DirectAndPowerAgreeOnRandomSparseChain) {
  // 10^4 states, ~6 non-zeros per row, jumps up to ±200 states: local enough for a sparse
  // LU, mixed enough for power iteration (~2·10^4 products) — about a second each.
  const auto c = mk::random_chain(10000, 4, 11, 200);
  EXPECT_EQ(c.states, 10000);
  const auto d = mk::stationary_direct(c);
  const auto p = mk::stationary_power(c, 1e-14);
  EXPECT_TRUE(p.converged);
  EXPECT_FALSE(p.lazy);  // self-loops everywhere: aperiodic, no lazy chain needed
  EXPECT_EQ(d.closed_classes, 1);
  EXPECT_LT(d.residual, 1e-13);
  EXPECT_LT(p.residual, 1e-13);
  EXPECT_LT((d.pi - p.pi).lpNorm<1>(), 1e-10);
  EXPECT_NEAR(d.pi.sum(), 1.0, 1e-14);
  EXPECT_GE(d.pi.minCoeff(), 0.0);
}

TEST(Chain, DirectAndPowerAgreeOnSmallExpanderChain) {
  // Global random jumps: the LU fills in almost completely, fine at 1500 states.
  const auto c = mk::random_chain(1500, 4, 5);
  const auto d = mk::stationary_direct(c);
  const auto p = mk::stationary_power(c, 1e-15);
  EXPECT_LT((d.pi - p.pi).lpNorm<1>(), 1e-11);
  // With a tiny memory limit the direct solve refuses instead of exhausting memory.
  EXPECT_THROW((void)mk::stationary_direct(c, {}, 1e3), mk::DirectSolveTooLarge);
}

TEST(Chain, StepConservesProbability) {
  const auto c = mk::random_chain(1000, 6, 3);
  Eigen::VectorXd p = Eigen::VectorXd::Zero(1000);
  p[17] = 1;
  for (int t = 0; t < 50; ++t) {
    const Eigen::VectorXd q = mk::chain_step(c, p);
    EXPECT_NEAR(q.sum(), 1.0, 1e-13);
    EXPECT_GE(q.minCoeff(), 0.0);
    p = q;
  }
}

TEST(Chain, BadInputIsRejected) {
  EXPECT_THROW((void)mk::chain_from_counts(2, {0, 1}, {1}, {1, 1}), std::invalid_argument);
  EXPECT_THROW((void)mk::chain_from_counts(2, {0, 2}, {1, 0}, {1, 1}), std::invalid_argument);
  EXPECT_THROW((void)mk::chain_from_counts(2, {0, -1}, {1, 0}, {1, 1}), std::invalid_argument);
  EXPECT_THROW((void)mk::chain_from_counts(2, {0, 1}, {1, 0}, {1, -3}), std::invalid_argument);
  EXPECT_THROW((void)mk::chain_from_counts(0, {}, {}, {}), std::invalid_argument);
  mk::SparseRM bad(2, 2);
  bad.insert(0, 0) = 0.5;
  bad.insert(1, 1) = 1.0;
  EXPECT_THROW((void)mk::chain_from_matrix(bad), std::invalid_argument);
}

TEST(Chain, StronglyConnectedComponentsOfALongPath) {
  // 0 → 1 → … → n−1 → n−1: n−1 transient singletons and one absorbing state; exercises the
  // iterative DFS depth (a recursive one would overflow the stack at this length).
  const int n = 200000;
  std::vector<std::int64_t> from, to, count;
  for (int i = 0; i < n; ++i) {
    from.push_back(i);
    to.push_back(std::min(i + 1, n - 1));
    count.push_back(1);
  }
  const auto c = mk::chain_from_counts(n, from, to, count);
  const auto cl = mk::chain_classes(c);
  EXPECT_EQ(cl.closed_classes, 1);
  EXPECT_EQ(cl.transient, n - 1);
  const auto d = mk::stationary_direct(c);
  EXPECT_NEAR(d.pi[n - 1], 1.0, 1e-12);
}
