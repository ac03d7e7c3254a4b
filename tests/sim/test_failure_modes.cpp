// Where methods fail (docs/methods.md §9, §10): each test shows the failure with a setting
// that provokes it, and that the default avoids it or flags it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "sim/enumerate.hpp"
#include "sim/packing.hpp"
#include "sim/packing_objective.hpp"
#include "sim/shear.hpp"
#include "sim/stability.hpp"
#include "sim/symmetry.hpp"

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
  // The rattler rejoining the backbone (same φ_J — docs/methods.md §10.5: φ_J alone is not a key)
  // makes another class: the backbone size differs.
  Packing rejoined = *with_rattler;
  rejoined.backbone_size += 1;
  rejoined.rattler[static_cast<std::size_t>(r)] = 0;
  Catalog two;
  EXPECT_FALSE(two.same_class(*with_rattler, rejoined));
}

TEST(FailureModes, NearlyFlatLandscapeSoftModeNeedsARelativeThreshold) {
  // At γ = 1/2 N = 6 packings have genuine modes far below λ_max — nearly flat
  // directions of the landscape (3000 trials here reach ~1e-3 λ_max; docs/methods.md §10.3:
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
  // docs/methods.md §10.2: at V/N ≈ 1e-16 the energy is known only to ~1e-8 relative, so stopping
  // CG on |ΔV|/N < 1e-16 (the published criterion) stops it with residual forces, and
  // the protocol ends in states that are not MS packings or not in the window. N = 6, 40
  // trials of seed 5: 16 end MS with CG's breakpoint line step (1 with the Newton step,
  // MinimizeOptions::cg_breakpoint_step = false); N = 4: 18 of 40.
  const Potential pot(Disks::bidisperse(6));
  ProtocolOptions published = ProtocolOptions::named("reference");
  published.minimize.energy_change_per_particle = 1e-16;
  const ProtocolOptions def = ProtocolOptions::named("reference");
  int ms_published = 0, ms_default = 0;
  const int trials = 40;
  for (int t = 0; t < trials; ++t) {
    ms_published += run_trial(pot, 0, published, 5, t).mechanically_stable ? 1 : 0;
    ms_default += run_trial(pot, 0, def, 5, t).mechanically_stable ? 1 : 0;
  }
  EXPECT_LE(ms_published, trials / 2);
  // Default: convergence judged on the force residual; every trial is an MS packing.
  EXPECT_EQ(ms_default, trials);
}

// ---------------------------------------------------------------------------------------
// A bifurcation met on an N = 6 shear path (found, then written out so that the case does
// not depend on the jamming protocol's trials): trial 11 of seed 7 of the fast protocol at
// γ = 0, sheared in steps of δγ = 1e-3 with FIRE re-jams (reference protocol, no
// continuation); this is its MS state at γ = 0.034, φ_J = 0.7631351488, 11 contacts on 6
// disks. The three large disks (3, 4, 5) are about to close a straight chain along the
// lattice vector (1, −1): 3–5 and 4–5 touch with forces ~1% of the others, 3–4 not yet.
// (Trial 28 of the same seed reaches the same chain at the same strain.)
const Cell kBeforeCell{3.0230872959668771, 0.034000000000000023};
Vec before_positions() {
  Vec x(12);
  x << 0.38988108686515049, 0.99054715967823503, 2.4382219643390912, 1.9984812114211745,
      1.4645983735203942, 3.0074911677221152, 1.2505764671114978, 1.8267309939084411,
      2.2255135381075215, 0.81748371370696693, 0.2773360102282878, 2.8331121406914397;
  return x;
}
// Where one FIRE re-jam of the step to γ = 0.035 stops (written out from that run): the
// straight chain 3–4–5 of large disks spanning the cell, V/N = 1.83e-16 (in the target
// window), the small disks free.
const Cell kChainCell{3.0222670842816499, 0.035000000000000024};
Vec chain_positions() {
  Vec x(12);
  x << 0.38992312901725484, 0.99094280062545315, 2.4400276345217193, 1.9983651620526031,
      1.4678650557444557, 3.0057875234797922, 1.2525331039460421, 1.8252126212932238,
      2.2246956827232895, 0.81779025986599196, 0.28037052516880318, 2.8326349827204664;
  return x;
}

