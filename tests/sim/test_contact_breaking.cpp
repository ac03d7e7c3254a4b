// Contact-breaking moves (sim/contact_breaking.hpp, docs/methods.md §9): the floppy path
// of an opened contact keeps the other contacts closed, lowers φ at first and ends where
// another pair closes; the moves of the densest N = 6 state reach its known neighbours;
// as an exploration move they close a catalog under contact breaking, independent of
// the thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "sim/audit.hpp"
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

// A hyperstatic vertex has moves too (sim/contact_breaking.hpp): the N = 4, γ = 0 states
// with 9 contacts on 4 backbone disks (excess 2, docs/methods.md §10.4) have no floppy
// mode when one contact opens, but every edge of their vertex — an isostatic subnetwork
// less two contacts, one more opened — opens all the contacts it drops, keeps the others
// closed to 1e-12, and its re-jam ends in an MS packing.
TEST(ContactBreaking, HyperstaticFourDiskStatesHaveTheEdgesOfTheirVertex) {
  EnumerationOptions o;
  o.n = 4;
  o.trial_end = 300;
  o.threads = 1;
  const auto run = enumerate(o);
  const Potential pot(Disks::bidisperse(4), PairLaw{2.0});
  int hyperstatic = 0;
  for (const auto& st : run.catalog.states()) {
    const BreakableNetwork whole = breakable_network(pot, st.packing);
    const int excess = static_cast<int>(whole.backbone.contacts.size()) - (2 * whole.backbone.size - 1);
    if (excess <= 0) continue;
    ++hyperstatic;
    EXPECT_EQ(whole.moves(), 0);  // one opened contact leaves the network rigid
    const BreakMoves bm = break_moves(pot, st.packing);
    ASSERT_GT(bm.moves.size(), 0U) << "phi_J " << st.packing.phi_j;
    int ms = 0;
    for (const auto& [k, c] : bm.moves) {
      const BreakableNetwork& sub = bm.networks[static_cast<std::size_t>(k)];
      ASSERT_EQ(static_cast<int>(sub.backbone.contacts.size()), 2 * sub.backbone.size - 1);
      const BreakPath path = follow_floppy_mode(pot, sub, c);
      ASSERT_GT(path.steps, 0);
      // Measured on the whole network: the opened contact and the dropped ones are open
      // (r ≥ σ), the kept ones closed.
      Vec r;
      network_residuals(pot.disks(), path.cell, path.x, whole.backbone, whole.backbone.index(), r, nullptr);
      EXPECT_GT(r.minCoeff(), -2e-10);  // the gap watch takes an overlap below 1e-10 σ as touching
      int open = 0;
      for (Eigen::Index i = 0; i < r.size(); ++i) open += r[i] > 1e-9 ? 1 : 0;
      EXPECT_GE(open, excess);  // c and the dropped contacts open (one of them may be the pair that recloses at the end)
      EXPECT_GT(path.opened_gap, 1e-3);
      const Packing p = break_contact_and_rejam(pot, sub, c, ProtocolOptions{}, AnalysisOptions{});
      ms += p.mechanically_stable ? 1 : 0;
    }
    EXPECT_GE(ms, static_cast<int>(bm.moves.size()) - 1);
  }
  EXPECT_GT(hyperstatic, 0) << "no hyperstatic N = 4 state in 300 trials";
}

// Depth 2 (sim/contact_breaking.hpp): a move whose end vertex the re-jam leaves is followed
// by the moves of that vertex (2N' − 2: all its contacts but the one that closed), and those
// are genuine moves — their paths start (a wrong vertex network makes the corrector fail at
// s = 0: not MS) and nearly all end in MS packings; the first packing is the depth-1 move's.
TEST(ContactBreaking, DepthTwoBreaksTheUnstableEndVertices) {
  const auto run = six_disks(400, 1);
  const Packing& top = run.catalog.states().front().packing;
  const BreakableNetwork net = breakable_network(six(), top);
  ContactBreakOptions deep;
  deep.depth = 2;
  int expanded = 0, second = 0, second_ms = 0;
  for (int c = 0; c < net.moves(); ++c) {
    const std::vector<Packing> out = break_contact_deep(six(), net, c, ProtocolOptions{}, AnalysisOptions{}, deep);
    ASSERT_FALSE(out.empty());
    const Packing one = break_contact_and_rejam(six(), net, c, ProtocolOptions{}, AnalysisOptions{});
    EXPECT_EQ(out.front().mechanically_stable, one.mechanically_stable);
    if (one.mechanically_stable) {
      EXPECT_NEAR(out.front().phi_j, one.phi_j, 1e-12);
    }
    if (out.size() == 1) continue;
    ++expanded;
    EXPECT_EQ(static_cast<int>(out.size()), 1 + 2 * net.backbone.size - 2);
    for (std::size_t k = 1; k < out.size(); ++k) {
      ++second;
      second_ms += out[k].mechanically_stable ? 1 : 0;
    }
  }
  EXPECT_GT(expanded, 0) << "no end vertex of the densest state was left by its re-jam";
  EXPECT_GE(second_ms, second * 9 / 10) << second_ms << " of " << second << " depth-2 moves MS";
}

