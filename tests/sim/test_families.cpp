// Family tracing by continuation (sim/family.hpp): a hand-made case with known ends and
// φ_J(γ), kink and jump classification, agreement with protocol re-jams.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "sim/family.hpp"
#include "sim/enumerate.hpp"
#include "sim/family_map.hpp"
#include "sim/jamming_point.hpp"
#include "sim/stability.hpp"

using namespace msfam::sim;

namespace {

// Two disks (σ = 1 and 1.4, σ_01 = 1.2) touching through three images: the image offsets
// (0,0), (−1,0), (0,−1) put x1 − x0 at the circumcentre of the lattice triangle
// (0, a1, a2). Its circumradius is L·R1(γ), R1 = √(1+γ²)·√(1+(1−γ)²)/2, so
//   L(γ) = σ_01 / R1(γ),   φ_J(γ) = (π/4)(1 + 1.4²) / L(γ)².
// The triangle is acute (all three forces positive) exactly for 0 < γ < 1; at γ = 0 and
// γ = 1 it is right-angled: one force vanishes while a fourth image (a1 + a2 at γ = 0,
// a2 − a1 at γ = 1) touches, and the network continues on the other diagonal's triangle:
// a kink at each end.
double L_exact(double g) { return 1.2 * 2.0 / (std::sqrt(1 + g * g) * std::sqrt(1 + (1 - g) * (1 - g))); }

NetworkState two_disk_state(double g) {
  NetworkState s;
  const double L = L_exact(g);
  s.cell = {L, g};
  s.x = Vec::Zero(4);
  s.x[2] = L / 2;
  s.x[3] = L * (g * g - g + 1) / 2;
  s.backbone.rattler = {0, 0};
  s.backbone.size = 2;
  for (auto [m, n] : {std::pair{0, 0}, std::pair{-1, 0}, std::pair{0, -1}}) {
    Contact c;
    c.i = 0;
    c.j = 1;
    c.m = m;
    c.n = n;
    c.vx = s.x[2] + L * (m + n * g);
    c.vy = s.x[3] + L * n;
    c.r = std::hypot(c.vx, c.vy);
    c.sigma = 1.2;
    s.backbone.contacts.push_back(c);
  }
  return s;
}

}  // namespace

TEST(Families, TwoDiskFamilyHasExactEndsAndPhi) {
  const Potential pot(Disks{{1.0, 1.4}});
  FamilyOptions opt;
  opt.gamma_min = -0.5;
  opt.gamma_max = 1.5;
  const NetworkState seed = two_disk_state(0.3);
  ASSERT_NEAR(seed.backbone.contacts[1].r, 1.2, 1e-14);
  const Family f = trace_family(pot, seed, opt);
  ASSERT_TRUE(f.valid_seed) << f.failure;
  // the ends are located by root finding on the margins (docs/methods.md §6) to 1e-12
  EXPECT_NEAR(f.gamma_begin(), 0.0, 1e-11);
  EXPECT_NEAR(f.gamma_end(), 1.0, 1e-11);
  EXPECT_LE(f.lower.bracket, 1e-12);
  EXPECT_LE(f.upper.bracket, 1e-12);
  EXPECT_EQ(f.lower.type, EndType::Kink) << to_string(f.lower.cause);
  EXPECT_EQ(f.upper.type, EndType::Kink) << to_string(f.upper.cause);
  EXPECT_EQ(f.upper.lost.size(), 1u);
  EXPECT_EQ(f.upper.gained.size(), 1u);
  // the kink is continuous in φ_J (phi_next is the new network's φ_J at the end strain)
  EXPECT_NEAR(f.upper.phi_next, f.upper.phi_end, 1e-12);
  const double area = 0.25 * M_PI * (1 + 1.4 * 1.4);
  for (const auto& q : f.points) {
    const double L = L_exact(q.gamma);
    ASSERT_NEAR(q.phi, area / (L * L), 1e-13) << "gamma " << q.gamma;
    // dφ/dγ from the tangent against the derivative of the closed form
    const double h = 1e-6, Lp = L_exact(q.gamma + h), Lm = L_exact(q.gamma - h);
    EXPECT_NEAR(q.dphi, (area / (Lp * Lp) - area / (Lm * Lm)) / (2 * h), 1e-7);
  }
  // concave up: φ ∝ (1+γ²)(1+(1−γ)²)
  EXPECT_GT(f.min_curvature(), 0);
  EXPECT_GT(f.mean_curvature(), 0);
  // the neighbour across the upper end continues past γ = 1 on a new network
  ASSERT_TRUE(f.upper.has_next);
  const Family g = trace_family(pot, f.upper.next, opt);
  EXPECT_NEAR(g.gamma_begin(), 1.0, 1e-11);
  EXPECT_NEAR(g.points.front().phi, f.points.back().phi, 1e-11);
  EXPECT_EQ(g.lower.type, EndType::Kink);
  EXPECT_FALSE(g.key == f.key && std::abs(g.gamma_begin() - f.gamma_begin()) < 1e-6);
}