/// Re-jams with FIRE (reference protocol, protocol every step): the FIRE shear of docs/methods.md §10.9.
ShearOptions fire_shear(int max_recoveries) {
  ShearOptions o = ShearOptions::for_protocol("reference");
  o.protocol.minimizer = MinimizerKind::FIRE;
  o.continuation = false;
  o.max_recoveries = max_recoveries;
  return o;
}

/// The CLI's default shear (tools/cmd_shear.cpp): reference protocol with LM, network
/// continuation, refined events, MS check and nudges.
ShearOptions default_shear() {
  ShearOptions o = ShearOptions::for_protocol("reference");
  o.protocol.minimizer = MinimizerKind::LM;
  return o;
}

/// Largest angle (rad) between the contact normals of the pairs among the large disks
/// (i, j ≥ 3) and the first of them, as lines (sign ignored); and how many there are.
std::pair<double, int> chain_straightness(const std::vector<Contact>& contacts) {
  double nx0 = 0, ny0 = 0, worst = 0;
  int count = 0;
  for (const Contact& c : contacts) {
    if (c.i < 3 || c.j < 3) continue;
    const double nx = c.vx / c.r, ny = c.vy / c.r;
    if (count++ == 0) {
      nx0 = nx;
      ny0 = ny;
      continue;
    }
    worst = std::max(worst, std::asin(std::min(1.0, std::abs(nx0 * ny - ny0 * nx))));
  }
  return {worst, count};
}

