// Quasistatic shear (sim/shear.hpp): strain periodicity, event detection and its strain
// against an independent root of the contact network's constraint solve, classification,
// determinism of restarts and of the noise stream.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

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

/// The CLI's default shear (tools/cmd_shear.cpp): the reference protocol with LM re-jams.
ShearOptions reference_lm_shear() {
  ShearOptions o = ShearOptions::for_protocol("reference");
  o.protocol.minimizer = MinimizerKind::LM;
  return o;
}

/// Positions written into a test as literals (x0, y0, x1, y1, …).
Vec literal_positions(const std::vector<double>& xs) {
  return Eigen::Map<const Vec>(xs.data(), static_cast<Eigen::Index>(xs.size()));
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

/// How a contact network ends under shear, found independently of the shear code: the
/// network's Newton-solved jamming point (jamming_point.hpp) continued from `from` (affine
/// shift of from's positions, then the solve), bisected to 1e-12 in strain on "converged,
/// every force > 0, no gap closed between backbone particles", then classified at the
/// upper end: a force through zero (contact (i, j) lost) or a gap closing (pair (i, j)
/// touching). Gaps r/σ − 1 come from the contacts of the disks inflated by 5%.
struct NetworkEnd {
  double h = -1;  ///< strain offset from `from`; −1: the network survives h_max
  enum Kind { Force, Gap, Fail } kind = Fail;
  int i = -1, j = -1;
};

NetworkEnd network_end_detail(const Potential& pot, const ShearState& from, double h_max) {
  const Backbone b = find_backbone(pot.contacts(from.cell, from.x), pot.n());
  Disks wide_disks = pot.disks();
  for (double& d : wide_disks.diameter) d *= 1.05;
  const Potential wide(wide_disks, pot.law());
  struct Probe {
    bool converged = false;
    double fmin = 0, gmin = 1;
    int fi = -1, fj = -1, gi = -1, gj = -1;
  };
  auto probe = [&](double h) {
    Probe p;
    Cell c = from.cell;
    c.gamma += h;
    Vec x = from.x;
    for (Eigen::Index k = 0; k + 1 < x.size(); k += 2) x[k] += h * x[k + 1];
    const JammingPoint jp = solve_jamming_point(pot.disks(), c, x, b);
    p.converged = jp.converged;
    if (!jp.converged) return p;
    p.fmin = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < jp.forces.size(); ++k)
      if (jp.forces[k] < p.fmin) {
        p.fmin = jp.forces[k];
        p.fi = jp.contacts[k].i;
        p.fj = jp.contacts[k].j;
      }
    for (const Contact& k : wide.contacts(jp.cell, jp.x)) {
      if (b.rattler[static_cast<std::size_t>(k.i)] || b.rattler[static_cast<std::size_t>(k.j)]) continue;
      bool in_network = false;
      for (const Contact& n : jp.contacts) in_network = in_network || (n.i == k.i && n.j == k.j && n.m == k.m && n.n == k.n);
      if (in_network) continue;
      const double gap = k.r / pot.disks().sigma(k.i, k.j) - 1.0;
      if (gap < p.gmin) {
        p.gmin = gap;
        p.gi = k.i;
        p.gj = k.j;
      }
    }
    return p;
  };
  auto alive = [](const Probe& p) { return p.converged && p.fmin > 0 && p.gmin > 0; };
  NetworkEnd end;
  if (alive(probe(h_max))) return end;
  double lo = 0, hi = h_max;
  while (hi - lo > 1e-12) {
    const double mid = 0.5 * (lo + hi);
    (alive(probe(mid)) ? lo : hi) = mid;
  }
  end.h = hi;
  const Probe p = probe(hi);
  if (!p.converged) return end;
  if (p.fmin <= 0) {
    end.kind = NetworkEnd::Force;
    end.i = p.fi;
    end.j = p.fj;
  } else {
    end.kind = NetworkEnd::Gap;
    end.i = p.gi;
    end.j = p.gj;
  }
  return end;
}

