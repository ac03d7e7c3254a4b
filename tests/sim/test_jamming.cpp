// Jamming protocols, the exact jamming point and the MS test.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/jamming_point.hpp"
#include "sim/packing.hpp"
#include "sim/packing_objective.hpp"

using namespace msfam::sim;

namespace {

TEST(JammingPoint, SquareLatticeOfEqualDisksJamsAtPiOverFour) {
  // Four unit disks on a 2×2 square lattice in an L×L cell jam at L = 2 exactly:
  // φ_J = 4·(π/4)/4 = π/4. Every disk touches its right neighbour directly and through
  // the periodic image (two images of one pair), so 8 contacts on 7 degrees of freedom
  // (hyperstatic: the least-squares solve is needed, docs/methods.md §10.4). The rows could buckle
  // into zigzags with L < 2 (the lattice is floppy), so the start is on the lattice:
  // minimum-norm Gauss–Newton steps then keep every row straight and L = 2 is the answer.
  Disks disks;
  disks.diameter = {1, 1, 1, 1};
  const Cell cell{2.02, 0.0};
  Vec x(8);
  x << 0.3, 0.2, 1.31, 0.2, 0.3, 1.21, 1.31, 1.21;
  const Potential pot(disks);
  // Contacts at a slightly compressed copy define the network.
  Cell squeezed = cell;
  Vec xs = x * (1.98 / 2.02);
  squeezed.L = 1.98;
  const Backbone b = find_backbone(pot.contacts(squeezed, xs), 4);
  ASSERT_EQ(b.size, 4);
  ASSERT_EQ(b.contacts.size(), 8u);
  const JammingPoint jp = solve_jamming_point(disks, squeezed, xs, b);
  ASSERT_TRUE(jp.converged) << jp.failure;
  EXPECT_NEAR(jp.cell.L, 2.0, 1e-14);
  EXPECT_NEAR(jp.phi_j, M_PI / 4, 1e-14);
  EXPECT_LT(jp.max_residual, 1e-14);
  ASSERT_TRUE(jp.forces_positive);
}

TEST(JammingPoint, ForcesBalanceOnEveryParticle) {
  const Potential pot(Disks::bidisperse(6));
  const Packing p = run_trial(pot, 0.0, ProtocolOptions::named("fast"), 3, 0);
  ASSERT_TRUE(p.mechanically_stable) << p.failure;
  ASSERT_EQ(p.forces.size(), p.contacts.size());
  std::vector<double> fx(6, 0), fy(6, 0);
  double fmax = 0;
  // Directions at the jamming geometry (from the stored jamming positions).
  for (std::size_t c = 0; c < p.contacts.size(); ++c) {
    const Contact& k = p.contacts[c];
    const double vx = p.x_jam[2 * k.j] - p.x_jam[2 * k.i] + p.jam_cell.L * (k.m + k.n * p.jam_cell.gamma);
    const double vy = p.x_jam[2 * k.j + 1] - p.x_jam[2 * k.i + 1] + p.jam_cell.L * k.n;
    const double r = std::hypot(vx, vy);
    EXPECT_NEAR(r, k.sigma, 1e-13);
    EXPECT_GT(p.forces[c], 0);
    fx[k.j] += p.forces[c] * vx / r;
    fy[k.j] += p.forces[c] * vy / r;
    fx[k.i] -= p.forces[c] * vx / r;
    fy[k.i] -= p.forces[c] * vy / r;
    fmax = std::max(fmax, p.forces[c]);
  }
  for (int i = 0; i < 6; ++i) {
    EXPECT_LT(std::abs(fx[i]), 1e-12 * fmax);
    EXPECT_LT(std::abs(fy[i]), 1e-12 * fmax);
  }
}

class Protocols : public ::testing::TestWithParam<std::string> {};

TEST_P(Protocols, ReachTheTargetWindowAtAGenuineMSPacking) {
  const Potential pot(Disks::bidisperse(4));
  const ProtocolOptions opt = ProtocolOptions::from_spec(GetParam());
  int ms = 0;
  for (int t = 0; t < 20; ++t) {
    const Packing p = run_trial(pot, 0.0, opt, 17, t);
    if (!p.mechanically_stable) continue;
    ++ms;
    const double e = pot.energy(p.cell, p.x) / 4;
    EXPECT_GT(e, 1e-16);
    EXPECT_LT(e, 2e-16);
    EXPECT_EQ(p.stability.positive_modes, 2 * (p.backbone_size - 1));
    // The protocol stops just above the exact jamming point (docs/methods.md §10.6).
    EXPECT_GT(p.phi_protocol - p.phi_j, 0);
    EXPECT_LT(p.phi_protocol - p.phi_j, 1e-7);
  }
  EXPECT_GE(ms, 18);
}

INSTANTIATE_TEST_SUITE_P(ByName, Protocols, ::testing::Values("reference", "fast", "reference:gn"));

TEST(Protocols, UnknownNameIsRejected) {
  EXPECT_THROW(ProtocolOptions::named("lammps"), std::invalid_argument);
  EXPECT_THROW(ProtocolOptions::from_spec("reference:bfgs"), std::invalid_argument);
}

TEST(Protocols, MinimizerNamesChooseTheModelMatrix) {
  // "lm" keeps the protocol's model matrix (full Hessian for the reference protocol,
  // Gauss–Newton for the fast ones); "gn" asks for Gauss–Newton whatever the protocol.
  ProtocolOptions ref = ProtocolOptions::named("reference");
  EXPECT_EQ(ref.minimizer, MinimizerKind::CG);
  ref.set_minimizer("lm");
  EXPECT_EQ(ref.minimizer, MinimizerKind::LM);
  EXPECT_FALSE(ref.minimize.gauss_newton);
  const ProtocolOptions gn = ProtocolOptions::from_spec("reference:gn");
  EXPECT_EQ(gn.name, "reference");
  EXPECT_EQ(gn.minimizer, MinimizerKind::LM);
  EXPECT_TRUE(gn.minimize.gauss_newton);
  EXPECT_EQ(gn.dphi_initial, ref.dphi_initial);
  ProtocolOptions fast = ProtocolOptions::named("fast");
  fast.set_minimizer("lm");
  EXPECT_TRUE(fast.minimize.gauss_newton);
  fast.set_minimizer("cg");
  EXPECT_EQ(fast.minimizer, MinimizerKind::CG);
}

TEST(Stability, MSThresholdSeparatesTranslationModes) {
  const Potential pot(Disks::bidisperse(6));
  const Packing p = run_trial(pot, 0.5, ProtocolOptions::named("fast"), 5, 1);
  ASSERT_TRUE(p.mechanically_stable) << p.failure;
  const auto& ev = p.stability.eigenvalues;
  // Two translation modes near zero, the rest above 1e-10 λ_max.
  EXPECT_LT(std::abs(ev[0]), 1e-12 * p.stability.lambda_max);
  EXPECT_LT(std::abs(ev[1]), 1e-12 * p.stability.lambda_max);
  EXPECT_GT(ev[2], 1e-10 * p.stability.lambda_max);
  // A threshold of 0 rejects every packing (docs/methods.md §10.3): the translation modes come out
  // at ±1e-16 λ_max and are counted as positive or fail the no-negative-mode test.
  const Backbone b = find_backbone(pot.contacts(p.cell, p.x), 6);
  EXPECT_FALSE(check_stability(dynamical_matrix(pot, b), b.size, 0.0).mechanically_stable);
  EXPECT_TRUE(check_stability(dynamical_matrix(pot, b), b.size, 1e-10).mechanically_stable);
}

TEST(Stability, RattlersAreRemovedRepeatedly) {
  // A chain: 0 touches 1 only; 1 touches 0 and 2; 2..4 a triangle-ish cluster with
  // three contacts each after removing 0 and then 1.
  std::vector<Contact> cs;
  auto add = [&](int i, int j) {
    Contact c;
    c.i = i;
    c.j = j;
    cs.push_back(c);
  };
  add(0, 1);
  add(1, 2);
  add(1, 3);
  for (int k = 0; k < 2; ++k) {
    add(2, 3);
    add(2, 4);
    add(3, 4);
  }
  const Backbone b = find_backbone(cs, 5);
  EXPECT_EQ(b.size, 3);
  EXPECT_EQ(b.rattler, (std::vector<std::uint8_t>{1, 1, 0, 0, 0}));
  EXPECT_EQ(b.contacts.size(), 6u);
}

}  // namespace