// The vertex test (sim/contact_breaking.hpp vertex_packing): an end vertex is taken as
// the move's packing only if its network is isostatic with every force positive, and then
// it is a genuine protocol stop — the published protocol, started just below its φ_J,
// jams it again at the same φ_J. Without the screen, degenerate vertices and vertices
// with negative forces pass (a compressed vertex is rigid at fixed L, so its MS test
// passes); at N = 8 that gave 87 spurious classes. N = 8 (γ = 0, 300 trials): N = 6 has
// too few degenerate vertices for the test to see one pass without the guards.
TEST(ContactBreaking, VertexTestAcceptsOnlyStableVertices) {
  const Potential pot(Disks::bidisperse(8), PairLaw{2.0});
  EnumerationOptions eight;
  eight.n = 8;
  eight.trial_end = 300;
  eight.threads = 1;
  const auto run = enumerate(eight);
  ProtocolOptions reference = ProtocolOptions::named("reference");
  reference.dphi_initial = 1e-6;
  int accepted = 0, moves = 0;
  for (const auto& st : run.catalog.states()) {
    if (st.polarization != 0) continue;
    const BreakMoves bm = break_moves(pot, st.packing);
    for (const auto& [k, c] : bm.moves) {
      ++moves;
      const BreakableNetwork& net = bm.networks[static_cast<std::size_t>(k)];
      const BreakPath path = follow_floppy_mode(pot, net, c);
      const Packing v = vertex_packing(pot, net, path, AnalysisOptions{});
      if (!v.mechanically_stable) continue;
      ++accepted;
      const StateAudit a = audit_state(pot, v);
      EXPECT_EQ(a.excess, 0) << "phi_J " << v.phi_j;
      EXPECT_GT(a.min_force, 0) << "phi_J " << v.phi_j;
      EXPECT_FALSE(a.rejected()) << a.reason();
      EXPECT_NEAR(v.phi_j, path.phi, 1e-9);
      Cell cell = v.jam_cell;
      Vec x = v.x_jam;
      rescale(pot.disks(), cell, x, v.phi_j - 1e-5);
      const Packing again = analyze(pot, jam_from(pot, cell, x, reference), AnalysisOptions{});
      ASSERT_TRUE(again.mechanically_stable) << again.failure;
      EXPECT_NEAR(again.phi_j, v.phi_j, 1e-9);
    }
  }
  EXPECT_GT(accepted, 0) << "no end vertex of " << moves << " moves is a stable vertex";
  EXPECT_LT(accepted, moves);
}

// VertexKey (the sweep's de-duplication of end points) is the same for a translated,
// relabelled (two small disks swapped) and rotated copy of a packing, and differs between
// two states of different classes.
TEST(ContactBreaking, VertexKeyIsInvariantUnderTranslationRelabellingAndRotation) {
  const Potential& pot = six();
  const auto run = six_disks(200, 1);
  const Packing& p = run.catalog.states().front().packing;
  const VertexKey key = vertex_key(pot, p.jam_cell, p.x_jam);
  Vec moved = p.x_jam;
  for (int i = 0; i < pot.n(); ++i) {
    moved[2 * i] += 0.37;
    moved[2 * i + 1] += 1.91;
  }
  wrap_positions(p.jam_cell, moved);
  EXPECT_TRUE(key.same(vertex_key(pot, p.jam_cell, moved)));
  Vec swapped = p.x_jam;  // disks 0 and 1 are both small (Disks::bidisperse)
  ASSERT_EQ(pot.disks().sigma(0), pot.disks().sigma(1));
  swapped.segment<2>(0).swap(swapped.segment<2>(2));
  EXPECT_TRUE(key.same(vertex_key(pot, p.jam_cell, swapped)));
  Vec rotated = p.x_jam;  // by π/2 at γ = 0: (x, y) → (−y, x)
  for (int i = 0; i < pot.n(); ++i) {
    rotated[2 * i] = -p.x_jam[2 * i + 1];
    rotated[2 * i + 1] = p.x_jam[2 * i];
  }
  wrap_positions(p.jam_cell, rotated);
  EXPECT_TRUE(key.same(vertex_key(pot, p.jam_cell, rotated)));
  const auto& other = run.catalog.states()[static_cast<std::size_t>(run.catalog.classes().back().states.front())].packing;
  EXPECT_FALSE(key.same(vertex_key(pot, other.jam_cell, other.x_jam)));
}

// A depth-2 sweep with vertex tests and de-duplicated end points gives the same catalog
// with one and two threads, meets repeated end points (so the de-duplication acts) and
// accepts no state the audit rejects.
TEST(ContactBreaking, DepthTwoSweepIsThreadIndependentAndAudited) {
  const Potential& pot = six();
  ExploreProtocol breaking{"break:fast", ProtocolOptions{}, 0, MoveKind::ContactBreak, {}};
  breaking.breaking.depth = 2;
  ExploreOptions opt;
  opt.until_complete = 0.5;
  opt.max_rounds = 3;
  std::vector<std::vector<double>> phis;
  for (const int threads : {1, 2}) {
    EnumerationResult run = six_disks(60, 3);
    opt.threads = threads;
    const ExploreResult x = explore(run, pot, {breaking}, AnalysisOptions{}, opt);
    ASSERT_FALSE(x.costs.empty());
    EXPECT_GT(x.costs.front().protocol_repeats[0], 0);
    EXPECT_GT(x.costs.front().protocol_paths[0], x.rounds.front().protocol_kicks[0] / 2);
    std::vector<double> phi;
    for (const auto& st : run.catalog.states()) {
      phi.push_back(st.packing.phi_j);
      EXPECT_FALSE(audit_state(pot, st.packing).rejected()) << st.packing.phi_j;
    }
    phis.push_back(phi);
  }
  EXPECT_EQ(phis[0], phis[1]);
}