bool has_pair(const Network& net, int i, int j) {
  for (const LabeledContact& c : net)
    if (c.i == std::min(i, j) && c.j == std::max(i, j)) return true;
  return false;
}

TEST(Shear, HandMadeJumpAndKinkAtTheirExactStrains) {
  // A fixed N = 6 packing (written out here, so the case does not depend on the jamming
  // protocol's trials): catalog state 1 of `msfam enumerate --n 6 --trials 20000 --seed 1`,
  // φ_J = 0.7774818161880686, isostatic (6 disks, 11 contacts), the state the N = 6 map's
  // period-1 orbit runs through. Sheared with the CLI's default re-jam (reference + LM) to
  // γ = 0.14, it meets a kink (near γ ≈ 0.0565) and then a jump (near γ ≈ 0.1294).
  // Their strains and mechanisms are known exactly from the old network's constraint
  // solve alone (network_end_detail, to 1e-12):
  //   * kink: a gap between two backbone disks closes at γ*; the event gains exactly that
  //     pair and loses one other contact, φ_J continuous at γ* (to the window precision);
  //   * jump: a contact force passes through zero at γ*; the event loses that contact,
  //     moves backbone disks a finite distance and raises φ_J.
  // The event bracket (width ≤ 1e-6) must contain γ*, with one resolution of slack (the
  // shear code decides on window states, overlaps ~1e-8, not on the exact solve).
  const Potential pot(Disks::bidisperse(6));
  const Cell cell{2.995065313484688, 0.0};
  Vec x(12);
  x << 2.8217022025998344, 0.53974561417004252, 2.093715040827226, 2.8068237658821218,
      0.068868235624252247, 2.5645924193730165, 0.91739635693014643, 1.7160642980671221,
      2.314581103580676, 1.6273246459840842, 1.0061360090131843, 0.31887955141659241;
  const ShearOptions opt = reference_lm_shear();
  ShearPath path = start_path(initial_state(pot, cell, x, opt), 0.14, 0, opt);
  ASSERT_TRUE(path.current.ms());
  ASSERT_NEAR(path.current.phi(), 0.7774818161880686, 1e-12);
  ASSERT_EQ(path.current.network.size(), 11u);
  std::vector<ShearState> states{path.current};
  while (!path.done()) {
    advance_path(pot, path, 1, opt);
    states.push_back(path.current);
  }
  bool kink_checked = false, jump_checked = false;
  for (const ShearEvent& e : path.events) {
    const bool first_in_step = std::none_of(path.events.begin(), path.events.end(), [&](const ShearEvent& o) {
      return o.step == e.step && o.gamma_lo < e.gamma_lo;
    });
    if (!e.refined || !first_in_step) continue;
    if (e.type == EventType::Kink && kink_checked) continue;
    if (e.type == EventType::Jump && jump_checked) continue;
    if (e.type == EventType::Continuous) continue;
    const ShearState& before = states[static_cast<std::size_t>(e.step - 1)];
    ASSERT_TRUE(before.ms());
    const NetworkEnd end = network_end_detail(pot, before, opt.dgamma);
    ASSERT_GT(end.h, 0) << "the network survives the step of the event at " << e.gamma();
    const double g_star = before.cell.gamma + end.h;
    EXPECT_LE(e.gamma_hi - e.gamma_lo, opt.event_resolution * 1.0001);
    EXPECT_GE(g_star, e.gamma_lo - opt.event_resolution) << to_string(e.type);
    EXPECT_LE(g_star, e.gamma_hi + opt.event_resolution) << to_string(e.type);
    if (e.type == EventType::Kink) {
      EXPECT_EQ(end.kind, NetworkEnd::Gap) << "a kink starts with a gap closing";
      ASSERT_EQ(e.gained.size(), 1u);
      ASSERT_EQ(e.lost.size(), 1u);
      EXPECT_TRUE(has_pair(e.gained, end.i, end.j)) << "gained the pair whose gap closed";
      // φ_J continuous: across the 1e-6 bracket it moves by the branch slope (|dφ_J/dγ|
      // ≲ 1) times the width only; the slope itself changes (the kink).
      EXPECT_LT(std::abs(e.phi_after - e.phi_before), 1e-6);
      EXPECT_LT(e.displacement, 1e-4);
      const std::size_t k1 = static_cast<std::size_t>(e.step + 1);  // one step later
      ASSERT_LT(k1, states.size());
      const double slope_after = (states[k1].phi() - e.phi_after) / (states[k1].cell.gamma - e.gamma_hi);
      const double slope_before = (e.phi_before - before.phi()) / (e.gamma_lo - before.cell.gamma);
      // here −0.114 before and −0.216 after; each is a one-sided difference over < 1e-3 of
      // strain on one smooth branch (curvature error ≪ 0.02)
      const bool next_step_smooth = std::none_of(path.events.begin(), path.events.end(),
                                                 [&](const ShearEvent& o) { return o.step == e.step + 1 || (o.step == e.step && o.gamma_lo > e.gamma_lo); });
      if (next_step_smooth) {
        EXPECT_GT(std::abs(slope_after - slope_before), 0.02) << "no slope change at the kink";
      }
      EXPECT_NEAR(g_star, 0.0565, 1e-3);
      kink_checked = true;
    } else {
      EXPECT_EQ(end.kind, NetworkEnd::Force) << "a jump starts with a force reaching zero";
      EXPECT_TRUE(has_pair(e.lost, end.i, end.j)) << "lost the contact whose force vanished";
      EXPECT_GT(e.displacement, 1e-2);
      EXPECT_GT(e.phi_after, e.phi_before + 1e-4);
      EXPECT_FALSE(e.phi_violation);
      EXPECT_NEAR(g_star, 0.1294, 1e-3);
      jump_checked = true;
    }
  }
  EXPECT_TRUE(kink_checked) << "no refined kink met";
  EXPECT_TRUE(jump_checked) << "no refined jump met";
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

TEST(Shear, NetworkKeyIsLabelInvariantAndCompleteOnOffsets) {
  // Relabel two same-size disks: the labeled network changes, the key does not.
  const std::vector<double> d{1, 1, 1.4, 1.4};
  const Network a{{0, 1, 0, 0}, {0, 2, 0, 0}, {1, 3, 0, 1}, {2, 3, 1, 0}, {0, 3, 0, 0}};
  const Network b{{0, 1, 0, 0}, {1, 2, 0, 0}, {0, 3, 0, 1}, {2, 3, 1, 0}, {1, 3, 0, 0}};  // 0 <-> 1
  EXPECT_EQ(network_key(a, d, 0.3), network_key(b, d, 0.3));
  const Network c{{0, 1, 0, 0}, {0, 2, 0, 0}, {0, 3, 0, 0}, {1, 2, 0, 1}, {1, 3, 0, 0}};  // other degrees
  EXPECT_NE(network_key(a, d, 0.3), network_key(c, d, 0.3));
  // Same pairs and degrees, one contact through another image: the old WL hash of the
  // bare multigraph could not tell these apart, the canonical form does.
  const Network a2{{0, 1, 0, 0}, {0, 2, 0, 0}, {1, 3, 0, 1}, {2, 3, 1, 1}, {0, 3, 0, 0}};
  EXPECT_NE(network_key(a, d, 0.3), network_key(a2, d, 0.3));
  // Rotation by π (every offset negated) is the same state under simple shear.
  Network neg;
  for (const auto& k : a) neg.push_back({k.i, k.j, -k.m, -k.n});
  std::sort(neg.begin(), neg.end());
  EXPECT_EQ(network_key(a, d, 0.3), network_key(neg, d, 0.3));
  // γ + 1 is the γ lattice with a2 → a2 + a1: the same contact vectors have offsets
  // (m − n, n) there, and the key (offsets in the basis of γ − round(γ)) is the same.
  Network shifted;
  for (const auto& k : a) shifted.push_back({k.i, k.j, k.m - k.n, k.n});
  std::sort(shifted.begin(), shifted.end());
  EXPECT_EQ(network_key(a, d, 0.3), network_key(shifted, d, 1.3));
  EXPECT_NE(network_key(a, d, 0.3), network_key(a, d, 1.3));
  // Also at exact half-integer strains, for either parity (ties to even put γ = 0.5 in
  // the basis of +1/2 and γ = 1.5 in that of −1/2; N = 20 run 4 at γ = 36.5 vs 177.5).
  EXPECT_EQ(network_key(a, d, 0.5), network_key(shifted, d, 1.5));
  Network shifted141;
  for (const auto& k : a) shifted141.push_back({k.i, k.j, k.m - 141 * k.n, k.n});
  std::sort(shifted141.begin(), shifted141.end());
  EXPECT_EQ(network_key(a, d, 36.5), network_key(shifted141, d, 177.5));
  EXPECT_EQ(network_key(a, d, -0.5), network_key(shifted, d, 0.5));
}

}  // namespace

