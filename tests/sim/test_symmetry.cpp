// Polarizations and state identity on hand-made configurations (docs/methods.md §4).
#include <gtest/gtest.h>

#include "sim/symmetry.hpp"

using namespace msfam::sim;

namespace {

StateGeometry make(double L, double gamma, std::vector<Vec2> pos, std::vector<double> diam) {
  StateGeometry g;
  g.cell = {L, gamma};
  g.position = std::move(pos);
  g.diameter = std::move(diam);
  return g;
}

// An asymmetric arrangement of 3 small and 3 large disks in a cell of side 3.
StateGeometry asymmetric(double gamma) {
  return make(3.0, gamma, {{0.1, 0.2}, {1.3, 0.4}, {0.7, 1.9}, {2.2, 1.1}, {1.6, 2.5}, {2.8, 2.2}},
              {1, 1, 1, 1.4, 1.4, 1.4});
}

TEST(Symmetry, LatticeSymmetriesDependOnStrain) {
  EXPECT_EQ(lattice_symmetries({3.0, 0.0}).size(), 8u);
  EXPECT_EQ(lattice_symmetries({3.0, 1.0}).size(), 8u);
  EXPECT_EQ(lattice_symmetries({3.0, 0.5}).size(), 4u);
  EXPECT_EQ(lattice_symmetries({3.0, -0.5}).size(), 4u);
  EXPECT_EQ(lattice_symmetries({3.0, 0.23}).size(), 2u);
}

TEST(Symmetry, AsymmetricPackingHasFourPolarizationsAtIntegerStrainTwoAtHalfOneElse) {
  EXPECT_EQ(count_polarizations(asymmetric(0.0)), 4);
  EXPECT_EQ(count_polarizations(asymmetric(0.5)), 2);
  EXPECT_EQ(count_polarizations(asymmetric(0.23)), 1);
}

TEST(Symmetry, FourfoldSymmetricPackingHasOnePolarization) {
  // Square lattice of equal disks: invariant under every roto-inversion of the square.
  const auto g = make(2.0, 0.0, {{0, 0}, {1, 0}, {0, 1}, {1, 1}}, {1, 1, 1, 1});
  EXPECT_EQ(count_polarizations(g), 1);
}

TEST(Symmetry, MirrorSymmetricPackingHasTwoPolarizations) {
  // Invariant under x → −x (pairs at ±x plus disks on the axis x = 0), but not under
  // a 90° rotation: orbit of 8 / |{I, Mx, −I, −Mx}| = 2 states.
  const auto g = make(3.0, 0.0, {{0.0, 0.3}, {0.9, 1.2}, {-0.9, 1.2}, {0.0, 2.0}, {1.2, 2.6}, {-1.2, 2.6}},
                      {1, 1, 1, 1.4, 1.4, 1.4});
  EXPECT_EQ(count_polarizations(g), 2);
}

TEST(Symmetry, SameStateUpToTranslationRelabelingAndHalfTurn) {
  const StateGeometry a = asymmetric(0.0);
  StateGeometry b = a;
  // Translate, wrap through the boundary, swap two small disks and two large ones.
  for (auto& p : b.position) p += Vec2(1.7, -2.4);
  std::swap(b.position[0], b.position[2]);
  std::swap(b.position[3], b.position[5]);
  EXPECT_TRUE(same_state(a, b));
  EXPECT_TRUE(same_state(a, transformed(b, -Mat2::Identity())));
  // A mirror image or a quarter turn is a different state (a polarization).
  Mat2 mirror;
  mirror << -1, 0, 0, 1;
  Mat2 quarter;
  quarter << 0, -1, 1, 0;
  EXPECT_FALSE(same_state(a, transformed(a, mirror)));
  EXPECT_FALSE(same_state(a, transformed(a, quarter)));
  // Swapping a small and a large disk is not a relabeling.
  StateGeometry c = a;
  std::swap(c.diameter[0], c.diameter[3]);
  EXPECT_FALSE(same_state(a, c));
}

TEST(Symmetry, SheardCellUsesLeesEdwardsImages) {
  // At γ = 0.3 a disk moved by the lattice vector a2 = (γL, L) is the same state.
  StateGeometry a = asymmetric(0.3);
  StateGeometry b = a;
  b.position[1] += Vec2(0.3 * 3.0, 3.0);
  EXPECT_TRUE(same_state(a, b));
  b.position[1] += Vec2(0.05, 0);
  EXPECT_FALSE(same_state(a, b));
}

}  // namespace
