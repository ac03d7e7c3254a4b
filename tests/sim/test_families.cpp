// Family tracing by continuation (sim/family.hpp): a hand-made case with known ends and
// φ_J(γ), kink and jump classification, agreement with protocol re-jams.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/family.hpp"

using namespace msfam::sim;

namespace {

// Two disks (σ = 1 and 1.4, σ_01 = 1.2) touching through three images: the image offsets
// (0,0), (−1,0), (0,−1) put x1 − x0 at the circumcentre of the lattice triangle
// (0, a1, a2). Its circumradius is L·R1(γ), R1 = √(1+γ²)·√(1+(1−γ)²)/2, so
//   L(γ) = σ_01 / R1(γ),   φ_J(γ) = (π/4)(1 + 1.4²) / L(γ)².
// The triangle is acute (all three forces positive) exactly for 0 < γ < 1; at γ = 0 and
// γ = 1 it is right-angled: one force vanishes while a fourth image (a1 + a2 at γ = 0,
// a2 − a1 at γ = 1) touches, and the network continues on the other diagonal's triangle:
// a kink at each end.
double L_exact(double g) { return 1.2 * 2.0 / (std::sqrt(1 + g * g) * std::sqrt(1 + (1 - g) * (1 - g))); }

NetworkState two_disk_state(double g) {
  NetworkState s;
  const double L = L_exact(g);
  s.cell = {L, g};
  s.x = Vec::Zero(4);
  s.x[2] = L / 2;
  s.x[3] = L * (g * g - g + 1) / 2;
  s.backbone.rattler = {0, 0};
  s.backbone.size = 2;
  for (auto [m, n] : {std::pair{0, 0}, std::pair{-1, 0}, std::pair{0, -1}}) {
    Contact c;
    c.i = 0;
    c.j = 1;
    c.m = m;
    c.n = n;
    c.vx = s.x[2] + L * (m + n * g);
    c.vy = s.x[3] + L * n;
    c.r = std::hypot(c.vx, c.vy);
    c.sigma = 1.2;
    s.backbone.contacts.push_back(c);
  }
  return s;
}

}  // namespace

TEST(Families, TwoDiskFamilyHasExactEndsAndPhi) {
  const Potential pot(Disks{{1.0, 1.4}});
  FamilyOptions opt;
  opt.gamma_min = -0.5;
  opt.gamma_max = 1.5;
  const NetworkState seed = two_disk_state(0.3);
  ASSERT_NEAR(seed.backbone.contacts[1].r, 1.2, 1e-14);
  const Family f = trace_family(pot, seed, opt);
  ASSERT_TRUE(f.valid_seed) << f.failure;
  EXPECT_NEAR(f.gamma_begin(), 0.0, 1e-9);
  EXPECT_NEAR(f.gamma_end(), 1.0, 1e-9);
  EXPECT_LE(f.lower.bracket, 1e-9);
  EXPECT_EQ(f.lower.type, EndType::Kink) << to_string(f.lower.cause);
  EXPECT_EQ(f.upper.type, EndType::Kink) << to_string(f.upper.cause);
  EXPECT_EQ(f.upper.lost.size(), 1u);
  EXPECT_EQ(f.upper.gained.size(), 1u);
  // the kink is continuous in φ_J (phi_next is taken `past` = 1e-7 beyond the end)
  EXPECT_NEAR(f.upper.phi_next, f.upper.phi_end, 2 * opt.past * std::abs(f.points.back().dphi));
  const double area = 0.25 * M_PI * (1 + 1.4 * 1.4);
  for (const auto& q : f.points) {
    const double L = L_exact(q.gamma);
    ASSERT_NEAR(q.phi, area / (L * L), 1e-13) << "gamma " << q.gamma;
    // dφ/dγ from the tangent against the derivative of the closed form
    const double h = 1e-6, Lp = L_exact(q.gamma + h), Lm = L_exact(q.gamma - h);
    EXPECT_NEAR(q.dphi, (area / (Lp * Lp) - area / (Lm * Lm)) / (2 * h), 1e-7);
  }
  // concave up: φ ∝ (1+γ²)(1+(1−γ)²)
  EXPECT_GT(f.min_curvature(), 0);
  EXPECT_GT(f.mean_curvature(), 0);
  // the neighbour across the upper end continues past γ = 1 on a new network
  ASSERT_TRUE(f.upper.has_next);
  const Family g = trace_family(pot, f.upper.next, opt);
  EXPECT_NEAR(g.gamma_begin(), 1.0, 1e-9);
  EXPECT_NEAR(g.points.front().phi, f.points.back().phi, 1e-9);
  EXPECT_EQ(g.lower.type, EndType::Kink);
  EXPECT_FALSE(g.key == f.key && std::abs(g.gamma_begin() - f.gamma_begin()) < 1e-6);
}

TEST(Families, RangeClipsTheFamily) {
  const Potential pot(Disks{{1.0, 1.4}});
  FamilyOptions opt;  // [0, 1/2]
  const Family f = trace_family(pot, two_disk_state(0.3), opt);
  EXPECT_EQ(f.upper.type, EndType::Range);
  EXPECT_DOUBLE_EQ(f.gamma_end(), 0.5);
  EXPECT_NEAR(f.gamma_begin(), 0.0, 1e-9);
}