TEST(Families, RangeClipsTheFamily) {
  const Potential pot(Disks{{1.0, 1.4}});
  FamilyOptions opt;  // [0, 1/2]
  const Family f = trace_family(pot, two_disk_state(0.3), opt);
  EXPECT_EQ(f.upper.type, EndType::Range);
  EXPECT_DOUBLE_EQ(f.gamma_end(), 0.5);
  EXPECT_NEAR(f.gamma_begin(), 0.0, 1e-11);
  // the network itself ends at γ = 0, the range's lower end: a kink there, not a clip (a
  // family length fully seen, not censored in ξ)
  EXPECT_EQ(f.lower.type, EndType::Kink) << to_string(f.lower.type);
}

namespace {

// Largest displacement of common backbone particles between two labelled states, in
// fractional coordinates modulo the lattice, mean translation removed (σ_s).
double displacement(const NetworkState& a, const NetworkState& b) {
  std::vector<std::array<double, 2>> d;
  for (std::size_t i = 0; i < a.backbone.rattler.size(); ++i) {
    if (a.backbone.rattler[i] || b.backbone.rattler[i]) continue;
    const auto ii = static_cast<Eigen::Index>(i);
    const double va = a.x[2 * ii + 1] / a.cell.L, vb = b.x[2 * ii + 1] / b.cell.L;
    const double ua = a.x[2 * ii] / a.cell.L - a.cell.gamma * va, ub = b.x[2 * ii] / b.cell.L - b.cell.gamma * vb;
    double du = ub - ua, dv = vb - va;
    du -= std::round(du);
    dv -= std::round(dv);
    d.push_back({du, dv});
  }
  double mu = 0, mv = 0;
  for (auto& e : d) {
    e[0] -= std::round(e[0] - d[0][0]);
    e[1] -= std::round(e[1] - d[0][1]);
    mu += e[0] / static_cast<double>(d.size());
    mv += e[1] / static_cast<double>(d.size());
  }
  double best = 0;
  for (const auto& e : d) best = std::max(best, b.cell.L * std::hypot(e[0] - mu, e[1] - mv));
  return best;
}

// N = 4 map on [0, 1/2] from a coarse grid (few trials: the neighbour flood completes it).
const FamilyMap& n4_map() {
  static const FamilyMap map = [] {
    FamilyMapOptions o;
    o.n = 4;
    o.dgamma = 0.05;
    o.trials = 150;
    o.threads = 2;
    return build_family_map(o, enumerate_grid(o));
  }();
  return map;
}

}  // namespace