namespace {

/// Largest overlap of particle i with any other (σ_s; 0 if none).
double overlap_of(const Disks& d, const Cell& c, const Vec& x, int i) {
  double w = 0;
  for (int j = 0; j < d.n(); ++j) {
    if (j == i) continue;
    const double s = d.sigma(i, j);
    c.for_each_image(x[2 * j] - x[2 * i], x[2 * j + 1] - x[2 * i + 1], s,
                     [&](double, double, double r2, int, int) { w = std::max(w, s - std::sqrt(r2)); });
  }
  return w;
}

}  // namespace

TEST(Shear, ReplaceRattlersPushesOffAWallButNotOutOfItsCage) {
  // Disks 0..2 small (σ = 1), 3 large (1.4) in a big cell; disk 0 is the rattler.
  const Disks d = Disks::bidisperse(4);  // 0, 1 small; 2, 3 large
  const Cell c{20.0, 0.0};
  std::vector<std::uint8_t> rattler{1, 0, 0, 0};
  const double s01 = d.sigma(0, 1), s02 = d.sigma(0, 2), s03 = d.sigma(0, 3);
  // (a) one wall (disk 1) overlapping by 1e-3 from the left: pushed right by the overlap.
  {
    Vec x(8);
    x << 10, 10, 10 - s01 + 1e-3, 10, 15, 15, 3, 3;
    Vec y = x;
    ASSERT_TRUE(replace_rattlers(d, c, y, rattler));
    EXPECT_LT(overlap_of(d, c, y, 0), 1e-12);
    EXPECT_NEAR(y[0] - x[0], 1e-3, 1e-9);
    EXPECT_NEAR(y[1], x[1], 1e-12);
    EXPECT_EQ((y.tail(6) - x.tail(6)).cwiseAbs().maxCoeff(), 0.0);  // nothing else moved
  }
  // (b) no rattler overlaps: nothing to do (false).
  {
    Vec x(8);
    x << 10, 10, 10 - s01 - 1e-3, 10, 15, 15, 3, 3;
    EXPECT_FALSE(replace_rattlers(d, c, x, rattler));
  }
  // (c) pinched between two walls closer than its diameter: the cage has closed.
  {
    Vec x(8);
    x << 10, 10, 10 - s01 + 1e-3, 10, 10 + s02 - 1e-3, 10, 3, 3;
    EXPECT_FALSE(replace_rattlers(d, c, x, rattler));
  }
  // (d) squeezed in a wedge: walls up-left and down-left at 80° from the −x axis, both
  // overlapping by 1e-3. Getting free needs a slide of ≈ 1e-3 / cos 80° ≈ 5.8e-3 to the
  // right: refused with max_move_factor 2, accepted with 10.
  {
    const double a = 100.0 * M_PI / 180.0;
    Vec x(8);
    x << 10, 10, 10 + (s01 - 1e-3) * std::cos(a), 10 + (s01 - 1e-3) * std::sin(a),
        10 + (s02 - 1e-3) * std::cos(a), 10 - (s02 - 1e-3) * std::sin(a), 3, 3;
    Vec y = x;
    EXPECT_FALSE(replace_rattlers(d, c, y, rattler));
    y = x;
    ASSERT_TRUE(replace_rattlers(d, c, y, rattler, 10.0));
    EXPECT_GT(y[0] - x[0], 4e-3);
    EXPECT_LT(overlap_of(d, c, y, 0), 1e-12);
  }
  // (e) pushed off one wall (to the right), away from a neighbour (disk 3, up-left at 120°)
  // just inside the cage margin 0.25: its gap grows by ~1e-3·cos 60° past the margin, the
  // cage changes: refused; with a margin of 0.3 it is kept.
  {
    const double a = 120.0 * M_PI / 180.0, r = s03 + 0.2498;
    Vec x(8);
    x << 10, 10, 10 - s01 + 1e-3, 10, 15, 15, 10 + r * std::cos(a), 10 + r * std::sin(a);
    Vec y = x;
    EXPECT_FALSE(replace_rattlers(d, c, y, rattler));
    y = x;
    EXPECT_TRUE(replace_rattlers(d, c, y, rattler, 2.0, 0.3));
  }
}