TEST(FailureModes, FireStallsOnAStraightChainSaddleTheShearStageNudgesItOff) {
  // docs/methods.md §10.9: after a strain step the protocol (it only looks at V/N) can stop where
  // the forces balance but the Hessian is not positive: here a straight chain of the
  // three large disks, each held by two exactly collinear contacts, compressed by
  // δ = 2.7e-8. Its transverse (buckling) stiffness is the prestress term t/r = −δ/σ²:
  // a saddle with eigenvalues ≈ −δ·λ_max. A force criterion cannot tell a saddle from a
  // minimum, so FIRE — and CG, and LM — stop on it.
  const Potential pot(Disks::bidisperse(6));
  const Vec xc = chain_positions();
  const std::vector<Contact> cc = pot.contacts(kChainCell, xc);
  ASSERT_EQ(cc.size(), 3u);
  const auto [bend, chain_contacts] = chain_straightness(cc);
  EXPECT_EQ(chain_contacts, 3);
  EXPECT_LT(bend, 1e-9);
  const double delta = cc[0].delta();
  EXPECT_NEAR(pot.energy(kChainCell, xc) / 6, 1.5 * delta * delta / 6, 1e-3 * delta * delta);
  EXPECT_GT(pot.energy(kChainCell, xc) / 6, 1e-16);  // in the target window
  EXPECT_LT(pot.energy(kChainCell, xc) / 6, 2e-16);
  {
    Vec g;
    Mat H;
    pot.hessian(kChainCell, xc, g, H);
    Eigen::SelfAdjointEigenSolver<Mat> es(H, Eigen::EigenvaluesOnly);
    const double lmax = es.eigenvalues().maxCoeff();
    int negative = 0;
    for (Eigen::Index k = 0; k < es.eigenvalues().size(); ++k) negative += es.eigenvalues()[k] < -1e-10 * lmax;
    EXPECT_EQ(negative, 2);  // three transverse chain modes, one of them a translation
    EXPECT_NEAR(es.eigenvalues()[0] / lmax, -delta, 0.05 * delta);
  }
  // (a) every minimizer stops on the saddle, "converged": at most the rounding-level
  //     force imbalance of the given positions is relaxed (a few steps, displacements
  //     far below δ), and the end point is still the saddle.
  PackingObjective f(pot, kChainCell);
  for (const MinimizerKind k : {MinimizerKind::FIRE, MinimizerKind::CG, MinimizerKind::LM}) {
    Vec x = xc;
    const MinimizeSummary s = minimize(k, f, x, MinimizeOptions{});
    EXPECT_EQ(s.reason, StopReason::ForceConverged) << to_string(k);
    EXPECT_LT(s.iterations, 30) << to_string(k);
    EXPECT_LT((x - xc).cwiseAbs().maxCoeff(), 1e-3 * delta) << to_string(k);
    Vec g;
    Mat H;
    pot.hessian(kChainCell, x, g, H);
    Eigen::SelfAdjointEigenSolver<Mat> es(H, Eigen::EigenvaluesOnly);
    EXPECT_LT(es.eigenvalues()[0], -0.5 * delta * es.eigenvalues().maxCoeff()) << to_string(k);
  }
  // ... and the MS test rejects it: every disk has < 3 contacts, the backbone is empty.
  const ShearOptions bare = fire_shear(0);
  const ShearState chain = initial_state(pot, kChainCell, xc, bare);
  EXPECT_FALSE(chain.ms());
  EXPECT_EQ(chain.packing.backbone_size, 0);
  EXPECT_EQ(chain.packing.failure, "not mechanically stable");

  // (b) The step that leads there: FIRE re-jams of the MS state at γ = 0.034, without the
  // nudge (max_recoveries = 0), stop on the chain; so does the published CG.
  const Vec xb = before_positions();
  const ShearState before = initial_state(pot, kBeforeCell, xb, bare);
  ASSERT_TRUE(before.ms());
  ASSERT_EQ(before.network.size(), 11u);
  for (const MinimizerKind k : {MinimizerKind::FIRE, MinimizerKind::CG}) {
    ShearOptions o = bare;
    o.protocol.minimizer = k;
    const ShearState stalled = strain_step(pot, before, 1e-3, o);
    EXPECT_FALSE(stalled.ms()) << to_string(k);
    EXPECT_EQ(stalled.packing.backbone_size, 0) << to_string(k);
    EXPECT_EQ(pot.contacts(stalled.cell, stalled.x).size(), 3u) << to_string(k);
    EXPECT_FALSE(make_record(stalled).ms) << to_string(k);  // flagged in the output at least
  }
  // Default: the MS check after every re-jam and the nudge along the softest mode. With
  // FIRE re-jams, one nudge bends the chain into an MS packing (the chain held by two
  // small disks: 5 backbone disks, 9 contacts) …
  const ShearState fixed = strain_step(pot, before, 1e-3, fire_shear(ShearOptions{}.max_recoveries));
  EXPECT_TRUE(fixed.ms());
  EXPECT_GE(fixed.recoveries, 1);
  EXPECT_EQ(fixed.packing.backbone_size, 5);
  EXPECT_EQ(fixed.network.size(), 9u);
  // … and the same from the chain itself (a re-jam in place, h = 0).
  const ShearState off = strain_step(pot, chain, 0.0, fire_shear(ShearOptions{}.max_recoveries));
  EXPECT_TRUE(off.ms());
  EXPECT_GE(off.recoveries, 1);
  // The CLI default (LM, continuation, refined events) does not stop on the chain at all:
  // the network changes inside the step (a refined event) and the step ends MS, no nudge.
  const ShearOptions def = default_shear();
  ShearPath path = start_path(initial_state(pot, kBeforeCell, xb, def), 0.035, 0, def);
  advance_path(pot, path, -1, def);
  ASSERT_EQ(path.records.size(), 2u);
  EXPECT_TRUE(path.records[1].ms);
  EXPECT_EQ(path.records[1].recoveries, 0);
  EXPECT_FALSE(path.events.empty());
  // Started on the chain itself, a re-jam in place (h = 0) either gets off it or keeps it
  // flagged: not MS in the record, every nudge tried (today the LM re-jams return to the
  // chain from all six nudges, up to 4e-4 σ_s, so it is the flag).
  {
    const ShearState in_place = strain_step(pot, chain, 0.0, def);
    const ShearRecord rec = make_record(in_place);
    EXPECT_TRUE(rec.ms || (!in_place.ms() && rec.recoveries == def.max_recoveries));
  }
  // One step on, its LM re-jams stall on the chain too; the nudge is what gets it off.
  ShearOptions def0 = def;
  def0.max_recoveries = 0;
  EXPECT_FALSE(strain_step(pot, chain, 1e-3, def0).ms());
  const ShearState def_off = strain_step(pot, chain, 1e-3, def);
  EXPECT_TRUE(def_off.ms());
  EXPECT_GE(def_off.recoveries, 1);
}

