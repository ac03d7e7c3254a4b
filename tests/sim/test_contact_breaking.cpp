// Contact-breaking moves (sim/contact_breaking.hpp, docs/methods.md §9): the floppy path
// of an opened contact keeps the other contacts closed, lowers φ at first and ends where
// another pair closes; the moves of the densest N = 6 state reach its known neighbours;
// as an exploration move they close a catalog under contact breaking, independent of
// the thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "sim/contact_breaking.hpp"
#include "sim/explore.hpp"
#include "six_disks.hpp"

using namespace msfam::sim;

namespace {

using msfam::sim::testing::six_disks;

const Potential& six() {
  static const Potential pot(Disks::bidisperse(6), PairLaw{2.0});
  return pot;
}

/// The published densest N = 6, γ = 0 state (class 0 of every complete catalog).
constexpr double kDensest = 0.7774818162;

}  // namespace

TEST(ContactBreaking, FloppyPathKeepsTheOtherContactsAndEndsAtANewContact) {
  const auto run = six_disks(400, 1);
  const Packing& top = run.catalog.states().front().packing;
  ASSERT_NEAR(top.phi_j, kDensest, 1e-9);
  const BreakableNetwork net = breakable_network(six(), top);
  ASSERT_TRUE(net.isostatic);
  ASSERT_EQ(net.moves(), 2 * net.backbone.size - 1);  // 2N' − 1 moves
  int closed = 0;
  for (int c = 0; c < net.moves(); ++c) {
    const BreakPath path = follow_floppy_mode(six(), net, c);
    SCOPED_TRACE("contact " + std::to_string(c) + " end " + to_string(path.end));
    ASSERT_GT(path.steps, 0);
    // Measured from the end point's positions: the opened contact is open by s, the
    // 2N' − 2 others stayed closed.
    Vec r;
    network_residuals(six().disks(), path.cell, path.x, net.backbone, net.backbone.index(), r, nullptr);
    EXPECT_GT(r[c], 1e-3);
    EXPECT_NEAR(r[c], path.opened_gap, 1e-12);
    r[c] = 0;
    EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(path.max_residual, 1e-12);
    EXPECT_LT(path.phi, top.phi_j - 1e-4);     // φ lowered (dL/ds = f_c > 0)
    EXPECT_GT(path.smallest_gap, -1e-9);       // no pair went through another
    if (path.end != BreakEnd::GapClosed) continue;
    ++closed;
    // The closing pair image touches at the end point and is not one of the network's.
    EXPECT_NEAR(path.closed.r, path.closed.sigma, 1e-8);
    for (const Contact& k : net.point.contacts)
      EXPECT_FALSE(k.i == path.closed.i && k.j == path.closed.j && k.m == path.closed.m && k.n == path.closed.n);
  }
  EXPECT_GE(closed, net.moves() - 2);
}

// The densest state's moves, re-jammed with the fast protocol, reach the classes with
// φ_J = 0.7723288514 and 0.7695429161 (classes 2 and 3 of the published 20; both in the
// trials' catalog) besides itself.
TEST(ContactBreaking, DensestSixDiskStateReachesItsKnownNeighbours) {
  const auto run = six_disks(400, 1);
  const Catalog& cat = run.catalog;
  const BreakableNetwork net = breakable_network(six(), cat.states().front().packing);
  std::set<int> reached;
  int ms = 0;
  for (int c = 0; c < net.moves(); ++c) {
    const Packing p = break_contact_and_rejam(six(), net, c, ProtocolOptions{}, AnalysisOptions{});
    if (!p.mechanically_stable) continue;
    ++ms;
    for (const auto& st : cat.states())
      if (cat.same_class(st.packing, p)) reached.insert(st.class_id);
  }
  EXPECT_GE(ms, net.moves() - 1);
  std::set<long> phis;
  for (int cls : reached)
    phis.insert(std::lround(cat.states()[static_cast<std::size_t>(cat.classes()[static_cast<std::size_t>(cls)].states.front())].packing.phi_j * 1e9));
  EXPECT_TRUE(phis.count(772328851)) << "phi_J 0.7723288514 not reached";
  EXPECT_TRUE(phis.count(769542916)) << "phi_J 0.7695429161 not reached";
  EXPECT_GE(reached.size(), 3U);  // itself and at least the two neighbours
}

TEST(ContactBreaking, ExplorationClosesUnderContactBreakingForAnyThreadCount) {
  const Potential& pot = six();
  ExploreProtocol breaking{"break:fast", ProtocolOptions{}, 0, MoveKind::ContactBreak, {}};
  ExploreOptions opt;
  opt.until_complete = 0.5;  // the kick-free stop rule: closure under contact breaking alone
  opt.max_rounds = 20;
  std::vector<std::vector<double>> phis;
  for (const int threads : {1, 2}) {
    EnumerationResult run = six_disks(60, 3);
    const int before = run.catalog.distinct();
    opt.threads = threads;
    const ExploreResult x = explore(run, pot, {breaking}, AnalysisOptions{}, opt);
    EXPECT_TRUE(x.closed);
    EXPECT_GT(run.catalog.distinct(), before);
    EXPECT_GT(x.states_found(FoundBy::ContactBreak), 0);
    for (std::size_t s = 0; s < run.catalog.states().size(); ++s)
      if (run.catalog.states()[s].polarization == 0) {
        EXPECT_EQ(x.broken[s] & 1, 1);
      }
    std::vector<double> phi;
    for (const auto& st : run.catalog.states()) phi.push_back(st.packing.phi_j);
    phis.push_back(phi);
  }
  EXPECT_EQ(phis[0], phis[1]);
}
