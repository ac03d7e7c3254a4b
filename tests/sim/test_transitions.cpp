// The integer-strain transition map (sim/transitions.hpp): deterministic for any thread
// count, identification of the packing reached at γ = 1 in the catalog.
#include <atomic>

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

// The hooks of slices and checkpoints (docs/methods.md §5.2): stored paths are not sheared
// again and give the same map; a state range shears only its starts.
TEST(Transitions, StoredPathsAreTakenAndGiveTheSameMap) {
  const Catalog cat = small_catalog(4, 300);
  const Potential pot(Disks::bidisperse(4));
  TransitionOptions opt;
  opt.shear = ShearOptions::for_protocol("fast");
  opt.threads = 2;
  const TransitionResult whole = transition_map(pot, cat, opt);
  ASSERT_GE(whole.paths.size(), 2u);
  std::atomic<int> sheared{0};
  opt.finished = [&](const Packing&, int state, int) -> const PathOutcome* {
    return state % 2 == 0 ? &whole.paths[static_cast<std::size_t>(state)] : nullptr;
  };
  opt.path_done = [&](const Packing&, const PathOutcome& o) {
    EXPECT_EQ(o.start % 2, 1) << "a stored path was sheared again";
    ++sheared;
  };
  const TransitionResult resumed = transition_map(pot, cat, opt);
  EXPECT_EQ(sheared.load(), static_cast<int>(whole.paths.size() / 2));
  EXPECT_EQ(resumed.dest, whole.dest);
  ASSERT_EQ(resumed.paths.size(), whole.paths.size());
  for (std::size_t k = 0; k < whole.paths.size(); ++k) {
    EXPECT_EQ(resumed.paths[k].dest, whole.paths[k].dest);
    EXPECT_EQ(resumed.paths[k].phi_end, whole.paths[k].phi_end);
    EXPECT_EQ(resumed.paths[k].end_x, whole.paths[k].end_x);
    ASSERT_EQ(resumed.paths[k].events.size(), whole.paths[k].events.size());
  }

  opt.finished = nullptr;
  opt.path_done = nullptr;
  opt.start_begin = 1;
  opt.start_end = 3;
  const TransitionResult slice = transition_map(pot, cat, opt);
  for (const auto& o : slice.paths)
    EXPECT_TRUE(o.start == 1 || o.start == 2 || o.start >= slice.catalog_states) << "start " << o.start;
  for (int s = 0; s < slice.catalog_states; ++s) {
    const bool inside = s == 1 || s == 2;
    if (!inside) {
      EXPECT_EQ(slice.dest[static_cast<std::size_t>(s)], -1) << "state " << s;
    } else if (whole.dest[static_cast<std::size_t>(s)] < whole.catalog_states) {
      EXPECT_EQ(slice.dest[static_cast<std::size_t>(s)], whole.dest[static_cast<std::size_t>(s)]) << "state " << s;
    }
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
