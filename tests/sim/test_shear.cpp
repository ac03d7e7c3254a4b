// Quasistatic shear (sim/shear.hpp): strain periodicity, event detection and its strain
// against an independent root of the contact network's constraint solve, classification,
// determinism of restarts and of the noise stream.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/jamming_point.hpp"
#include "sim/shear.hpp"
#include "sim/symmetry.hpp"
#include "sim/transitions.hpp"

using namespace msfam::sim;

namespace {

/// The first MS packing from trials of the fast protocol at γ = 0 (deterministic).
Packing first_ms(const Potential& pot, std::int64_t from_trial = 0) {
  for (std::int64_t t = from_trial; t < from_trial + 200; ++t) {
    Packing p = run_trial(pot, 0.0, ProtocolOptions::named("fast"), 7, t);
    if (p.mechanically_stable) return p;
  }
  ADD_FAILURE() << "no MS packing in 200 trials";
  return {};
}

TEST(Shear, IntegerStrainIsTheSameCellAndTheSameState) {
  // γ and γ+1 are one lattice: the same positions have the same energy and gradient, and
  // the state re-labelled at γ = 1 maps back (at_zero_strain) onto the very same state.
  const Potential pot(Disks::bidisperse(6));
  const Packing p = first_ms(pot);
  Vec g0, g1;
  const double e0 = pot.energy_gradient(p.cell, p.x, g0);
  const double e1 = pot.energy_gradient(Cell{p.cell.L, p.cell.gamma + 1.0}, p.x, g1);
  EXPECT_NEAR(e1, e0, 1e-15 * std::max(1.0, e0));
  EXPECT_LT((g1 - g0).cwiseAbs().maxCoeff(), 1e-15);
  const ShearOptions opt = ShearOptions::for_protocol("fast");
  ShearState s = initial_state(pot, Cell{p.cell.L, 1.0}, p.x, opt);
  ASSERT_TRUE(s.ms());
  const Packing back = at_zero_strain(pot, s, opt.analysis);
  ASSERT_TRUE(back.mechanically_stable);
  EXPECT_NEAR(back.phi_j, p.phi_j, 1e-13);
  EXPECT_TRUE(same_state(state_geometry(p), state_geometry(back), 1e-9));
}

TEST(Shear, ZeroStrainStepIsANoOp) {
  // An affine step of size 0 followed by the re-jam returns the same network and φ_J.
  const Potential pot(Disks::bidisperse(6));
  const Packing p = first_ms(pot);
  const ShearOptions opt = ShearOptions::for_protocol("fast");
  const ShearState s0 = initial_state(pot, p.cell, p.x, opt);
  ASSERT_TRUE(s0.ms());
  const ShearState s1 = strain_step(pot, s0, 0.0, opt);
  ASSERT_TRUE(s1.ms());
  EXPECT_EQ(s1.network, s0.network);
  EXPECT_NEAR(s1.phi(), s0.phi(), 1e-13);
  EXPECT_LT(nonaffine_displacement(s0, s1), 1e-7);
}

/// Independent end of a contact network under shear: the smallest strain offset at which
/// its Newton-solved jamming point (continued from `from`) has a non-positive force, a
/// gap closing between backbone particles, or no solution. Bisection on that predicate
/// alone, far below the shear code's resolution.
double network_end(const Potential& pot, const ShearState& from, double h_max) {
  const Backbone b = find_backbone(pot.contacts(from.cell, from.x), pot.n());
  auto alive = [&](double h) {
    Cell c = from.cell;
    c.gamma += h;
    Vec x = from.x;
    for (Eigen::Index i = 0; i + 1 < x.size(); i += 2) x[i] += h * x[i + 1];
    const JammingPoint jp = solve_jamming_point(pot.disks(), c, x, b);
    if (!jp.converged || !jp.forces_positive) return false;
    // a gap closing: a backbone pair overlapping that is not in the network
    const auto ct = pot.contacts(jp.cell, jp.x);
    for (const auto& k : ct) {
      if (b.rattler[static_cast<std::size_t>(k.i)] || b.rattler[static_cast<std::size_t>(k.j)]) continue;
      if (k.delta() < 1e-12) continue;
      bool known = false;
      for (const auto& n : jp.contacts) known = known || (n.i == k.i && n.j == k.j && n.m == k.m && n.n == k.n);
      if (!known) return false;
    }
    return true;
  };
  double lo = 0, hi = h_max;
  if (alive(hi)) return -1;
  while (hi - lo > 1e-10) {
    const double mid = 0.5 * (lo + hi);
    (alive(mid) ? lo : hi) = mid;
  }
  return hi;
}

TEST(Shear, EventStrainMatchesTheNetworkConstraintSolve) {
  // Shear an N = 4 packing; for every refined event after the first strain step, the
  // strain where the old network ends, found independently from its Newton constraint
  // solve, lies in the event's bracket (within the bisection resolution 1e-6).
  const Potential pot(Disks::bidisperse(4));
  const Packing p = first_ms(pot);
  ShearOptions opt = ShearOptions::for_protocol("fast");
  ShearPath path = start_path(initial_state(pot, p.cell, p.x, opt), 0.6, 0, opt);
  std::vector<ShearState> states{path.current};
  while (!path.done()) {
    advance_path(pot, path, 1, opt);
    states.push_back(path.current);
  }
  int checked = 0, refined = 0;
  for (const ShearEvent& e : path.events) {
    if (!e.refined) continue;  // the rare protocol fallback inside a step (see shear.cpp)
    ++refined;
    EXPECT_LE(e.gamma_hi - e.gamma_lo, opt.event_resolution * 1.0001);
    const ShearState& before = states[static_cast<std::size_t>(e.step - 1)];
    if (e.step < 2 || !before.ms()) continue;
    // only the first event of a step starts from the previous step's network
    if (e.gamma_lo > before.cell.gamma + opt.dgamma) continue;
    bool first_in_step = true;
    for (const ShearEvent& o : path.events) first_in_step = first_in_step && !(o.step == e.step && o.gamma_lo < e.gamma_lo);
    if (!first_in_step) continue;
    const double end = network_end(pot, before, opt.dgamma);
    ASSERT_GT(end, 0) << "network survived a step with an event at " << e.gamma();
    // The shear code decides on states in the protocol's window (overlaps δ ~ 1e-8), the
    // independent solve at the exact jamming point: a grazing gap closes ~1e-6 in strain
    // apart between the two. Hence one resolution of slack on either side.
    EXPECT_GE(before.cell.gamma + end, e.gamma_lo - opt.event_resolution);
    EXPECT_LE(before.cell.gamma + end, e.gamma_hi + opt.event_resolution);
    ++checked;
  }
  EXPECT_GE(checked, 2);
  EXPECT_GE(refined, static_cast<int>(path.events.size()) - 2);
}

TEST(Shear, JumpsMoveFarAndRaisePhiKinksDoNot) {
  // N = 6 over one unit of strain: jumps have finite non-affine displacements and raise
  // φ_J; kinks swap one contact for another with φ_J continuous.
  const Potential pot(Disks::bidisperse(6));
  const Packing p = first_ms(pot);
  const ShearOptions opt = ShearOptions::for_protocol("fast");
  ShearPath path = start_path(initial_state(pot, p.cell, p.x, opt), 1.0, 0, opt);
  advance_path(pot, path, -1, opt);
  int jumps = 0, kinks = 0;
  for (const ShearEvent& e : path.events) {
    if (e.type == EventType::Jump) {
      ++jumps;
      EXPECT_GT(e.displacement, opt.jump_displacement);
      EXPECT_FALSE(e.phi_violation) << "jump lowered phi_J at " << e.gamma();
    }
    if (e.type == EventType::Kink) {
      ++kinks;
      EXPECT_EQ(e.lost.size(), 1u);
      EXPECT_EQ(e.gained.size(), 1u);
      EXPECT_NEAR(e.phi_after, e.phi_before, 1e-5);
    }
  }
  EXPECT_GE(jumps + kinks, 1);
  // every step ends in an MS packing or is marked as not MS; φ_J finite when MS
  for (const auto& r : path.records)
    if (r.ms) {
      EXPECT_TRUE(std::isfinite(r.phi_j));
    }
}

TEST(Shear, AdvancingInPiecesEqualsOneGo) {
  // A path's evolution depends only on its current state (restart = the same result),
  // with and without noise: advance 300 steps at once vs 37 + 263 with the state
  // re-derived from (cell, x, wrap) in between, as a resumed file does.
  const Potential pot(Disks::bidisperse(6));
  const Packing p = first_ms(pot);
  for (const double noise : {0.0, 0.003}) {
    ShearOptions opt = ShearOptions::for_protocol("fast");
    opt.noise = noise;
    opt.seed = 11;
    ShearPath a = start_path(initial_state(pot, p.cell, p.x, opt), 0.3, 0, opt);
    ShearPath b = a;
    advance_path(pot, a, -1, opt);
    advance_path(pot, b, 37, opt);
    evaluate(pot, b.current, opt);  // as read back from a file
    advance_path(pot, b, -1, opt);
    ASSERT_EQ(a.records.size(), b.records.size());
    for (std::size_t k = 0; k < a.records.size(); ++k) {
      EXPECT_EQ(a.records[k].phi_j, b.records[k].phi_j) << "noise " << noise << " step " << k;
      EXPECT_EQ(a.records[k].network_key, b.records[k].network_key);
    }
    EXPECT_EQ(a.events.size(), b.events.size());
    EXPECT_EQ(a.current.x, b.current.x);
  }
}

TEST(Shear, NoiseStreamIsSeeded) {
  const Potential pot(Disks::bidisperse(6));
  const Packing p = first_ms(pot);
  ShearOptions opt = ShearOptions::for_protocol("fast");
  opt.noise = 0.01;
  auto run = [&](std::uint64_t seed) {
    ShearOptions o = opt;
    o.seed = seed;
    ShearPath path = start_path(initial_state(pot, p.cell, p.x, o), 0.05, 0, o);
    advance_path(pot, path, -1, o);
    return path.current.x;
  };
  EXPECT_EQ(run(3), run(3));
  EXPECT_NE(run(3), run(4));
}

TEST(Shear, NetworkKeyIsLabelInvariant) {
  // Relabel two same-size disks: the labeled network changes, the key does not.
  const std::vector<double> d{1, 1, 1.4, 1.4};
  const std::vector<std::uint8_t> r(4, 0);
  const Network a{{0, 1, 0, 0}, {0, 2, 0, 0}, {1, 3, 0, 1}, {2, 3, 1, 0}, {0, 3, 0, 0}};
  const Network b{{0, 1, 0, 0}, {1, 2, 0, 0}, {0, 3, 0, 1}, {2, 3, 1, 0}, {1, 3, 0, 0}};  // 0 <-> 1
  EXPECT_EQ(network_key(a, d, r), network_key(b, d, r));
  const Network c{{0, 1, 0, 0}, {0, 2, 0, 0}, {0, 3, 0, 0}, {1, 2, 0, 1}, {1, 3, 0, 0}};  // other degrees
  EXPECT_NE(network_key(a, d, r), network_key(c, d, r));
}

}  // namespace
