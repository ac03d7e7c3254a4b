// Enumeration: published counts, determinism, slices, and an independent check of every
// stored packing; exploration of a catalog (kicks and symmetry images).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "sim/enumerate.hpp"
#include "sim/explore.hpp"
#include "sim/jamming_point.hpp"

using namespace msfam::sim;

namespace {

EnumerationOptions options(int n, double gamma, std::int64_t trials, std::uint64_t seed,
                           const std::string& protocol = "fast", int threads = 2) {
  EnumerationOptions o;
  o.n = n;
  o.gamma = gamma;
  o.trial_end = trials;
  o.seed = seed;
  o.threads = threads;
  o.protocol = ProtocolOptions::from_spec(protocol);
  return o;
}

// Golden data: data/reference/ms_packings_gamma0.json (provenance inside; regenerate
// with tools/make_reference_data.py). Every class: φ_J to 1e-12, N', contacts, states.
void expect_matches_reference(const EnumerationResult& r, int n) {
  std::ifstream in(std::string(MSFAM_DATA_DIR) + "/reference/ms_packings_gamma0.json");
  ASSERT_TRUE(in.good()) << "missing golden data";
  std::string key = "N";  // built by +=: GCC 12's -Wrestrict misfires on "N" + std::string
  key += std::to_string(n);
  const auto ref = nlohmann::json::parse(in).at(key).at("classes");
  ASSERT_EQ(r.catalog.distinct(), static_cast<int>(ref.size()));
  for (std::size_t c = 0; c < ref.size(); ++c) {
    const auto& cls = r.catalog.classes()[c];
    const Packing& p = r.catalog.states()[static_cast<std::size_t>(cls.states.front())].packing;
    EXPECT_NEAR(p.phi_j, ref[c].at("phi_j").get<double>(), 1e-12) << "class " << c;
    EXPECT_EQ(p.backbone_size, ref[c].at("backbone_size").get<int>()) << "class " << c;
    EXPECT_EQ(static_cast<int>(p.contacts.size()), ref[c].at("contacts").get<int>()) << "class " << c;
    EXPECT_EQ(static_cast<int>(cls.states.size()), ref[c].at("states").get<int>()) << "class " << c;
  }
}

TEST(Enumeration, FourDisksGiveThreeClassesAndSixStates) {
  const auto r = enumerate(options(4, 0.0, 1500, 1));
  EXPECT_EQ(r.catalog.distinct(), 3);
  EXPECT_EQ(r.catalog.distinct_polarized(), 6);
  EXPECT_EQ(r.catalog.predicted_polarized(), 6);
  expect_matches_reference(r, 4);
}

TEST(Enumeration, ReferenceProtocolFindsTheSameFourDiskCatalog) {
  const auto fast = enumerate(options(4, 0.0, 1500, 1));
  const auto ref = enumerate(options(4, 0.0, 300, 2, "reference"));
  ASSERT_EQ(ref.catalog.distinct(), 3);
  ASSERT_EQ(ref.catalog.distinct_polarized(), 6);
  // Same set of jamming points to 1e-13 (state by state, both sorted by φ_J).
  for (int c = 0; c < 3; ++c) {
    const auto& a = fast.catalog.states()[static_cast<std::size_t>(fast.catalog.classes()[c].states[0])].packing;
    const auto& b = ref.catalog.states()[static_cast<std::size_t>(ref.catalog.classes()[c].states[0])].packing;
    EXPECT_NEAR(a.phi_j, b.phi_j, 1e-13);
  }
}

TEST(Enumeration, SixDisksGiveTwentyClassesAndSixtyEightStates) {
  const auto r = enumerate(options(6, 0.0, 20000, 1));
  EXPECT_EQ(r.catalog.distinct(), 20);
  EXPECT_EQ(r.catalog.distinct_polarized(), 68);
  EXPECT_EQ(r.catalog.predicted_polarized(), 68);
  expect_matches_reference(r, 6);
}

TEST(Enumeration, FastAdaptiveFindsTheSixDiskCatalogWithFewerEvaluations) {
  // The step schedule must not lose a class (the qualifying test: 20/68 within
  // 2e4 trials) and must do what it is for: fewer evaluations than fixed 1e-3 steps.
  const auto adaptive = enumerate(options(6, 0.0, 20000, 1, "fast-adaptive"));
  EXPECT_EQ(adaptive.catalog.distinct(), 20);
  EXPECT_EQ(adaptive.catalog.distinct_polarized(), 68);
  expect_matches_reference(adaptive, 6);
  const auto fixed = enumerate(options(6, 0.0, 300, 1, "fast"));
  std::int64_t ea = 0, ef = 0;
  for (std::size_t t = 0; t < 300; ++t) {
    ea += adaptive.trials[t].evaluations;
    ef += fixed.trials[t].evaluations;
  }
  EXPECT_LT(ea, ef / 2) << ea << " against " << ef << " evaluations over 300 trials";
}

TEST(Enumeration, ReferenceScheduleWithGaussNewtonFindsTheSixDiskCatalog) {
  // The published Δφ schedule with Gauss–Newton minimizations instead of CG: other
  // frequencies (bench/RESULTS.md), the same set. Seed 1 reaches its last state at trial
  // 5,114, as the fast protocols do.
  const auto r = enumerate(options(6, 0.0, 6000, 1, "reference:gn"));
  EXPECT_EQ(r.catalog.distinct(), 20);
  EXPECT_EQ(r.catalog.distinct_polarized(), 68);
  expect_matches_reference(r, 6);
}

TEST(Enumeration, WideBracketJamsKeepEveryClass) {
  // A jam after a 5e-3 step is bisected down to fast_bracket (1e-3) before its network is
  // Newton-solved. Solving it at once and keeping every solution in the bracket sends the
  // trials of one γ = 0 class (φ_J = 0.76558) elsewhere: 19 classes in 4e4 trials.
  const auto coarse = enumerate(options(6, 0.0, 6000, 1, "fast-coarse"));
  EXPECT_EQ(coarse.catalog.distinct(), 20);
  expect_matches_reference(coarse, 6);
}

TEST(Enumeration, IdenticalForOneAndTwoThreads) {
  const auto a = enumerate(options(6, 0.23, 600, 9, "fast", 1));
  const auto b = enumerate(options(6, 0.23, 600, 9, "fast", 2));
  ASSERT_EQ(a.trials.size(), b.trials.size());
  for (std::size_t t = 0; t < a.trials.size(); ++t) {
    EXPECT_EQ(a.trials[t].state, b.trials[t].state);
    EXPECT_EQ(a.trials[t].evaluations, b.trials[t].evaluations);
  }
  ASSERT_EQ(a.catalog.states().size(), b.catalog.states().size());
  for (std::size_t k = 0; k < a.catalog.states().size(); ++k) {
    EXPECT_EQ(a.catalog.states()[k].packing.phi_j, b.catalog.states()[k].packing.phi_j);
    EXPECT_EQ(a.catalog.states()[k].count, b.catalog.states()[k].count);
    EXPECT_TRUE((a.catalog.states()[k].packing.x.array() == b.catalog.states()[k].packing.x.array()).all());
  }
}

TEST(Enumeration, MergedSlicesEqualTheWholeRun) {
  const auto whole = enumerate(options(6, 0.0, 900, 4));
  std::vector<EnumerationResult> slices;
  for (auto [a, b] : {std::pair<int, int>{500, 900}, {0, 137}, {137, 500}}) {
    auto o = options(6, 0.0, 900, 4);
    o.trial_begin = a;
    o.trial_end = b;
    slices.push_back(enumerate(o));
  }
  const auto merged = merge(std::move(slices), CatalogOptions{});
  ASSERT_EQ(merged.catalog.states().size(), whole.catalog.states().size());
  for (std::size_t k = 0; k < whole.catalog.states().size(); ++k) {
    EXPECT_EQ(merged.catalog.states()[k].count, whole.catalog.states()[k].count);
    EXPECT_EQ(merged.catalog.states()[k].first_trial, whole.catalog.states()[k].first_trial);
    EXPECT_EQ(merged.catalog.states()[k].class_id, whole.catalog.states()[k].class_id);
  }
  ASSERT_EQ(merged.trials.size(), whole.trials.size());
  for (std::size_t t = 0; t < whole.trials.size(); ++t) EXPECT_EQ(merged.trials[t].state, whole.trials[t].state);
}

// Independent check of every stored packing: energy in the window, exactly
// 2(N'−1) positive backbone eigenvalues recomputed from scratch, the stored φ_J equal to
// a fresh Newton solve of its contact network, the protocol's stop within 1e-7 above it.
void check_catalog(const EnumerationResult& r, const Potential& pot) {
  for (const auto& s : r.catalog.states()) {
    const Packing& p = s.packing;
    const double e = pot.energy(p.cell, p.x) / pot.n();
    EXPECT_GT(e, 1e-16);
    EXPECT_LT(e, 2e-16);
    const Backbone b = find_backbone(pot.contacts(p.cell, p.x), pot.n());
    EXPECT_EQ(b.size, p.backbone_size);
    const StabilityReport st = check_stability(dynamical_matrix(pot, b), b.size);
    EXPECT_TRUE(st.mechanically_stable);
    EXPECT_EQ(st.positive_modes, 2 * (b.size - 1));
    const JammingPoint jp = solve_jamming_point(pot.disks(), p.cell, p.x, b);
    ASSERT_TRUE(jp.converged);
    EXPECT_NEAR(jp.phi_j, p.phi_j, 1e-13);
    EXPECT_GT(p.phi_protocol - p.phi_j, 0);
    EXPECT_LT(p.phi_protocol - p.phi_j, 1e-7);
  }
}

TEST(Enumeration, EveryStoredPackingPassesAnIndependentCheck) {
  for (double gamma : {0.0, 0.23, 0.5}) {
    const auto r = enumerate(options(6, gamma, 1500, 3));
    check_catalog(r, Potential(Disks::bidisperse(6)));
  }
  check_catalog(enumerate(options(4, 0.0, 200, 3, "reference")), Potential(Disks::bidisperse(4)));
}

TEST(Enumeration, SamePackingFromDifferentSeedsHasTheSameJammingPoint) {
  const auto a = enumerate(options(6, 0.0, 3000, 11));
  const auto b = enumerate(options(6, 0.0, 3000, 12));
  int matched = 0;
  for (const auto& sa : a.catalog.states())
    for (const auto& sb : b.catalog.states())
      if (same_state(sa.geometry, sb.geometry)) {
        EXPECT_NEAR(sa.packing.phi_j, sb.packing.phi_j, 1e-13);
        ++matched;
      }
  EXPECT_GE(matched, 50);
}

// --- Exploration (sim/explore.hpp) -----------------------------------------------------

// 300 trials at N = 6 find 18 classes / 55 states; kicks and symmetry images must bring
// the catalog to the published 20 / 68 (the golden classes, φ_J to 1e-12) without
// touching what the trials found.
TEST(Explore, CompletesAShortSixDiskRunWithoutChangingTheTrials) {
  auto run = enumerate(options(6, 0.0, 300, 1));
  ASSERT_LT(run.catalog.distinct(), 20) << "the short run must leave something to find";
  ASSERT_LT(run.catalog.distinct_polarized(), 68);
  std::vector<Vec> trial_positions;
  std::vector<std::int64_t> trial_counts;
  for (const auto& t : run.trials) trial_positions.push_back(run.catalog.states()[static_cast<std::size_t>(t.state)].packing.x);
  for (const auto& st : run.catalog.states()) trial_counts.push_back(st.count);
  const Potential pot(Disks::bidisperse(6), PairLaw{2.0});
  ExploreOptions e;
  e.threads = 2;
  e.until_complete = 1e-3;  // ≥ 1,000 kicks (one round of 50 per class)
  const ExploreResult x = explore(run, pot, ProtocolOptions::named("fast"), {}, e);
  EXPECT_TRUE(x.closed);
  EXPECT_EQ(x.states_before, 55);
  EXPECT_EQ(run.catalog.distinct_polarized(), 68);
  expect_matches_reference(run, 6);
  // Every trial still points at the packing it reached, and the counts are the trials'.
  for (std::size_t t = 0; t < run.trials.size(); ++t)
    EXPECT_EQ(run.catalog.states()[static_cast<std::size_t>(run.trials[t].state)].packing.x, trial_positions[t]) << "trial " << t;
  std::int64_t total = 0, hits = 0, kick_ms = 0;
  std::vector<std::int64_t> counts_after;
  for (std::size_t s = 0; s < run.catalog.states().size(); ++s) {
    const CatalogState& st = run.catalog.states()[s];
    total += st.count;
    hits += x.hits[s];
    if (st.count > 0) counts_after.push_back(st.count);
    const bool by_trial = x.found_by[s] == FoundBy::Trial;
    EXPECT_EQ(by_trial, st.count > 0) << "state " << s;
    EXPECT_EQ(by_trial, st.first_trial != kNoTrial) << "state " << s;
  }
  EXPECT_EQ(total, 300);
  std::sort(trial_counts.begin(), trial_counts.end());
  std::sort(counts_after.begin(), counts_after.end());
  EXPECT_EQ(counts_after, trial_counts);
  for (const auto& r : x.rounds) kick_ms += r.ms_packings;
  EXPECT_EQ(hits, kick_ms);
  EXPECT_GT(std::count(x.found_by.begin(), x.found_by.end(), FoundBy::Kick), 0);
  EXPECT_GT(std::count(x.found_by.begin(), x.found_by.end(), FoundBy::Image), 0);
}

TEST(Explore, IdenticalForOneAndTwoThreads) {
  const Potential pot(Disks::bidisperse(6), PairLaw{2.0});
  ExploreOptions e;
  e.kicks = 20;
  e.max_rounds = 2;
  e.until_complete = 1e-9;  // two full rounds
  auto run1 = enumerate(options(6, 0.0, 300, 3));
  auto run2 = run1;
  e.threads = 1;
  const ExploreResult x1 = explore(run1, pot, ProtocolOptions::named("fast"), {}, e);
  e.threads = 2;
  const ExploreResult x2 = explore(run2, pot, ProtocolOptions::named("fast"), {}, e);
  ASSERT_EQ(run1.catalog.states().size(), run2.catalog.states().size());
  EXPECT_EQ(x1.hits, x2.hits);
  EXPECT_EQ(x1.found_by, x2.found_by);
  for (std::size_t s = 0; s < run1.catalog.states().size(); ++s)
    EXPECT_EQ(run1.catalog.states()[s].packing.x, run2.catalog.states()[s].packing.x) << "state " << s;
}

// The lattice images of an MS packing are MS packings of its class, and at γ = 0 they
// make exactly the predicted number of states.
TEST(Explore, SymmetryImagesAreMechanicallyStableMembersOfTheClass) {
  const auto run = enumerate(options(6, 0.0, 2000, 1));
  const Potential pot(Disks::bidisperse(6), PairLaw{2.0});
  for (const auto& cls : run.catalog.classes()) {
    const CatalogState& st = run.catalog.states()[static_cast<std::size_t>(cls.states.front())];
    const std::vector<Packing> images = symmetry_images(pot, st.packing, {});
    EXPECT_EQ(images.size(), 6u);  // the 8 square symmetries less ±I
    Catalog own;
    own.add(st.packing, 0);
    for (const Packing& p : images) {
      ASSERT_TRUE(p.mechanically_stable) << p.failure;
      EXPECT_TRUE(run.catalog.same_class(st.packing, p));
      EXPECT_NEAR(p.phi_j, st.packing.phi_j, 1e-13);
      own.add(p, 1);
    }
    own.finalize();
    EXPECT_EQ(own.distinct(), 1);
    EXPECT_EQ(own.distinct_polarized(), cls.predicted_states);
  }
}

}  // namespace