TEST(Shear, FarFromZeroStrainThePathIsTheSame) {
  // γ and γ + 20 are one lattice, so from the same positions the path must be the same.
  // Wrapped into the cell of strain 20 itself, positions reach 21 L and image offsets 20 L
  // across the y boundary, and their rounding kept every window placement of the
  // continuation from converging (every step fell to the protocol); shear.cpp works in
  // the cell of strain γ − trunc(γ). The paths cross γ = 1 and 21, where that shift
  // changes: the network must not change there by it.
  const Potential pot(Disks::bidisperse(6));
  const Packing p = first_ms(pot);
  const ShearOptions opt = ShearOptions::for_protocol("reference");
  ShearPath a = start_path(initial_state(pot, Cell{p.cell.L, 0.0}, p.x, opt), 1.02, 0, opt);
  ShearPath b = start_path(initial_state(pot, Cell{p.cell.L, 20.0}, p.x, opt), 21.02, 0, opt);
  advance_path(pot, a, -1, opt);
  advance_path(pot, b, -1, opt);
  ASSERT_EQ(a.records.size(), b.records.size());
  int continued = 0;
  for (std::size_t k = 0; k < a.records.size(); ++k) {
    const ShearRecord &ra = a.records[k], &rb = b.records[k];
    ASSERT_EQ(ra.rejam, rb.rejam) << "step " << k;
    ASSERT_EQ(ra.ms, rb.ms) << "step " << k;
    ASSERT_NEAR(ra.phi_j, rb.phi_j, 1e-11) << "step " << k;
    ASSERT_EQ(ra.network_key, rb.network_key) << "step " << k;
    continued += ra.rejam == Rejam::Continuation;
  }
  EXPECT_GT(continued, 900);  // of 1,020 steps (N = 6: continuation nearly everywhere)
  ASSERT_EQ(a.events.size(), b.events.size());
  for (std::size_t k = 0; k < a.events.size(); ++k) {
    EXPECT_NEAR(a.events[k].gamma_lo + 20.0, b.events[k].gamma_lo, 1e-9);
    EXPECT_EQ(a.events[k].type, b.events[k].type);
  }
}

