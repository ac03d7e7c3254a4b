// graph::phi_at and graph::match_family (graph/family_placement.hpp): the Hermite
// interpolant reproduces a cubic exactly, and an event's φ_J picks its one family, none,
// or — for families with equal φ_J — the one with the state's network key.
#include <gtest/gtest.h>

#include <cmath>

#include "graph/family_placement.hpp"

namespace msfam::graph {
namespace {

/// φ(γ) = 0.8 + 0.1 γ − 0.3 γ² + 0.2 γ³ sampled with its derivative.
double cubic(double g) { return 0.8 + 0.1 * g - 0.3 * g * g + 0.2 * g * g * g; }
double cubic_slope(double g) { return 0.1 - 0.6 * g + 0.6 * g * g; }

/// Family 0: the cubic on [0, 0.5]; family 1: the cubic + 0.01 on [0.2, 0.4]; family 2: the
/// cubic again on [0, 0.5] (a mirror image: the same φ_J) with another key.
FamilyCurves three_families() {
  FamilyCurves c;
  c.offset = {0};
  auto add = [&](double lo, double hi, double shift, std::int64_t key) {
    for (double g = lo; g <= hi + 1e-12; g += 0.05) {
      c.gamma.push_back(g);
      c.phi.push_back(cubic(g) + shift);
      c.dphi.push_back(cubic_slope(g));
    }
    c.offset.push_back(static_cast<std::int64_t>(c.gamma.size()));
    c.begin.push_back(lo);
    c.end.push_back(hi);
    c.key.push_back(key);
  };
  add(0, 0.5, 0, 11);
  add(0.2, 0.4, 0.01, 12);
  add(0, 0.5, 0, 13);
  return c;
}

TEST(FamilyPlacement, HermiteInterpolationIsExactOnACubic) {
  const FamilyCurves c = three_families();
  for (double g : {0.0, 0.013, 0.21, 0.333, 0.5}) EXPECT_NEAR(phi_at(c, 0, g), cubic(g), 1e-15) << g;
  EXPECT_NEAR(phi_at(c, 1, 0.3), cubic(0.3) + 0.01, 1e-15);
  EXPECT_TRUE(std::isnan(phi_at(c, 1, 0.1))) << "outside the family's interval";
}

TEST(FamilyPlacement, AnEventIsPlacedOnItsOneFamily) {
  const FamilyCurves c = three_families();
  EXPECT_EQ(match_family(c, 0.3, cubic(0.3) + 0.01, 1e-8, false, 0), 1);
  EXPECT_EQ(match_family(c, 0.3, cubic(0.3) + 0.005, 1e-8, false, 0), kNoFamily);
  EXPECT_EQ(match_family(c, 0.1, cubic(0.1) + 0.01, 1e-8, false, 0), kNoFamily) << "family 1 starts at 0.2";
}

TEST(FamilyPlacement, FamiliesWithEqualPhiAreToldApartByTheKey) {
  const FamilyCurves c = three_families();
  EXPECT_EQ(match_family(c, 0.3, cubic(0.3), 1e-8, false, 0), kAmbiguousFamily);
  EXPECT_EQ(match_family(c, 0.3, cubic(0.3), 1e-8, true, 13), 2);
  EXPECT_EQ(match_family(c, 0.3, cubic(0.3), 1e-8, true, 11), 0);
  EXPECT_EQ(match_family(c, 0.3, cubic(0.3), 1e-8, true, 99), kAmbiguousFamily);
}

}  // namespace
}  // namespace msfam::graph