TEST(FailureModes, IncompleteSolvedNetworkFallsBackToBisectionIntoTheWindow) {
  // N = 32, fast-adaptive, seed 1, trial 16: the Newton-solved network of the jammed
  // state misses a load-bearing disk even after the re-solves, so no compression of the
  // solved jamming point lands in the window and the trial was lost (7 of 300 trials).
  // Bisecting φ down to the window from the unjammed state recovers it as a genuine MS
  // packing just above its exact jamming point. (The trial was found with the LM damping
  // of the binaries before MinimizeOptions::lm_rejection_damping, which takes it along
  // another path; that damping is kept here.)
  const Potential pot(Disks::bidisperse(32));
  ProtocolOptions with_fallback = ProtocolOptions::named("fast-adaptive");
  with_fallback.minimize.lm_rejection_damping = 0;
  ProtocolOptions opt = with_fallback;
  opt.fast_window_fallback = false;
  const Packing lost = run_trial(pot, 0.0, opt, 1, 16);
  EXPECT_FALSE(lost.mechanically_stable);
  EXPECT_EQ(lost.failure, "could not place the packing in the target window");
  const Packing p = run_trial(pot, 0.0, with_fallback, 1, 16);
  ASSERT_TRUE(p.mechanically_stable) << p.failure;
  EXPECT_GT(p.energy_per_particle, 1e-16);
  EXPECT_LT(p.energy_per_particle, 2e-16);
  EXPECT_EQ(p.stability.positive_modes, 2 * (p.backbone_size - 1));
  EXPECT_GT(p.phi_protocol - p.phi_j, 0);
  EXPECT_LT(p.phi_protocol - p.phi_j, 1e-7);
}

TEST(FailureModes, SaddleStopIsNudgedIntoAnMSPacking) {
  // N = 10, fast, seed 1, trial 9876: the protocol stops in the target window at a saddle
  // (one negative eigenvalue of ~ −7e-9 λ_max; the Gauss–Newton minimizer cannot see
  // that curvature), docs/methods.md §10.9. Without recoveries the trial is lost; the default nudges
  // it along the softest mode and re-jams it into a genuine MS packing.
  const Potential pot(Disks::bidisperse(10));
  ProtocolOptions opt = ProtocolOptions::named("fast");
  opt.trial_recoveries = 0;
  const Packing saddle = run_trial(pot, 0.0, opt, 1, 9876);
  ASSERT_FALSE(saddle.mechanically_stable);
  EXPECT_EQ(saddle.failure, "not mechanically stable");
  EXPECT_LT(saddle.stability.eigenvalues.minCoeff(), -1e-9 * saddle.stability.lambda_max);
  const Packing p = run_trial(pot, 0.0, ProtocolOptions::named("fast"), 1, 9876);
  ASSERT_TRUE(p.mechanically_stable) << p.failure;
  EXPECT_EQ(p.recoveries, 1);
  EXPECT_GT(p.energy_per_particle, 1e-16);
  EXPECT_LT(p.energy_per_particle, 2e-16);
  EXPECT_EQ(p.stability.positive_modes, 2 * (p.backbone_size - 1));
  EXPECT_GT(p.phi_protocol - p.phi_j, 0);
  EXPECT_LT(p.phi_protocol - p.phi_j, 1e-7);
  EXPECT_GT(p.evaluations, saddle.evaluations);  // the recovery's cost is counted
}