TEST(Shear, NetworkSurvivesTheChangeOfWorkingCell) {
  // From γ = −1 (the γ = 0 lattice; working shift trunc(−1) = −1) a step of 1e-4 reaches
  // γ = −0.9999 (shift 0): contact offsets are found in another basis on the two sides,
  // and converted to the basis of the true strain the network is the same, so the step is
  // a continuation with φ_J equal to the same step from γ = 0.
  const Potential pot(Disks::bidisperse(6));
  const Packing p = first_ms(pot);
  const ShearOptions opt = ShearOptions::for_protocol("reference");
  const ShearState s0 = initial_state(pot, Cell{p.cell.L, 0.0}, p.x, opt);
  const ShearState t0 = initial_state(pot, Cell{p.cell.L, -1.0}, p.x, opt);
  ASSERT_TRUE(s0.ms());
  ASSERT_TRUE(t0.ms());
  const ShearState s1 = strain_step(pot, s0, 1e-4, opt);
  const ShearState t1 = strain_step(pot, t0, 1e-4, opt);
  ASSERT_EQ(s1.rejam, Rejam::Continuation);
  EXPECT_EQ(t1.rejam, Rejam::Continuation);
  EXPECT_EQ(t1.network, t0.network);
  EXPECT_NEAR(t1.phi(), s1.phi(), 1e-12);
  EXPECT_EQ(make_record(t1).network_key, make_record(s1).network_key);
}