TEST(Families, N4MapKinksAreContinuousJumpsAreNot) {
  const FamilyMap& map = n4_map();
  const Potential pot(Disks::bidisperse(4));
  int kinks = 0, jumps = 0, rejammed = 0;
  for (const Family& f : map.families) {
    if (!f.valid_seed) continue;
    for (int side = 0; side < 2; ++side) {
      const FamilyEnd& e = side ? f.upper : f.lower;
      const int dir = side ? 1 : -1;
      if (e.type == EndType::Jump) {
        ++jumps;
        // φ_J jumps up (docs/methods.md §5) by a finite amount, particles move a finite distance
        EXPECT_GT(e.phi_next, e.phi_end + 1e-9) << "family ends at " << e.gamma;
        EXPECT_GT(e.displacement, 1e-3);
      }
      if (e.type != EndType::Kink) continue;
      ASSERT_TRUE(e.has_next);
      if (e.next.cell.gamma < 0 || e.next.cell.gamma > 0.5) continue;  // continues outside the range
      ++kinks;
      ASSERT_GE(e.neighbour, 0);
      // continuous: φ_J of the new network `past` beyond the end
      EXPECT_NEAR(e.phi_next, e.phi_end, 1e-6);
      EXPECT_EQ(e.lost.size() + e.gained.size() >= 2, true);
      // the neighbour family begins (ends) where this one ends: both ends are roots of
      // their network's margins located to 1e-12
      const Family& g = map.families[static_cast<std::size_t>(e.neighbour)];
      EXPECT_NEAR(dir > 0 ? g.gamma_begin() : g.gamma_end(), e.gamma, 1e-10);
      // independently: the reference protocol re-jamming across the end (affine step from
      // 1e-7 before the end, or half the family's length if it is shorter, to 1e-7 past
      // it) moves no particle a finite distance
      const double back = std::min(1e-7, 0.5 * f.length());
      NetworkState before;
      ASSERT_TRUE(family_state_at(pot, f, e.gamma - dir * back, before)) << "kink at " << e.gamma;
      Cell cell = before.cell;
      Vec x = before.x;
      for (int i = 0; i < 4; ++i) x[2 * i] += dir * (back + 1e-7) * x[2 * i + 1];
      cell.gamma += dir * (back + 1e-7);
      Packing pk = analyze(pot, jam_from(pot, cell, x, ProtocolOptions::named("reference")));
      if (!pk.mechanically_stable) pk = analyze(pot, jam_from(pot, cell, x, ProtocolOptions::named("fast")));
      if (!pk.mechanically_stable) continue;  // the protocol's own non-MS stops (docs/methods.md §10.9)
      ++rejammed;
      const NetworkState after = state_from_packing(pk, FamilyOptions{});
      EXPECT_LT(displacement(before, after), 1e-4) << "kink at " << e.gamma;
    }
  }
  EXPECT_GT(kinks, 0);
  EXPECT_GT(rejammed, 0);
  EXPECT_GT(jumps, 0);
  // every grid state lies on a family; the γ = 0 count is the published N_s^p = 6
  for (const auto& g : map.grid)
    for (auto fi : g.family) EXPECT_GE(fi, 0) << "gamma " << g.gamma;
  EXPECT_EQ(states_at(pot, map.families, 0.0), 6);
  // no family is recorded twice
  EXPECT_TRUE(overlapping_records(pot, map.families).empty());
  // (and the check sees a copy: the map with its first family appended again)
  std::vector<Family> twice = map.families;
  std::size_t first = 0;
  while (!twice[first].valid_seed || twice[first].length() < 1e-3) ++first;
  twice.push_back(twice[first]);
  const auto pairs = overlapping_records(pot, twice);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].first, static_cast<std::int64_t>(first));
  EXPECT_EQ(pairs[0].second, static_cast<std::int64_t>(twice.size() - 1));
}

