// The integer-strain transition map (sim/transitions.hpp): deterministic for any thread
// count, identification of the packing reached at γ = 1 in the catalog.
#include <gtest/gtest.h>

#include "sim/enumerate.hpp"
#include "sim/transitions.hpp"

using namespace msfam::sim;

namespace {

Catalog small_catalog(int n, std::int64_t trials) {
  EnumerationOptions e;
  e.n = n;
  e.trial_end = trials;
  e.threads = 2;
  e.protocol = ProtocolOptions::named("fast");
  EnumerationResult r = enumerate(e);
  return r.catalog;
}

TEST(Transitions, SameMapForOneAndTwoThreads) {
  const Catalog cat = small_catalog(4, 300);
  ASSERT_GE(cat.distinct_polarized(), 2);
  const Potential pot(Disks::bidisperse(4));
  TransitionOptions opt;
  opt.shear = ShearOptions::for_protocol("fast");
  opt.threads = 1;
  const TransitionResult a = transition_map(pot, cat, opt);
  opt.threads = 2;
  const TransitionResult b = transition_map(pot, cat, opt);
  EXPECT_EQ(a.dest, b.dest);
  ASSERT_EQ(a.paths.size(), b.paths.size());
  for (std::size_t k = 0; k < a.paths.size(); ++k) {
    EXPECT_EQ(a.paths[k].phi_end, b.paths[k].phi_end);
    ASSERT_EQ(a.paths[k].events.size(), b.paths[k].events.size());
    for (std::size_t e = 0; e < a.paths[k].events.size(); ++e)
      EXPECT_EQ(a.paths[k].events[e].gamma_lo, b.paths[k].events[e].gamma_lo);
  }
  // every start was identified (N = 4 has no non-MS end state at γ = 1)
  for (std::size_t s = 0; s < a.paths.size(); ++s) EXPECT_GE(a.paths[s].dest, 0) << "start " << s;
  // the destination's φ_J is the φ_J reached
  for (const auto& o : a.paths)
    if (o.dest >= 0) {
      EXPECT_NEAR(a.states[static_cast<std::size_t>(o.dest)].packing.phi_j, o.phi_end, 1e-9);
    }
}

TEST(Transitions, NoisyRunsCountTransitions) {
  const Catalog cat = small_catalog(4, 300);
  const Potential pot(Disks::bidisperse(4));
  TransitionOptions opt;
  opt.shear = ShearOptions::for_protocol("fast");
  opt.shear.noise = 0.005;
  opt.shear.dgamma = 4e-3;
  opt.repeats = 3;
  opt.threads = 2;
  opt.follow_new = false;
  const TransitionResult r = transition_map(pot, cat, opt);
  std::int64_t total = 0;
  for (const auto& c : r.transitions) total += c.count;
  std::int64_t identified = 0;
  for (const auto& o : r.paths) identified += o.dest >= 0;
  EXPECT_EQ(total, identified);
  EXPECT_EQ(static_cast<int>(r.paths.size()), 3 * cat.distinct_polarized());
  for (int d : r.dest) EXPECT_EQ(d, -1);  // noisy: no deterministic map
}

}  // namespace