TEST(Shear, RattlerReplacementKeepsContinuationsAtN20) {
  // At N = 20 a rattler carried affinely runs into its cage wall, and the window placement
  // of a continued network then fails (LM does not finish pushing it out in its 50
  // iterations): every such step went to the protocol. With the rattler re-placed inside
  // its cage more steps are continuations, and the path (its end state) is the same.
  const Potential pot(Disks::bidisperse(20));
  const Packing p = first_ms(pot);
  ShearOptions on = ShearOptions::for_protocol("reference");
  ShearOptions off = on;
  off.rattler_replacement = false;
  ShearPath a = start_path(initial_state(pot, p.cell, p.x, on), 0.05, 0, on);
  ShearPath b = start_path(initial_state(pot, p.cell, p.x, off), 0.05, 0, off);
  advance_path(pot, a, -1, on);
  advance_path(pot, b, -1, off);
  auto continued = [](const ShearPath& path) {
    return std::count_if(path.records.begin(), path.records.end(),
                         [](const ShearRecord& r) { return r.rejam == Rejam::Continuation; });
  };
  EXPECT_GT(continued(a), continued(b));
  EXPECT_EQ(a.records.back().network_key, b.records.back().network_key);
  EXPECT_NEAR(a.records.back().phi_j, b.records.back().phi_j, 1e-12);
}

TEST(Shear, PhiCheckComparesWithTheOldBranchAtTheSameStrain) {
  // The φ check of a jump compares φ_after at γ_hi with the old branch at γ_hi, not with
  // φ_before at γ_lo. Numbers of two N = 20 run-4 events (bench/notes/2026-12-lab-notebook.md "## shear"):
  // at γ = 90.7729863 the old branch falls with slope −0.1058 over a 9.77e-7 bracket and the
  // new network lies 4.5e-8 below φ_before but 5.9e-8 above the old branch: no violation
  // (the old rule, φ_after < φ_before − tol, flagged it); at γ = 109.9068 the branch rises
  // and the new state is 3.9e-6 below it: a violation under either rule.
  const double tol = 1e-12;
  const double lo = 90.772986328125, hi = 90.7729873046875;
  const double pb = 0.8037447734780173, pa = 0.803744728708868, slope = -0.1058;
  ASSERT_TRUE(jump_lowers_phi(pa, pb, tol));  // what the old rule said
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double ref = old_branch_phi(lo, hi, pb, nan, slope);
  EXPECT_NEAR(ref, pb + slope * (hi - lo), 1e-16);
  EXPECT_FALSE(jump_lowers_phi(pa, ref, tol));
  // the constraint solve's value at γ_hi is preferred to the extrapolation
  EXPECT_EQ(old_branch_phi(lo, hi, pb, 0.80374467016759721, slope), 0.80374467016759721);
  EXPECT_FALSE(jump_lowers_phi(pa, old_branch_phi(lo, hi, pb, 0.80374467016759721, nan), tol));
  // neither available: φ_before (the old rule)
  EXPECT_EQ(old_branch_phi(lo, hi, pb, nan, nan), pb);
  // a genuine drop on a rising branch
  const double lo2 = 109.90681640624999, hi2 = 109.90681738281249;
  const double pb2 = 0.8297941701572055, pa2 = 0.8297903069833684;
  EXPECT_TRUE(jump_lowers_phi(pa2, old_branch_phi(lo2, hi2, pb2, nan, 0.0338), tol));
  // an upward jump smaller than the branch's rise over the bracket is still a drop
  EXPECT_TRUE(jump_lowers_phi(pb2 + 1e-8, old_branch_phi(lo2, hi2, pb2, nan, 0.05), tol));
}

