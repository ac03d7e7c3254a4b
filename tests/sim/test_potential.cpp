// Energy, gradient and Hessian of the pair potential in the shear-periodic cell.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sim/packing_objective.hpp"
#include "sim/potential.hpp"
#include "sim/rng.hpp"
#include "sim/jamming.hpp"

using namespace msfam::sim;

namespace {

struct Case {
  int n;
  double alpha;
  double gamma;
  double phi;
};

// Dense random states (many overlaps, several images per pair when L < 2σ_l).
Vec random_state(const Potential& pot, const Cell& cell, std::uint64_t seed) {
  Stream rng(seed, 0);
  return random_positions(pot.n(), cell, rng);
}

class PotentialDerivatives : public ::testing::TestWithParam<Case> {};

TEST_P(PotentialDerivatives, GradientAndHessianMatchFiniteDifferences) {
  const Case c = GetParam();
  const Potential pot(Disks::bidisperse(c.n), PairLaw{c.alpha});
  const Cell cell{pot.disks().side_for_phi(c.phi), c.gamma};
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Vec x = random_state(pot, cell, seed);
    Vec g, g2;
    Mat H;
    const double e = pot.energy_gradient(cell, x, g);
    ASSERT_GT(e, 0.0) << "test state should have overlaps";
    const double e_h = pot.hessian(cell, x, g2, H);
    EXPECT_DOUBLE_EQ(e, e_h);
    EXPECT_LT((g - g2).cwiseAbs().maxCoeff(), 1e-14);
    const double h = 1e-6;
    double worst_g = 0, worst_h = 0;
    for (int k = 0; k < 2 * c.n; ++k) {
      Vec xp = x, xm = x;
      xp[k] += h;
      xm[k] -= h;
      const double fd = (pot.energy(cell, xp) - pot.energy(cell, xm)) / (2 * h);
      worst_g = std::max(worst_g, std::abs(fd - g[k]) / (std::abs(g[k]) + 1e-3));
      Vec gp, gm;
      pot.energy_gradient(cell, xp, gp);
      pot.energy_gradient(cell, xm, gm);
      const Vec col = (gp - gm) / (2 * h);
      worst_h = std::max(worst_h, (col - H.col(k)).cwiseAbs().maxCoeff() / (H.cwiseAbs().maxCoeff()));
    }
    EXPECT_LT(worst_g, 1e-6) << "gradient, seed " << seed;
    EXPECT_LT(worst_h, 1e-5) << "Hessian, seed " << seed;
    EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(
    LawsAndStrains, PotentialDerivatives,
    ::testing::Values(Case{4, 2.0, 0.0, 0.85}, Case{4, 2.0, 0.23, 0.85}, Case{4, 2.5, 0.5, 0.85},
                      Case{6, 2.0, 0.0, 0.80}, Case{6, 2.5, 0.0, 0.80}, Case{6, 2.0, 0.37, 0.80},
                      Case{6, 2.5, -0.41, 0.80}, Case{10, 2.0, 0.5, 0.84}, Case{10, 2.5, 1.7, 0.84}));

// Independent reference: plain sum over a block of images with no minimum-image
// reduction at all, V = Σ_{i<j} Σ_{|m|,|n|≤3} V2(|x_j + m a1 + n a2 − x_i|).
double brute_force_energy(const Potential& pot, const Cell& cell, const Vec& x) {
  double e = 0;
  for (int i = 0; i < pot.n(); ++i)
    for (int j = i + 1; j < pot.n(); ++j)
      for (int m = -4; m <= 4; ++m)
        for (int n = -4; n <= 4; ++n) {
          const double vx = x[2 * j] - x[2 * i] + m * cell.L + n * cell.gamma * cell.L;
          const double vy = x[2 * j + 1] - x[2 * i + 1] + n * cell.L;
          const double r = std::hypot(vx, vy), s = pot.disks().sigma(i, j);
          if (r < s) e += pot.law().energy(1 - r / s);
        }
  return e;
}

TEST(Potential, AllImagesMatchBruteForceSumIncludingSmallCells) {
  for (int n : {2, 4, 6, 10}) {  // 6 and 10: the two-pairs-per-register loop
    const Potential pot(Disks::bidisperse(n));
    for (double gamma : {0.0, 0.2, 0.5, 0.9})
      for (std::uint64_t seed = 1; seed <= 10; ++seed) {
        const Cell cell{pot.disks().side_for_phi(0.88), gamma};
        const Vec x = random_state(pot, cell, seed);
        EXPECT_NEAR(pot.energy(cell, x), brute_force_energy(pot, cell, x), 1e-13)
            << "n=" << n << " gamma=" << gamma << " seed=" << seed;
      }
  }
}

TEST(Potential, CurvatureFromPairTermsEqualsTheHessianAlongD) {
  // The CG line search takes dᵀHd from the pair terms of the last evaluation; it must be
  // the full Hessian's, images included (N = 4: several images per pair).
  for (int n : {4, 6, 10}) {
    const Potential pot(Disks::bidisperse(n));
    for (double gamma : {0.0, 0.3}) {
      const Cell cell{pot.disks().side_for_phi(0.9), gamma};
      const Vec x = random_state(pot, cell, 7);
      Vec g, g2;
      Mat H;
      std::vector<PairTerm> terms;
      const double e = pot.energy_gradient(cell, x, g, terms);
      EXPECT_EQ(e, pot.hessian(cell, x, g2, H));
      EXPECT_EQ(g, g2);
      Stream rng(11, static_cast<std::uint64_t>(n));
      Vec d(2 * n);
      for (Eigen::Index k = 0; k < d.size(); ++k) d[k] = rng.uniform() - 0.5;
      const double expected = d.dot(H * d);
      EXPECT_NEAR(curvature(terms, d), expected, 1e-12 * std::abs(expected)) << "n=" << n;
    }
  }
}

TEST(Potential, LineMinimumFindsTheMinimumAlongDWherePairsOpen) {
  // CG's first trial step (sim::line_minimum): the states of the reference protocol's
  // minimizations — a relaxed unjammed state compressed by Δφ = 1e-4, so that its
  // touching pairs overlap slightly — searched along d = −g. The true minimum along the
  // line is the first a where the directional derivative g(x + a d)·d stops being
  // negative (bisection on the exact energy gradient). The Newton step −g·d / dᵀHd is
  // that point only while no pair opens; line_minimum must be it in every case.
  int cases = 0, newton_short = 0;
  for (int n : {6, 10}) {
    const Potential pot(Disks::bidisperse(n));
    for (std::uint64_t seed = 1; seed <= 60; ++seed) {
      Cell cell{pot.disks().side_for_phi(0.72), 0.0};
      Stream rng(seed, 3);
      Vec x = random_positions(n, cell, rng);
      PackingObjective f(pot, cell);
      MinimizeOptions mo;
      mo.gauss_newton = true;
      if (minimize(MinimizerKind::LM, f, x, mo).jammed()) continue;
      rescale(pot.disks(), cell, x, pot.disks().phi(cell.L) + 1e-4);
      Vec g, gt;
      std::vector<PairTerm> terms, terms_t;
      pot.energy_gradient(cell, x, g, terms);
      if (terms.empty()) continue;
      const Vec d = -g;
      auto slope = [&](double a) {
        pot.energy_gradient(cell, x + a * d, gt, terms_t);
        return gt.dot(d);
      };
      double lo = 0, hi = 1e-6;
      while (slope(hi) < 0) hi *= 2;
      for (int k = 0; k < 200 && hi - lo > 1e-15 * hi; ++k) (slope(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
      // Pairs that close along d are outside the model (CG's Wolfe test sees them).
      pot.energy_gradient(cell, x + hi * d, gt, terms_t);
      const bool closes = std::any_of(terms_t.begin(), terms_t.end(), [&](const PairTerm& t) {
        return std::none_of(terms.begin(), terms.end(), [&](const PairTerm& u) { return u.i == t.i && u.j == t.j; });
      });
      if (closes) continue;
      ++cases;
      const double exact = hi, step = line_minimum(terms, d), newton = d.squaredNorm() / curvature(terms, d);
      EXPECT_NEAR(step, exact, 1e-2 * exact) << "n=" << n << " seed=" << seed << " newton=" << newton;
      if (newton < 0.9 * exact) ++newton_short;
    }
  }
  EXPECT_GE(cases, 40);
  // The point of the model: for a good share of these states the Newton step is short.
  EXPECT_GE(newton_short, cases / 10) << cases << " cases";
}

TEST(Potential, ClosestApproachGivesTheFirstTouchUnderRescaling) {
  // From a state without overlap at φ, scaling positions with the cell keeps V = 0 up to
  // φ·ρ² and overlaps just beyond (the reference protocol skips steps on this).
  for (int n : {4, 6, 10}) {
    const Potential pot(Disks::bidisperse(n));
    const double phi = 0.04;  // dilute enough that random states often have no overlap
    int checked = 0;
    for (std::uint64_t seed = 1; seed <= 40 && checked < 3; ++seed) {
      Cell cell{pot.disks().side_for_phi(phi), 0.37};
      Vec x = random_state(pot, cell, seed);
      if (pot.energy(cell, x) > 0) continue;
      const double rho = pot.closest_approach(cell, x, std::sqrt(1.0 / phi));
      ASSERT_GT(rho, 1.0);
      Cell below = cell, above = cell;
      Vec xb = x, xa = x;
      rescale(pot.disks(), below, xb, phi * rho * rho * (1 - 1e-9));
      rescale(pot.disks(), above, xa, phi * rho * rho * (1 + 1e-6));
      EXPECT_EQ(pot.energy(below, xb), 0.0) << "n=" << n << " seed=" << seed;
      EXPECT_GT(pot.energy(above, xa), 0.0) << "n=" << n << " seed=" << seed;
      ++checked;
    }
    EXPECT_EQ(checked, 3) << "n=" << n;
  }
}

TEST(Potential, AnyCloserThanAgreesWithTheClosestApproach) {
  // The reference protocol asks any_closer_than(b) (a one-image loop that stops at the
  // first hit) before it scans for the closest approach out to sqrt(1/φ): "yes" must mean
  // that the wide scan's ρ is below b, "no" that it is not, up to rounding.
  int yes = 0, no = 0;
  for (int n : {4, 6, 10}) {
    const Potential pot(Disks::bidisperse(n));
    for (double phi : {0.05, 0.3, 0.6}) {
      for (std::uint64_t seed = 1; seed <= 10; ++seed) {
        const Cell cell{pot.disks().side_for_phi(phi), 0.37};
        const Vec x = random_state(pot, cell, seed);
        const double wide = pot.closest_approach(cell, x, std::sqrt(1.0 / phi));
        if (!(wide < std::sqrt(1.0 / phi))) continue;  // no pair within the wide scan
        EXPECT_TRUE(pot.any_closer_than(cell, x, wide * (1 + 1e-13))) << "n=" << n << " seed=" << seed;
        EXPECT_FALSE(pot.any_closer_than(cell, x, wide * (1 - 1e-13))) << "n=" << n << " seed=" << seed;
        for (double b : {1.0001, 1.01, 1.1}) {
          if (pot.any_closer_than(cell, x, b)) {
            EXPECT_LT(wide, b * (1 + 1e-15)) << "n=" << n << " phi=" << phi << " seed=" << seed;
            ++yes;
          } else {
            EXPECT_GE(wide, b * (1 - 1e-15)) << "n=" << n << " phi=" << phi << " seed=" << seed;
            ++no;
          }
        }
      }
    }
  }
  EXPECT_GT(yes, 20);
  EXPECT_GT(no, 20);
}

TEST(Potential, NearContactsCountPairImagesWithinTheTolerance) {
  // Two disks of a 2-disk cell at separation σ(1 + 5e-5) along x, and a small cell
  // (N = 4, φ = 0.9) where a pair touches through two images: near_contacts with the
  // tolerance 0 agrees with the overlap count, and σ(1 + 1e-4) catches the near pair.
  const Potential two(Disks::bidisperse(2));
  const double s = two.disks().sigma(0, 1);
  const Cell cell{4.0 * s, 0.2};
  Vec x(4);
  x << 0.1, 0.2, 0.1 + s * (1 + 5e-5), 0.2;
  EXPECT_EQ(two.near_contacts(cell, x, 1e-5), 0);
  EXPECT_EQ(two.near_contacts(cell, x, 1e-4), 1);
  const Potential four(Disks::bidisperse(4));
  const Cell small{four.disks().side_for_phi(0.9), 0.0};
  for (std::uint64_t seed = 1; seed < 6; ++seed) {
    const Vec y = random_state(four, small, seed);
    EXPECT_EQ(four.near_contacts(small, y, 1e-300), static_cast<int>(four.contacts(small, y).size()));
  }
}

TEST(Potential, SmallCellHasPairsTouchingThroughTwoImages) {
  // N=4 at φ≈0.83: L ≈ 2.37 < 2σ_l, so some pair must touch through two images in a
  // dense state; minimum image alone would miss energy (docs/methods.md §10.1).
  const Potential pot(Disks::bidisperse(4));
  const Cell cell{pot.disks().side_for_phi(0.9), 0.0};
  bool found = false;
  for (std::uint64_t seed = 1; seed < 50 && !found; ++seed) {
    const Vec x = random_state(pot, cell, seed);
    const auto cs = pot.contacts(cell, x);
    for (std::size_t a = 0; a < cs.size(); ++a)
      for (std::size_t b = a + 1; b < cs.size(); ++b)
        found = found || (cs[a].i == cs[b].i && cs[a].j == cs[b].j);
  }
  EXPECT_TRUE(found);
}

TEST(Potential, ZeroStrainIsThePlainPeriodicCell) {
  const Potential pot(Disks::bidisperse(6));
  const Cell sheared{pot.disks().side_for_phi(0.82), 0.0};
  const Vec x = random_state(pot, sheared, 5);
  // Plain periodic cell: minimum image per coordinate, then all images, no shear term.
  double e = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = i + 1; j < 6; ++j)
      for (int m = -2; m <= 2; ++m)
        for (int n = -2; n <= 2; ++n) {
          double dx = x[2 * j] - x[2 * i], dy = x[2 * j + 1] - x[2 * i + 1];
          dx -= sheared.L * std::round(dx / sheared.L);
          dy -= sheared.L * std::round(dy / sheared.L);
          const double r = std::hypot(dx + m * sheared.L, dy + n * sheared.L);
          const double s = pot.disks().sigma(i, j);
          if (r < s) e += 0.5 * (1 - r / s) * (1 - r / s);
        }
  EXPECT_NEAR(pot.energy(sheared, x), e, 1e-14);
}

TEST(Potential, StrainHasUnitPeriod) {
  const Potential pot(Disks::bidisperse(6), PairLaw{2.5});
  for (double gamma : {0.0, 0.13, 0.5, 0.77}) {
    const Cell a{pot.disks().side_for_phi(0.84), gamma}, b{a.L, gamma + 1.0}, c{a.L, gamma - 3.0};
    const Vec x = random_state(pot, a, 3);
    Vec ga, gb, gc;
    const double ea = pot.energy_gradient(a, x, ga);
    EXPECT_NEAR(pot.energy_gradient(b, x, gb), ea, 1e-13 * std::max(1.0, ea));
    EXPECT_NEAR(pot.energy_gradient(c, x, gc), ea, 1e-13 * std::max(1.0, ea));
    EXPECT_LT((ga - gb).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((ga - gc).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Potential, MirrorStrainIsMirrorImage) {
  // γ ↔ −γ under x → −x (docs/methods.md §1).
  const Potential pot(Disks::bidisperse(6));
  const Cell a{pot.disks().side_for_phi(0.84), 0.31}, b{a.L, -0.31};
  Vec x = random_state(pot, a, 9), y = x;
  for (int i = 0; i < 6; ++i) y[2 * i] = -x[2 * i];
  EXPECT_NEAR(pot.energy(a, x), pot.energy(b, y), 1e-14);
}

TEST(PairLaw, HertzDerivatives) {
  const PairLaw law{2.5};
  const double s = 1.2, r = 1.1, h = 1e-7;
  auto V = [&](double rr) { return law.energy(1 - rr / s); };
  EXPECT_NEAR(law.dvdr(1 - r / s, s), (V(r + h) - V(r - h)) / (2 * h), 1e-8);
  EXPECT_NEAR(law.d2vdr2(1 - r / s, s), (law.dvdr(1 - (r + h) / s, s) - law.dvdr(1 - (r - h) / s, s)) / (2 * h), 1e-6);
}

}  // namespace