TEST(Families, TracedPhiAgreesWithProtocolRejamming) {
  // At sampled strains inside every family of the N = 4 map: decompress the family's
  // state by 1e-4 in φ and re-jam with the reference protocol. The packing reached has
  // the family's network and φ_J within 1e-10.
  const FamilyMap& map = n4_map();
  const Potential pot(Disks::bidisperse(4));
  int checked = 0;
  for (const Family& f : map.families) {
    if (!f.valid_seed || f.length() < 1e-3) continue;
    for (double t : {0.25, 0.5, 0.75}) {
      const double g = f.gamma_begin() + t * f.length();
      NetworkState s;
      double phi = 0;
      ASSERT_TRUE(family_state_at(pot, f, g, s, &phi));
      Cell cell = s.cell;
      Vec x = s.x;
      rescale(pot.disks(), cell, x, phi - 1e-4);
      const JamResult jr = jam_from(pot, cell, x, ProtocolOptions::named("reference"));
      ASSERT_TRUE(jr.success);
      const Packing pk = analyze(pot, jr);
      if (!pk.mechanically_stable) continue;  // (the protocol's own non-MS stops, docs/methods.md §10.9)
      const NetworkState r = state_from_packing(pk, FamilyOptions{});
      if (!(network_key_of(pk.diameter, r.backbone) == f.key)) continue;  // fell into another basin
      EXPECT_NEAR(pk.phi_j, phi, 1e-10) << "gamma " << g;
      ++checked;
    }
  }
  EXPECT_GE(checked, 20);
}

TEST(Families, RattlerEndDoesNotDependOnWhereTheRattlerRides) {
  // Families are backbone networks (rattlers are not part of the identity), so where a
  // family ends must not depend on where its rattler happens to sit in the cage. At N = 6,
  // γ = 0 two states have a rattler (φ_J = 0.6996587, two polarizations). Re-seed every
  // rattler family at interior strains with the rattler displaced inside its cage and
  // compare the ends. (Before relax_rattlers fell back on the largest-clearance placement,
  // one of them ended at γ = 0.08763 or 0.08794 by where its rattler rode, on a "cage
  // closed" that was a stalled gradient relaxation; its true end is a jump at 0.09057.)
  EnumerationOptions o;
  o.n = 6;
  o.gamma = 0.0;
  o.trial_end = 400;
  o.seed = 1;
  o.threads = 2;
  o.protocol = ProtocolOptions::named("fast");
  const auto r = enumerate(o);
  const Potential pot(Disks::bidisperse(6));
  const FamilyOptions fo;
  int checked = 0;
  for (const auto& st : r.catalog.states()) {
    const NetworkState s = state_from_packing(st.packing, fo);
    if (s.backbone.size == 6) continue;
    const Family f = trace_family(pot, s, fo);
    ASSERT_TRUE(f.valid_seed) << f.failure;
    for (double t : {0.3, 0.7})
      for (auto [dx, dy] : {std::pair{0.01, 0.007}, std::pair{-0.02, 0.012}}) {
        NetworkState q;
        ASSERT_TRUE(family_state_at(pot, f, f.gamma_begin() + t * f.length(), q));
        for (std::size_t i = 0; i < q.backbone.rattler.size(); ++i)
          if (q.backbone.rattler[i]) {
            q.x[2 * static_cast<Eigen::Index>(i)] += dx;
            q.x[2 * static_cast<Eigen::Index>(i) + 1] += dy;
          }
        const Family g = trace_family(pot, q, fo);
        ASSERT_TRUE(g.valid_seed) << g.failure;
        EXPECT_NEAR(g.gamma_begin(), f.gamma_begin(), 1e-8) << "phi_J " << st.packing.phi_j << " t " << t;
        EXPECT_NEAR(g.gamma_end(), f.gamma_end(), 1e-8) << "phi_J " << st.packing.phi_j << " t " << t;
        EXPECT_EQ(g.upper.type, f.upper.type);
        ++checked;
      }
  }
  EXPECT_GE(checked, 8);  // both rattler states found
}