TEST(Shear, SmallJumpOnAFallingBranchIsNotFlagged) {
  // The N = 20 run-4 state at γ = 90.772 (literal positions, 20 disks, cell side L; stored
  // in the working cell of shift 90): one strain step of 1e-3 has a refined jump at
  // γ ≈ 90.7729863 (contact 3–10 lost, 3–18 gained, displacement 2.5e-3) whose φ_after is
  // *below* φ_before while the old network's φ_J at γ_hi (the test's own constraint solve)
  // is lower still: a small upward jump on a falling branch, which the old check flagged.
  const Potential pot(Disks::bidisperse(20));
  const double L = 5.377783299363383, gamma = 90.772000000000006;
  const std::vector<double> xs = {
      5.8380409396691144, 1.8759899311213017,
      6.4145323056729824, 3.5247104086729046,
      3.5014291433923845, 0.3329870551675389,
      4.2344999432690846, 2.522088335535527,
      4.2823216167795319, 3.5209442227749883,
      7.3507012293263427, 3.1731599500350041,
      4.4632701000630988, 0.059377892376361832,
      6.6499979954613098, 2.4597070993076855,
      1.1166027060109243, 0.14601820067835702,
      8.4619827885349377, 4.2706985628743031,
      3.1687876595401061, 3.0736835932171069,
      2.316598356058992, 0.14278714679706347,
      4.1977334754359514, 4.7179591725278183,
      1.5029964011164949, 1.2821079306212348,
      5.5505269718738415, 4.3574737340563008,
      4.1790272922043146, 1.3233711971137074,
      7.2661130438808259, 4.3701749200973712,
      2.8346682539466825, 1.7141380158971231,
      5.3493999006893365, 2.9719962530844186,
      5.4516472415056318, 0.73990021104330539};
  const ShearOptions opt = reference_lm_shear();
  const ShearState s0 = initial_state(pot, Cell{L, gamma}, literal_positions(xs), opt);
  ASSERT_TRUE(s0.ms());
  ShearPath path = start_path(s0, gamma + opt.dgamma, 0, opt);
  advance_path(pot, path, -1, opt);
  const ShearEvent* jump = nullptr;
  for (const ShearEvent& e : path.events)
    if (e.type == EventType::Jump && e.refined && std::abs(e.gamma() - 90.7729868) < 2e-6) jump = &e;
  ASSERT_NE(jump, nullptr) << "the jump at 90.7729868 was not found";
  EXPECT_LT(jump->phi_after, jump->phi_before - 1e-8);  // the old rule would flag it
  // Independent reference: the old network (s0's backbone, which holds up to the event:
  // it is the first change of the step) solved at γ_hi from s0, in the cell of strain
  // γ − 90 (the same lattice). Its forces are still positive there: the network ends
  // because the gap 3–18 closes, and the state then moves by 2.5e-3.
  const Cell wc{L, gamma - 90.0};
  const Backbone b = find_backbone(pot.contacts(wc, s0.x), pot.n());
  Vec xh = s0.x;
  const double h = jump->gamma_hi - gamma;
  for (int i = 0; i < 20; ++i) xh[2 * i] += h * xh[2 * i + 1];
  const JammingPoint jp = solve_jamming_point(pot.disks(), Cell{L, jump->gamma_hi - 90.0}, xh, b);
  ASSERT_TRUE(jp.converged);
  EXPECT_NEAR(jump->phi_old_branch, jp.phi_j, 1e-12);
  EXPECT_GT(jump->phi_after, jp.phi_j + 1e-8);  // an upward jump against the old branch
  EXPECT_FALSE(jump->phi_violation);
}

