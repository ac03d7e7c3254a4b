// Where methods fail (SPEC §9, §10; issue 7): each test shows the failure with a setting
// that provokes it, and that the default avoids it or flags it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "sim/enumerate.hpp"
#include "sim/packing.hpp"
#include "sim/stability.hpp"

namespace msfam::sim {
namespace {

/// An N = 6 catalog at strain gamma from the default (fast) protocol.
const EnumerationResult& catalog6(double gamma) {
  static EnumerationResult at0, at_half;
  EnumerationResult& r = gamma == 0 ? at0 : at_half;
  if (r.trials.empty()) {
    EnumerationOptions o;
    o.n = 6;
    o.gamma = gamma;
    o.seed = 11;
    o.trial_end = 3000;
    o.threads = 2;
    o.protocol = ProtocolOptions::named("fast");
    r = enumerate(o);
  }
  return r;
}

/// The two classes of the catalog with the same backbone size whose fingerprints are nearest.
std::pair<const Packing*, const Packing*> nearest_classes(const Catalog& cat) {
  double best = std::numeric_limits<double>::infinity();
  std::pair<const Packing*, const Packing*> out{nullptr, nullptr};
  for (std::size_t a = 0; a < cat.classes().size(); ++a)
    for (std::size_t b = a + 1; b < cat.classes().size(); ++b) {
      const Packing& pa = cat.states()[static_cast<std::size_t>(cat.classes()[a].states.front())].packing;
      const Packing& pb = cat.states()[static_cast<std::size_t>(cat.classes()[b].states.front())].packing;
      if (pa.backbone_size != pb.backbone_size) continue;
      const double d = Catalog::fingerprint_distance(pa, pb);
      if (d < best) {
        best = d;
        out = {&pa, &pb};
      }
    }
  return out;
}

TEST(FailureModes, TooLooseFingerprintToleranceMergesTwoClasses) {
  const Catalog& cat = catalog6(0).catalog;
  ASSERT_EQ(cat.distinct(), 20);
  const auto [a, b] = nearest_classes(cat);
  ASSERT_NE(a, nullptr);
  const double d = Catalog::fingerprint_distance(*a, *b);
  const double dphi = std::abs(a->phi_j - b->phi_j);
  // The default tolerance (1e-8) sits far below the nearest pair of N = 6 classes.
  EXPECT_GT(d, 10 * CatalogOptions{}.fingerprint_tolerance);
  // Failure: tolerances looser than the gap merge two distinct classes into one.
  CatalogOptions loose;
  loose.fingerprint_tolerance = 2 * d;
  loose.phi_tolerance = 2 * dphi + 1e-12;
  Catalog merged(loose);
  merged.add(*a, 0);
  merged.add(*b, 1);
  merged.finalize();
  EXPECT_EQ(merged.distinct(), 1);
  // Default: two classes, neither flagged (the gap is > uncertain_factor × tolerance).
  Catalog good;
  good.add(*a, 0);
  good.add(*b, 1);
  good.finalize();
  EXPECT_EQ(good.distinct(), 2);
  EXPECT_EQ(good.uncertain(), 0);
  // (φ_J already separates this pair by more than uncertain_factor × phi_tolerance, so
  // no class counts as near: nearest_class is +inf, in any case not below d.)
  EXPECT_GE(good.states()[0].nearest_class, d);
  // A tolerance just below the gap still separates them, but is flagged: the
  // classification is decided by the tolerance, not by a clear margin.
  CatalogOptions close = loose;
  close.fingerprint_tolerance = d / 3;
  Catalog flagged(close);
  flagged.add(*a, 0);
  flagged.add(*b, 1);
  flagged.finalize();
  EXPECT_EQ(flagged.distinct(), 2);
  EXPECT_EQ(flagged.uncertain(), 2);
}

TEST(FailureModes, TooTightToleranceSplitsOneState) {
  // Two trials that reached the same state: their Newton fingerprints agree to ~1e-13.
  const EnumerationResult& run = catalog6(0);
  int state = -1;
  std::int64_t t1 = -1, t2 = -1;
  for (const auto& r : run.trials) {
    if (r.state < 0) continue;
    if (state < 0) {
      state = r.state;
      t1 = r.trial;
    } else if (r.state == state) {
      t2 = r.trial;
      break;
    }
  }
  ASSERT_GE(t2, 0);
  const Potential pot(Disks::bidisperse(6));
  const ProtocolOptions proto = ProtocolOptions::named("fast");
  const Packing p1 = run_trial(pot, 0, proto, 11, t1), p2 = run_trial(pot, 0, proto, 11, t2);
  const double spread = Catalog::fingerprint_distance(p1, p2);
  EXPECT_GT(spread, 0);
  EXPECT_LT(spread, 1e-10);
  // Failure: a tolerance below the trial-to-trial noise splits one state into two classes.
  CatalogOptions tight;
  tight.fingerprint_tolerance = spread / 4;
  tight.phi_tolerance = 1.0;  // let the fingerprint decide
  Catalog split(tight);
  split.add(p1, t1);
  split.add(p2, t2);
  split.finalize();
  EXPECT_EQ(split.distinct(), 2);
  // Default: one state, not flagged (noise 1e-13 << 1e-8 / uncertain_factor).
  Catalog good;
  good.add(p1, t1);
  good.add(p2, t2);
  good.finalize();
  EXPECT_EQ(good.distinct_polarized(), 1);
  EXPECT_EQ(good.states()[0].count, 2);
  EXPECT_EQ(good.uncertain(), 0);
  // A tolerance barely above the noise merges them but flags the state.
  CatalogOptions close = tight;
  close.fingerprint_tolerance = 2 * spread;
  Catalog flagged(close);
  flagged.add(p1, t1);
  flagged.add(p2, t2);
  flagged.finalize();
  EXPECT_EQ(flagged.distinct(), 1);
  EXPECT_TRUE(flagged.states()[0].uncertain);
  EXPECT_NEAR(flagged.states()[0].fingerprint_spread, spread, 1e-20);
}

TEST(FailureModes, RattlerPlacementDoesNotSplitAndARejoinedRattlerIsAnotherClass) {
  const Catalog& cat = catalog6(0).catalog;
  const Packing* with_rattler = nullptr;
  for (const auto& s : cat.states())
    if (s.packing.backbone_size < 6) {
      with_rattler = &s.packing;
      break;
    }
  ASSERT_NE(with_rattler, nullptr) << "no N = 6 state with a rattler";
  int r = 0;
  while (!with_rattler->rattler[static_cast<std::size_t>(r)]) ++r;
  // The same backbone with the rattler elsewhere in its cage (as another trial leaves it).
  Packing moved = *with_rattler;
  moved.x_jam[2 * r] += 0.05;
  moved.x[2 * r] += 0.05;
  // Failure: comparing every disk's position (rattlers included) splits the state.
  Packing all_a = *with_rattler, all_b = moved;
  std::fill(all_a.rattler.begin(), all_a.rattler.end(), 0);
  std::fill(all_b.rattler.begin(), all_b.rattler.end(), 0);
  EXPECT_FALSE(same_state(state_geometry(all_a), state_geometry(all_b)));
  // Default: rattlers are left out of the comparison, so it is one state.
  Catalog good;
  good.add(*with_rattler, 0);
  good.add(moved, 1);
  good.finalize();
  EXPECT_EQ(good.distinct_polarized(), 1);
  // The rattler rejoining the backbone (same φ_J — SPEC §10.5: φ_J alone is not a key)
  // makes another class: the backbone size differs.
  Packing rejoined = *with_rattler;
  rejoined.backbone_size += 1;
  rejoined.rattler[static_cast<std::size_t>(r)] = 0;
  Catalog two;
  EXPECT_FALSE(two.same_class(*with_rattler, rejoined));
}

TEST(FailureModes, NearlyFlatLandscapeSoftModeNeedsARelativeThreshold) {
  // At γ = 1/2 N = 6 packings have genuine modes far below λ_max — nearly flat
  // directions of the landscape (3000 trials here reach ~1e-3 λ_max; SPEC §10.3 reports
  // down to ~2e-6) — while the translation modes sit at ~1e-16.
  const Catalog& cat = catalog6(0.5).catalog;
  const Potential pot(Disks::bidisperse(6));
  const Packing* soft = nullptr;
  double softest = 1;
  for (const auto& s : cat.states())
    if (s.packing.stability.smallest_positive_ratio < softest) {
      softest = s.packing.stability.smallest_positive_ratio;
      soft = &s.packing;
    }
  ASSERT_NE(soft, nullptr);
  EXPECT_LT(softest, 1e-2);
  const Backbone b = find_backbone(pot.contacts(soft->cell, soft->x), 6);
  const Mat m = dynamical_matrix(pot, b);
  // Failure: a coarse threshold (1e-2) rejects a genuine MS packing.
  EXPECT_FALSE(check_stability(m, b.size, 1e-2).mechanically_stable);
  // Default 1e-10: accepted, with margins both ways.
  const StabilityReport def = check_stability(m, b.size);
  EXPECT_TRUE(def.mechanically_stable);
  EXPECT_GT(def.smallest_positive_ratio, 100 * AnalysisOptions{}.ms_threshold);
  EXPECT_LT(std::abs(def.eigenvalues[1]) / def.lambda_max, 1e-12);
}

TEST(FailureModes, EnergyChangeCriterionStallsTheReferenceProtocol) {
  // SPEC §10.2: at V/N ≈ 1e-16 the energy is known only to ~1e-8 relative, so stopping
  // CG on |ΔV|/N < 1e-16 (the published criterion) stops it with residual forces, and
  // the protocol ends in states that are not MS packings or not in the window.
  const Potential pot(Disks::bidisperse(4));
  ProtocolOptions published = ProtocolOptions::named("reference");
  published.minimize.energy_change_per_particle = 1e-16;
  const ProtocolOptions def = ProtocolOptions::named("reference");
  int ms_published = 0, ms_default = 0;
  const int trials = 12;
  for (int t = 0; t < trials; ++t) {
    ms_published += run_trial(pot, 0, published, 5, t).mechanically_stable ? 1 : 0;
    ms_default += run_trial(pot, 0, def, 5, t).mechanically_stable ? 1 : 0;
  }
  EXPECT_LE(ms_published, trials / 2);
  // Default: convergence judged on the force residual; every trial is an MS packing.
  EXPECT_EQ(ms_default, trials);
}

}  // namespace
}  // namespace msfam::sim