TEST(Families, AdaptiveRefinementFindsFamiliesBetweenGridStrains) {
  // Without the neighbour flood a family is found only if an enumerated strain falls on
  // it, so on a coarse grid the refinement (step 5 of sim/family_map.hpp) must add
  // families. Its record: round 1 enumerates the midpoint of every grid interval; round
  // r + 1 the midpoints of the two halves of every interval whose midpoint gave a new
  // family in round r; it stops at the first round that adds none.
  FamilyMapOptions o;
  o.n = 4;
  o.dgamma = 0.125;
  o.trials = 150;
  o.threads = 2;
  o.follow_neighbours = false;
  const auto grid = enumerate_grid(o);
  const FamilyMap plain = build_family_map(o, grid);
  EXPECT_TRUE(plain.refined.empty());
  o.refine_rounds = 4;
  const FamilyMap map = build_family_map(o, grid);
  auto valid = [](const FamilyMap& m) {
    int v = 0;
    for (const auto& f : m.families) v += f.valid_seed;
    return v;
  };
  ASSERT_FALSE(map.rounds.empty());
  EXPECT_GT(valid(map), valid(plain));
  // round structure
  std::vector<std::pair<double, double>> active;
  for (std::size_t s = 0; s + 1 < map.grid.size(); ++s) active.push_back({map.grid[s].gamma, map.grid[s + 1].gamma});
  std::size_t k = 0;
  std::int64_t total_added = 0;
  for (std::size_t r = 0; r < map.rounds.size(); ++r) {
    const RefineRound& rr = map.rounds[r];
    ASSERT_EQ(rr.gamma.size(), active.size()) << "round " << r + 1;
    std::vector<std::pair<double, double>> next;
    std::int64_t from_seeds = 0;
    for (std::size_t j = 0; j < active.size(); ++j, ++k) {
      const double m = 0.5 * (active[j].first + active[j].second);
      EXPECT_DOUBLE_EQ(rr.gamma[j], m);
      ASSERT_LT(k, map.refined.size());
      EXPECT_DOUBLE_EQ(map.refined[k].gamma, m);
      EXPECT_EQ(map.refined_round[k], static_cast<int>(r + 1));
      EXPECT_LE(rr.new_families[j], rr.new_states[j]);
      from_seeds += rr.new_families[j];
      if (rr.new_families[j] > 0) {
        next.push_back({active[j].first, m});
        next.push_back({m, active[j].second});
      }
      // every state of a refinement enumeration lies on a traced family
      for (auto fi : map.refined[k].family) EXPECT_GE(fi, 0) << "gamma " << m;
    }
    EXPECT_EQ(rr.families_added, from_seeds);  // (no flood: families come from seeds only)
    total_added += rr.families_added;
    active = std::move(next);
  }
  EXPECT_EQ(k, map.refined.size());
  EXPECT_EQ(valid(map) - valid(plain), total_added);
  if (map.refine_converged) EXPECT_EQ(map.rounds.back().families_added, 0);
  else EXPECT_EQ(map.rounds.size(), 4u);
  // the map without refinement is a prefix of the refined one, and every family after it
  // was seeded at a refined strain
  for (std::size_t f = 0; f < plain.families.size(); ++f) EXPECT_TRUE(plain.families[f].key == map.families[f].key);
  for (std::size_t f = plain.families.size(); f < map.families.size(); ++f) {
    bool at_refined = false;
    for (const auto& g : map.refined) at_refined = at_refined || g.gamma == map.families[f].seed_gamma;
    EXPECT_TRUE(at_refined) << "family " << f << " seeded at " << map.families[f].seed_gamma;
  }
}