TEST(FailureModes, StalledLMReferenceRejamFallsBackToCG) {
  // A reference re-jam whose LM minimizations stall (here forced: one iteration each)
  // ends the step with no packing unless it falls back; the fallback is the same
  // protocol with CG, and the step ends MS.
  const Potential pot(Disks::bidisperse(6));
  ShearOptions o = default_shear();
  o.continuation = false;
  o.lm_max_iterations = 1;
  const ShearState before = initial_state(pot, kBeforeCell, before_positions(), default_shear());
  ASSERT_TRUE(before.ms());
  const ShearState after = strain_step(pot, before, 1e-4, o);  // smooth: before the chain closes at 0.03495
  EXPECT_TRUE(after.ms()) << after.packing.failure;
  EXPECT_EQ(after.rejam, Rejam::Fallback);
  EXPECT_TRUE(std::isfinite(after.packing.phi_j));
}

TEST(FailureModes, NearlyCollinearChainSplitsTrajectoriesIntoSymmetricImages) {
  // The trajectory-splitting case (docs/methods.md §5, §9): at γ ≈ 0.03495 the three large disks of
  // the state above close a chain whose contacts are (nearly) collinear around each of
  // them. It then carries nearly all the load, and of the small disks that hold it
  // straight (three equivalent places along the chain) two keep three contacts each and
  // one becomes a rattler. Which one is decided by where the straight chain is pushed
  // first — by an infinitesimal displacement, by the minimizer. (Harmonic contacts: the
  // stiffness c = 1/σ² does not depend on the force, so the nearly collinear contacts do
  // not make the MS test's smallest mode small here, 3e-2 λ_max; what is small is the
  // load on the contacts that keep the chain straight.)
  const Potential pot(Disks::bidisperse(6));
  const ShearOptions bare = fire_shear(0);
  // 1. At the bifurcation itself (the straight chain, a saddle): push the middle large
  //    disk sideways by ±1e-5 σ_s and re-jam with FIRE. The two signs end in packings
  //    with different rattlers.
  const Vec xc = chain_positions();
  const std::vector<Contact> cc = pot.contacts(kChainCell, xc);
  ASSERT_EQ(cc.size(), 3u);
  const double tx = -cc[0].vy / cc[0].r, ty = cc[0].vx / cc[0].r;  // ⟂ to the chain
  std::vector<ShearState> ends;
  for (const double side : {+1e-5, -1e-5}) {
    Vec x = xc;
    x[8] += side * tx;
    x[9] += side * ty;
    ends.push_back(strain_step(pot, initial_state(pot, kChainCell, x, bare), 0.0, bare));
    ASSERT_TRUE(ends.back().ms()) << side;
  }
  // 2. One strain step (γ = 0.034 → 0.035) through the bifurcation by two methods: the
  //    CLI default (LM, continuation, refined events) and FIRE re-jams with the nudge.
  const ShearOptions def = default_shear();
  const ShearState before = initial_state(pot, kBeforeCell, before_positions(), def);
  ASSERT_TRUE(before.ms());
  ASSERT_EQ(before.packing.backbone_size, 6);
  ShearPath path = start_path(before, 0.035, 0, def);
  advance_path(pot, path, -1, def);
  ends.push_back(path.current);
  ends.push_back(strain_step(pot, before, 1e-3, fire_shear(ShearOptions{}.max_recoveries)));
  ASSERT_TRUE(ends[2].ms());
  ASSERT_TRUE(ends[3].ms());
  for (const ShearState& s : ends) {
    const Packing& p = s.packing;
    EXPECT_EQ(p.backbone_size, 5);
    EXPECT_EQ(p.rattler[3] + p.rattler[4] + p.rattler[5], 0);
    const auto [bend, chain_contacts] = chain_straightness(p.contacts);
    EXPECT_EQ(chain_contacts, 3);
    EXPECT_LT(bend, 1e-3);  // nearly collinear: within 0.06°
    double chain_force = std::numeric_limits<double>::infinity(), other_force = 0;
    for (std::size_t k = 0; k < p.contacts.size(); ++k) {
      if (p.contacts[k].i >= 3 && p.contacts[k].j >= 3)
        chain_force = std::min(chain_force, p.forces[k]);
      else
        other_force = std::max(other_force, p.forces[k]);
    }
    EXPECT_GT(other_force, 0);
    EXPECT_GT(chain_force, 1000 * other_force);
  }
  // Failure: compared by labels, the two pushes have split — a different small disk is
  // the rattler, the labeled contact networks differ. (Which place the two strain-step
  // routes pick is decided by rounding: with 1 − r/σ as the overlap they picked
  // different ones, with (σ − r)/σ the same.)
  EXPECT_NE(ends[0].packing.rattler, ends[1].packing.rattler);
  EXPECT_NE(ends[0].network, ends[1].network);
  // Default: states are identified up to translation, relabeling of same-size disks and
  // rotation by π (docs/methods.md §10.11), and the three places are related by a translation along
  // the chain: every route reaches one state — same φ_J, same canonical network key, one
  // catalog state, not flagged — so the transition map does not split here.
  Catalog cat;
  for (std::size_t k = 0; k < ends.size(); ++k) {
    EXPECT_NEAR(ends[k].packing.phi_j, ends[0].packing.phi_j, 1e-12) << k;
    EXPECT_TRUE(same_state(state_geometry(ends[0].packing), state_geometry(ends[k].packing))) << k;
    EXPECT_EQ(make_record(ends[k]).network_key, make_record(ends[0]).network_key) << k;
    cat.add(ends[k].packing, static_cast<std::int64_t>(k));
  }
  cat.finalize();
  EXPECT_EQ(cat.distinct_polarized(), 1);
  EXPECT_EQ(cat.uncertain(), 0);
}

}  // namespace
}  // namespace msfam::sim