TEST(Shear, WrapPositionsAtLargeStrainUsesTheReducedCell) {
  // γ and γ − trunc(γ) are one lattice. wrap_positions must put positions into the cell of
  // the reduced strain (|x| < 2L): wrapped into the cell of γ = 1000.25 itself, x reached
  // ~1000 L, and its rounding (ulp(|x|)) spoils the overlaps (~1e-8) of a packing in the
  // window: at γ = −37 the energy changed by 6e-8 of itself (seen red: all four checks).
  const Potential pot(Disks::bidisperse(6));
  const Packing p = first_ms(pot);
  Vec a = p.x, b = p.x;
  wrap_positions(Cell{p.cell.L, 0.25}, a);
  wrap_positions(Cell{p.cell.L, 1000.25}, b);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-12);
  for (Eigen::Index i = 0; i < b.size(); ++i) EXPECT_LT(std::abs(b[i]), 2 * p.cell.L);
  // At an integer strain the cell is the square one: the same positions as at γ = 0.
  Vec c = p.x, z = p.x;
  wrap_positions(Cell{p.cell.L, 0.0}, z);
  wrap_positions(Cell{p.cell.L, -37.0}, c);
  EXPECT_LT((c - z).cwiseAbs().maxCoeff(), 1e-12);
  const Cell square{p.cell.L, 0.0};
  const double e0 = pot.energy(square, z);
  ASSERT_GT(e0, 0);
  EXPECT_NEAR(pot.energy(square, c), e0, 1e-9 * e0);
}

TEST(Shear, JunctionCandidateFarFromTheJunctionIsRejected) {
  // The N = 20 run-4 state at γ = 11.932 (literal positions; rattler 13). In the next step
  // gap 4–5 closes at γ ≈ 11.9324106 (all forces of the old network still positive); the
  // protocol across the bracket returns the old network + 4–5 (hyperstatic), and drop_one
  // accepted the candidate without 7–8 although its state was 0.033 σ_s away from the
  // junction (a distant root, not the branch): recorded as a "jump" lowering φ_J by 3.7e-10.
  // With the candidate rejected the change is continuous (4–5 gained) and nothing is flagged.
  const Potential pot(Disks::bidisperse(20));
  const double L = 5.287139295918978, gamma = 11.932;
  const std::vector<double> xs = {
      2.5510904768677585, 1.3783327516530497,
      4.0115951267044752, 2.7132585016732729,
      7.728562002177072, 3.8966494559062195,
      4.9334821799555444, 3.1007171999883152,
      6.9120063902696911, 1.7553078565055793,
      1.7637335883386858, 0.76183528810360723,
      3.379632470267687, 1.9382596706520658,
      4.2586162679044861, 3.8386575675091166,
      3.3367292115197191, 3.4511988563893436,
      5.2351243338639106, 4.0541384085148637,
      5.9125342647786105, 5.0446512874698914,
      8.6621444905401663, 4.6505882562581267,
      5.9017835350361789, 1.1076584340186633,
      7.7018691393094887, 2.6831382043771863,
      6.5333272201723744, 3.7898142423901282,
      7.3123535591399564, 5.0221584614712373,
      4.6249522461595634, 1.6818550858486996,
      4.9176604760061053, 0.11191661070667373,
      3.576169622760383, 0.75446359839790111,
      5.975580458232435, 2.5057120475675703};
  const ShearOptions opt = reference_lm_shear();
  const ShearState s0 = initial_state(pot, Cell{L, gamma}, literal_positions(xs), opt);
  ASSERT_TRUE(s0.ms());
  ShearPath path = start_path(s0, gamma + opt.dgamma, 0, opt);
  advance_path(pot, path, -1, opt);
  ASSERT_FALSE(path.events.empty());
  const ShearEvent& e = path.events.front();
  EXPECT_NEAR(e.gamma(), 11.9324106, 2e-6);
  EXPECT_TRUE(e.refined);
  EXPECT_NE(e.type, EventType::Jump);
  EXPECT_LT(e.displacement, opt.jump_displacement);
  ASSERT_EQ(e.gained.size(), 1U);
  EXPECT_EQ(e.gained[0].i, 4);
  EXPECT_EQ(e.gained[0].j, 5);
  for (const ShearEvent& o : path.events) EXPECT_FALSE(o.phi_violation) << "at " << o.gamma();
}