namespace {

// Independent validity of a family's network at strain γ (docs/methods.md §6): a fresh
// Gauss–Newton solve of its jamming point from the sample q (strained affinely to γ, at
// most 1e-6 away) that stays near it (a hyperstatic N = 4 network has two solution
// branches 7e-4 apart in φ_J), then every contact force positive, no other backbone pair
// image closer than σ, and the stiffness matrix stable. Nothing of the continuation
// (sim/branch.hpp) is used.
bool valid_at(const Potential& pot, const Family& f, const FamilyPoint& q, double gamma) {
  const Disks& d = pot.disks();
  Vec x = q.x;
  for (Eigen::Index i = 0; i + 1 < x.size(); i += 2) x[i] += (gamma - q.gamma) * x[i + 1];
  const JammingPoint jp = solve_jamming_point(d, Cell{q.L, gamma}, x, f.backbone, 4e-16, 100);
  if (!jp.converged || jp.max_residual > 1e-11 || (jp.x - x).cwiseAbs().maxCoeff() > 1e-4) return false;
  for (double fc : jp.forces)
    if (!(fc > 0)) return false;
  std::vector<std::array<int, 4>> net;
  for (const Contact& c : f.backbone.contacts) net.push_back({c.i, c.j, c.m, c.n});
  const auto& r = f.backbone.rattler;
  for (int i = 0; i < d.n(); ++i)
    for (int j = i + 1; j < d.n(); ++j) {
      if (r[static_cast<std::size_t>(i)] || r[static_cast<std::size_t>(j)]) continue;
      const double dx = jp.x[2 * j] - jp.x[2 * i], dy = jp.x[2 * j + 1] - jp.x[2 * i + 1];
      bool overlap = false;
      jp.cell.for_each_image(dx, dy, d.sigma(i, j), [&](double vx, double vy, double, int, int) {
        int m, n;
        jp.cell.image_offsets(dx, dy, vx, vy, m, n);
        if (std::find(net.begin(), net.end(), std::array<int, 4>{i, j, m, n}) == net.end()) overlap = true;
      });
      if (overlap) return false;
    }
  Backbone at = f.backbone;
  at.contacts = jp.contacts;
  return check_stability(stiffness_matrix(at), at.size, FamilyOptions{}.ms_threshold).mechanically_stable;
}

}  // namespace

// Every N = 4 family end where a force reaches zero, a gap closes or stability is lost
// lies within 1e-10 of the root found by plain bisection on valid_at (fresh solves from
// the family's end sample, in a bracket 1e-6 on either side of the end, to 1e-13).
// Isostatic networks only: the forces of a hyperstatic one are its elastic self-stress,
// which is not continuous in the geometry where the network bifurcates (a symmetric
// N = 4 network with 8 contacts on 4 disks at γ = 0.39798: its forces go from
// (0.021, 0.206, 0.213, 0.213, 0.206, 0.021, …) to (0.044, 0.436, …, −0.026, …) within
// 5e-14 in γ on the branch the corrector follows, while a fresh solve from the end stays
// on the symmetric branch).
TEST(Families, EndsMatchAnIndependentBisection) {
  const FamilyMap& map = n4_map();
  const Potential pot(Disks::bidisperse(4));
  int checked = 0;
  for (const Family& f : map.families) {
    if (!f.valid_seed || f.length() < 1e-5 || f.points.size() < 3) continue;
    if (static_cast<int>(f.backbone.contacts.size()) > 2 * f.backbone.size - 1) continue;
    for (int side = 0; side < 2; ++side) {
      const FamilyEnd& e = side ? f.upper : f.lower;
      if (e.cause != EndCause::Force && e.cause != EndCause::Contact && e.cause != EndCause::Unstable) continue;
      const int dir = side ? 1 : -1;
      const FamilyPoint& q = side ? f.points.back() : f.points.front();
      double in = e.gamma - dir * 1e-6, out = e.gamma + dir * 1e-6;
      ASSERT_TRUE(valid_at(pot, f, q, in)) << "family end at " << e.gamma << " (" << to_string(e.cause) << ")";
      ASSERT_FALSE(valid_at(pot, f, q, out)) << "family end at " << e.gamma << " (" << to_string(e.cause) << ")";
      while (std::abs(out - in) > 1e-13) {
        const double mid = 0.5 * (in + out);
        (valid_at(pot, f, q, mid) ? in : out) = mid;
      }
      EXPECT_NEAR(e.gamma, in, 1e-10) << to_string(e.cause) << " end of a family on [" << f.gamma_begin() << ", "
                                      << f.gamma_end() << "]";
      ++checked;
    }
  }
  EXPECT_GE(checked, 10);
}