// A packing whose softest mode lies within uncertain_factor (10) of the MS threshold is MS
// only by a margin the threshold decides (docs/methods.md §10.3): the catalog flags it `uncertain`
// rather than counting it silently. With the default threshold 1e-10 no N = 6 packing at
// γ = 1/2 is near it (softest ratio ≥ ~1e-6); raising the threshold to a third of the
// softest ratio found keeps every packing MS but must flag exactly those whose softest
// mode is below 10× the new threshold.
namespace msfam::sim {

TEST(FailureModes, SoftestModeNearTheMSThresholdIsFlaggedUncertain) {
  EnumerationOptions o;
  o.n = 6;
  o.gamma = 0.5;
  o.trial_end = 300;
  o.seed = 3;
  o.threads = 2;
  o.protocol = ProtocolOptions::named("fast");
  const EnumerationResult base = enumerate(o);
  ASSERT_GT(base.catalog.states().size(), 5u);
  auto softest = [](const CatalogState& s) {
    const Eigen::VectorXd& fp = s.packing.fingerprint;
    return fp[2] / fp.maxCoeff();
  };
  double r_min = 1;
  for (const CatalogState& s : base.catalog.states()) {
    EXPECT_FALSE(s.uncertain) << "softest " << softest(s) << ", nearest class " << s.nearest_class;
    r_min = std::min(r_min, softest(s));
  }
  ASSERT_GT(r_min, 1e-8);
  o.analysis.ms_threshold = r_min / 3;
  const EnumerationResult raised = enumerate(o);
  ASSERT_EQ(raised.catalog.states().size(), base.catalog.states().size());  // all still MS
  int flagged = 0;
  for (const CatalogState& s : raised.catalog.states()) {
    const bool near = softest(s) < 10 * o.analysis.ms_threshold;
    EXPECT_EQ(s.uncertain, near) << "softest " << softest(s) << " threshold " << o.analysis.ms_threshold;
    flagged += s.uncertain ? 1 : 0;
  }
  EXPECT_GE(flagged, 1);
  EXPECT_EQ(raised.catalog.uncertain(), flagged);
}

}  // namespace msfam::sim
