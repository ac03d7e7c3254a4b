// Event-driven continuation of contact networks (sim/branch.hpp) and event-driven shear
// (shear_by_events): event strains against independent roots found by bisection on the
// constraint solve alone, the pivot at a kink, and the whole path against the fixed-step
// shear it replaces.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <array>
#include <functional>
#include <memory>

#include "sim/branch.hpp"
#include "sim/cage.hpp"
#include "sim/jamming_point.hpp"
#include "sim/minimize.hpp"
#include "sim/packing_objective.hpp"
#include "sim/shear.hpp"
#include "sim/symmetry.hpp"
#include "sim/transitions.hpp"

using namespace msfam::sim;

namespace {

std::vector<Packing> ms_packings(const Potential& pot, int count) {
  std::vector<Packing> out;
  for (std::int64_t t = 0; t < 400 && static_cast<int>(out.size()) < count; ++t) {
    Packing p = run_trial(pot, 0.0, ProtocolOptions::named("fast"), 11, t);
    if (p.mechanically_stable) out.push_back(std::move(p));
  }
  return out;
}

Backbone backbone_of(const Potential& pot, const Packing& p) {
  return find_backbone(pot.contacts(p.cell, p.x), pot.n());
}

/// The network's jamming point at strain gamma by the Gauss–Newton solve alone, from the
/// known solution `near` strained affinely (no tangent, no event logic).
JammingPoint solve_at(const Potential& pot, const Backbone& b, const BranchPoint& near, double gamma) {
  Cell c = near.cell;
  c.gamma = gamma;
  Vec x = near.x;
  for (Eigen::Index i = 0; i + 1 < x.size(); i += 2) x[i] += (gamma - near.gamma) * x[i + 1];
  return solve_jamming_point(pot.disks(), c, x, b);
}

/// Gap (r − σ)/σ of pair image c at a jamming point.
double gap_of(const Potential& pot, const JammingPoint& jp, const Contact& c) {
  const double vx = jp.x[2 * c.j] - jp.x[2 * c.i] + jp.cell.L * (c.m + c.n * jp.cell.gamma);
  const double vy = jp.x[2 * c.j + 1] - jp.x[2 * c.i + 1] + jp.cell.L * c.n;
  const double s = pot.disks().sigma(c.i, c.j);
  return (std::hypot(vx, vy) - s) / s;
}

/// Root of q in [lo, hi] (q(lo) > 0 ≥ q(hi)) by plain bisection to 1e-14.
double bisect(const std::function<double(double)>& q, double lo, double hi) {
  while (hi - lo > 1e-14) {
    const double mid = 0.5 * (lo + hi);
    (q(mid) > 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// MS packings of fast-protocol trials (seed `seed`, trials 0, 1, … up to max_trials)
/// whose backbone leaves some disk out, with that backbone: at most `count`.
std::vector<std::pair<Packing, Backbone>> packings_with_rattlers(const Potential& pot, std::uint64_t seed, int count,
                                                                 int max_trials) {
  std::vector<std::pair<Packing, Backbone>> out;
  for (std::int64_t t = 0; t < max_trials && static_cast<int>(out.size()) < count; ++t) {
    Packing p = run_trial(pot, 0.0, ProtocolOptions::named("fast"), seed, t);
    if (!p.mechanically_stable) continue;
    Backbone b = find_backbone(pot.contacts(p.cell, p.x), pot.n());
    if (b.size < pot.n()) out.emplace_back(std::move(p), std::move(b));
  }
  return out;
}

}  // namespace

/// Of `count` MS packings, those whose backbone is hyperstatic with constraints that stay
/// consistent along γ (a symmetry implies the extra contacts, docs/methods.md §5.1): the
/// whole network solves 1e-3 past its start. q: the start; ahead: the point 1e-3 on.
struct SymmetricNetwork {
  Packing packing;
  Backbone backbone;
  BranchPoint q, ahead;
};
std::vector<SymmetricNetwork> symmetric_hyperstatic_networks(const Potential& pot, int count) {
  std::vector<SymmetricNetwork> out;
  for (const Packing& p : ms_packings(pot, count)) {
    SymmetricNetwork s{p, backbone_of(pot, p), {}, {}};
    if (static_cast<int>(s.backbone.contacts.size()) <= 2 * s.backbone.size - 1) continue;
    Branch br(pot, s.backbone, 0, BranchOptions{});
    if (!br.start(p.cell, p.x, s.q)) ADD_FAILURE() << "an MS packing's own network does not start";
    if (!br.point_at(s.q, s.q.gamma + 1e-3, s.ahead)) continue;  // a junction, not a symmetric network
    out.push_back(std::move(s));
  }
  return out;
}

TEST(Branch, EventStrainsMatchIndependentRoots) {
  // First events of the networks of 12 N = 6 packings: a force reaching zero or a gap
  // closing. Each located strain must be the root of that quantity, found independently by
  // bisection with fresh Gauss–Newton solves, to 1e-10.
  const Potential pot(Disks::bidisperse(6));
  int forces = 0, gaps = 0;
  for (const Packing& p : ms_packings(pot, 12)) {
    Backbone b = backbone_of(pot, p);
    if (static_cast<int>(b.contacts.size()) != 2 * b.size - 1) continue;  // isostatic only
    Branch br(pot, b, 0, BranchOptions{});
    BranchPoint start;
    ASSERT_TRUE(br.start(p.cell, p.x, start));
    ASSERT_GT(start.margin(), 0);
    const Branch::Result r = br.follow(start, 1.0);
    if (r.end != BranchEnd::ForceZero && r.end != BranchEnd::GapZero) continue;
    const double located = r.last.gamma;
    EXPECT_LE(r.beyond.gamma - r.last.gamma, 1e-12);
    std::function<double(double)> q;
    if (r.end == BranchEnd::ForceZero) {
      const int k = r.beyond.weakest;
      q = [&, k](double g) { return solve_at(pot, b, r.last, g).forces[static_cast<std::size_t>(k)]; };
      ++forces;
    } else {
      const Contact c = r.beyond.closest;
      q = [&, c](double g) { return gap_of(pot, solve_at(pot, b, r.last, g), c); };
      ++gaps;
    }
    ASSERT_GT(q(located - 1e-7), 0);
    ASSERT_LT(q(located + 1e-7), 0);
    const double root = bisect(q, located - 1e-7, located + 1e-7);
    EXPECT_NEAR(located, root, 1e-10) << to_string(r.end);
  }
  EXPECT_GE(forces, 1);
  EXPECT_GE(gaps, 1);
}

TEST(Branch, GapEventPivotsToTheOneNetworkWithPositiveForces) {
  // A kink: where a gap closes, the enlarged network has exactly one contact whose removal
  // leaves all forces positive (the ratio test); continued past the event that network has
  // every margin positive, the new contact carries load and the removed one opens.
  const Potential pot(Disks::bidisperse(6));
  int kinks = 0;
  for (const Packing& p : ms_packings(pot, 12)) {
    Backbone b = backbone_of(pot, p);
    if (static_cast<int>(b.contacts.size()) != 2 * b.size - 1) continue;
    Branch br(pot, b, 0, BranchOptions{});
    BranchPoint start;
    ASSERT_TRUE(br.start(p.cell, p.x, start));
    const Branch::Result r = br.follow(start, 1.0);
    if (r.end != BranchEnd::GapZero) continue;
    Backbone enlarged = b;
    enlarged.contacts.push_back(r.beyond.closest);
    // Several reductions carry the load with positive forces at the event itself (dropping
    // the new contact gives back the old network, whose new contact has zero force there),
    // but exactly one network continues past it with every margin positive, and it is not
    // the old one. (Dropping any contact of a three-contact disk gives one network: the
    // disk becomes a rattler.)
    const std::vector<int> keep = positive_reductions(pot.disks(), r.last.cell, r.last.x, enlarged);
    const int added = static_cast<int>(enlarged.contacts.size()) - 1;
    ASSERT_TRUE(std::find(keep.begin(), keep.end(), added) != keep.end());
    std::unique_ptr<Branch> owner;
    BranchPoint after;
    int continuing = 0, pivot = -1;
    std::vector<std::vector<std::array<int, 4>>> seen;
    for (int k : keep) {
      std::vector<Contact> rest = enlarged.contacts;
      rest.erase(rest.begin() + k);
      Backbone reduced = find_backbone(rest, pot.n());
      std::vector<std::array<int, 4>> key;
      for (const Contact& c : reduced.contacts) key.push_back({c.i, c.j, c.m, c.n});
      std::sort(key.begin(), key.end());
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) continue;  // the same network again
      seen.push_back(key);
      auto br2 = std::make_unique<Branch>(pot, std::move(reduced), 0, BranchOptions{});
      Cell c{r.last.cell.L, r.last.gamma + 1e-8};
      Vec x = r.last.x;
      for (Eigen::Index i = 0; i + 1 < x.size(); i += 2) x[i] += 1e-8 * x[i + 1];
      BranchPoint at;
      if (!br2->start(c, x, at) || !(at.margin() > 0)) continue;
      ++continuing;
      pivot = k;
      owner = std::move(br2);
      after = at;
    }
    ASSERT_EQ(continuing, 1);
    ASSERT_NE(pivot, added);
    const Contact removed = enlarged.contacts[static_cast<std::size_t>(pivot)];
    Branch& next = *owner;
    // the removed contact is open after the event
    const JammingPoint jp = solve_jamming_point(pot.disks(), after.cell, after.x, next.backbone());
    ASSERT_TRUE(jp.converged);
    EXPECT_GT(gap_of(pot, jp, removed), 0);
    // φ_J is continuous at a kink: both networks give the same φ_J at the event
    BranchPoint at_event;
    ASSERT_TRUE(next.point_at(after, r.last.gamma, at_event));
    EXPECT_NEAR(pot.disks().phi(at_event.cell.L), pot.disks().phi(r.last.cell.L), 1e-12);
    ++kinks;
  }
  EXPECT_GE(kinks, 1);
}

TEST(Branch, EventDrivenMapEqualsFixedStepMap) {
  // One unit of strain from 10 N = 6 packings and from every N = 4 packing (hyperstatic
  // junctions among them): the event-driven path ends in the same state as the fixed-step
  // path with bisected events (δγ = 1e-3), and records the same numbers of each event type.
  std::int64_t jumps_event = 0, jumps_step = 0, kinks_event = 0, kinks_step = 0;
  for (int n : {4, 6}) {
    const Potential pot(Disks::bidisperse(n));
    for (const Packing& p : ms_packings(pot, n == 4 ? 6 : 10)) {
      ShearOptions ev = ShearOptions::for_protocol("reference");
      ev.protocol.minimizer = MinimizerKind::LM;
      ShearOptions st = ev;
      st.event_driven = false;
      ShearState fe, fs;
      const PathOutcome oe = shear_to_one(pot, p, ev, &fe);
      const PathOutcome os = shear_to_one(pot, p, st, &fs);
      ASSERT_TRUE(oe.ms_end);
      ASSERT_TRUE(os.ms_end);
      const Packing a = at_zero_strain(pot, fe), b = at_zero_strain(pot, fs);
      EXPECT_NEAR(a.phi_j, b.phi_j, 1e-12) << "N = " << n;
      EXPECT_TRUE(same_state(state_geometry(a), state_geometry(b), 1e-7)) << "N = " << n;
      auto count = [](const PathOutcome& o, EventType t) {
        return std::count_if(o.events.begin(), o.events.end(), [t](const ShearEvent& e) { return e.type == t; });
      };
      jumps_event += count(oe, EventType::Jump);
      jumps_step += count(os, EventType::Jump);
      kinks_event += count(oe, EventType::Kink);
      kinks_step += count(os, EventType::Kink);
      EXPECT_GT(oe.work.branch_points, 0);
    }
  }
  // a jump next to another change can be one event in one and two in the other
  EXPECT_NEAR(static_cast<double>(jumps_event), static_cast<double>(jumps_step), 1.0);
  // the fixed-step shear calls a kink "continuous" when its bisection bracket holds a
  // second change; allow one such difference in the sample
  EXPECT_NEAR(static_cast<double>(kinks_event), static_cast<double>(kinks_step), 1.0);
  EXPECT_GT(jumps_event, 0);
  EXPECT_GT(kinks_event, 0);
}

TEST(Branch, CageClosingOnARattlerIsLocatedAtTheRootOfItsClearance) {
  // Networks of N = 10 packings followed until a cage closes on a rattler: the located
  // strain must be the root of the rattler's clearance at its cage centre, found
  // independently by bisection with fresh Gauss–Newton solves of the backbone and a fresh
  // centring from the rattlers' place at the last point, to 1e-10.
  const Potential pot(Disks::bidisperse(10));
  int cages = 0;
  for (const auto& [p, b] : packings_with_rattlers(pot, 5, 40, 400)) {
    if (cages >= 3) break;
    Branch br(pot, b, 0, BranchOptions{});
    BranchPoint start;
    ASSERT_TRUE(br.start(p.cell, p.x, start));
    if (!(start.margin() > 0)) continue;
    const Branch::Result r = br.follow(start, 1.0);
    if (r.end != BranchEnd::Rattler) continue;
    ++cages;
    std::vector<int> rattlers;
    for (int i = 0; i < pot.n(); ++i)
      if (b.rattler[static_cast<std::size_t>(i)]) rattlers.push_back(i);
    const auto clearance = [&](double g) {
      JammingPoint jp = solve_at(pot, b, r.last, g);
      return centre_rattlers(pot.disks(), jp.cell, jp.x, rattlers);
    };
    const double located = r.last.gamma;
    EXPECT_LE(r.beyond.gamma - r.last.gamma, 1e-12);
    ASSERT_GT(clearance(located - 1e-7), 0);
    ASSERT_LT(clearance(located + 1e-7), 0);
    EXPECT_NEAR(located, bisect(clearance, located - 1e-7, located + 1e-7), 1e-10);
  }
  EXPECT_GE(cages, 1);
}

TEST(Branch, RattlersStayOutOfOverlap) {
  // Along every branch of a path the rattlers sit at their cage centres, never
  // overlapping: the points of a followed N = 10 network have no overlapping pair image.
  const Potential pot(Disks::bidisperse(10));
  int with_rattlers = 0;
  for (const auto& [p, b] : packings_with_rattlers(pot, 11, 12, 400)) {
    ++with_rattlers;
    Branch br(pot, b, 0, BranchOptions{});
    BranchPoint start;
    ASSERT_TRUE(br.start(p.cell, p.x, start));
    const Branch::Result r = br.follow(start, 1.0);
    // the last point on the branch: no overlap beyond rounding
    double worst = 0;
    for (int i = 0; i < pot.n(); ++i)
      for (int j = i + 1; j < pot.n(); ++j) {
        const double s = pot.disks().sigma(i, j);
        r.last.cell.for_each_image(r.last.x[2 * j] - r.last.x[2 * i], r.last.x[2 * j + 1] - r.last.x[2 * i + 1], s,
                                   [&](double, double, double r2, int, int) { worst = std::max(worst, s - std::sqrt(r2)); });
      }
    EXPECT_LT(worst, 1e-10);
  }
  EXPECT_GE(with_rattlers, 1);
}

TEST(Branch, SymmetricHyperstaticNetworkIsFollowedWithItsElasticForces) {
  // N = 4 and 8 packings with more contacts than 2N' − 1 whose constraints stay consistent along γ
  // (their symmetry implies the extra contacts, docs/methods.md §5.1). (1) The branch
  // follows the whole network: its points solve every constraint a finite strain on. (2)
  // Its forces are those a compressed packing carries: compress the jamming point by
  // 1e-7 in L, minimise the energy, and the pair forces (1 − r/σ)/σ, normalised like the
  // network's, agree to 1e-6 — an elastic self-stress, where the minimum-norm one of the
  // force balance alone differs. (3) The branch advances by continuation steps.
  int followed = 0, followed_8 = 0;
  for (int n : {4, 8}) {
  const Potential pot(Disks::bidisperse(n));
  for (const SymmetricNetwork& s : symmetric_hyperstatic_networks(pot, n == 4 ? 6 : 150)) {
    const Backbone& b = s.backbone;
    const BranchPoint& q = s.q;
    const BranchPoint& ahead = s.ahead;
    Branch br(pot, b, 0, BranchOptions{});
    ++followed;
    const JammingPoint check = solve_at(pot, b, q, q.gamma + 1e-3);
    ASSERT_TRUE(check.converged);
    EXPECT_LT(check.max_residual, 1e-13);
    EXPECT_NEAR(ahead.cell.L, check.cell.L, 1e-12);
    // (2) forces of a packing compressed just above the jamming point
    const double scale = 1.0 - 1e-7;
    const Cell squeezed{q.cell.L * scale, q.cell.gamma};
    Vec x = q.x * scale;
    PackingObjective obj(pot, squeezed);
    MinimizeOptions mo;
    mo.force_tolerance = 1e-13;
    minimize(MinimizerKind::LM, obj, x, mo);
    std::vector<double> elastic;
    for (const Contact& c : q.contacts) {
      double f = 0;
      for (const Contact& d : pot.contacts(squeezed, x))
        if (d.i == c.i && d.j == c.j && d.m == c.m && d.n == c.n) f = d.delta() / d.sigma;
      elastic.push_back(f);
    }
    double sum_e = 0, sum_q = 0;
    for (std::size_t k = 0; k < elastic.size(); ++k) {
      sum_e += elastic[k];
      sum_q += q.force[k];
    }
    for (std::size_t k = 0; k < elastic.size(); ++k)
      EXPECT_NEAR(q.force[k] / sum_q, elastic[k] / sum_e, 1e-6) << "contact " << k;
    // (3) the branch advances by continuation steps to its first event or 0.05
    const Branch::Result fr = br.follow(q, q.gamma + 0.05);
    EXPECT_GT(fr.points, 0);
    EXPECT_TRUE(fr.end == BranchEnd::Reached || fr.end == BranchEnd::ForceZero || fr.end == BranchEnd::GapZero)
        << to_string(fr.end);
    if (n == 8) ++followed_8;
  }
  }
  EXPECT_GE(followed, 2);
  EXPECT_GE(followed_8, 1);  // crystal-like N = 8 packings: 16 and 18 contacts on 8 disks
}

TEST(Branch, APairHeldAtContactWithoutBeingOneIsNoEventAtEveryStep) {
  // A symmetric hyperstatic network less one of its contacts (docs/methods.md §5.1): where
  // the rest still fixes the configuration, it follows the same branch, so the dropped
  // pair stays at r = σ (gap ≡ 0 to rounding) as a watched non-contact. It must not be
  // predicted as an event at every step: the branch advances by continuation steps to a
  // real event or the target, and never ends as a fold (a crawl at min_step).
  int dropped_pairs_at_contact = 0;
  for (int n : {4, 8}) {
    const Potential pot(Disks::bidisperse(n));
    for (const SymmetricNetwork& s : symmetric_hyperstatic_networks(pot, n == 4 ? 6 : 150)) {
      const Packing& p = s.packing;
      const Backbone& b = s.backbone;
      for (std::size_t k = 0; k < b.contacts.size(); ++k) {
        std::vector<Contact> rest = b.contacts;
        rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(k));
        const Backbone reduced = find_backbone(rest, pot.n());
        if (reduced.size != b.size) continue;  // a disk became a rattler: another network
        Branch br(pot, reduced, 0, BranchOptions{});
        BranchPoint r, r_ahead;
        if (!br.start(p.cell, p.x, r) || !(r.margin() > 0)) continue;
        if (!br.point_at(r, r.gamma + 1e-3, r_ahead)) continue;
        if (!(std::abs(r_ahead.gap_margin) < 1e-12)) continue;  // the dropped pair is not held at σ
        ++dropped_pairs_at_contact;
        const Branch::Result fr = br.follow(r, r.gamma + 0.05);
        EXPECT_NE(fr.end, BranchEnd::Fold) << "N = " << n << ", contact " << k << " dropped";
        EXPECT_LT(fr.points, 200) << "N = " << n << ", contact " << k << " dropped";
      }
    }
  }
  EXPECT_GE(dropped_pairs_at_contact, 2);
}

TEST(Branch, ARattlerSitsWhereTheStrainPutsItNotWhereTheStepsLedIt) {
  // The same N = 10 network followed with the largest step 0.02 and 0.0025: at the first
  // event both branches end at the same strain with every rattler at the same place.
  const Potential pot(Disks::bidisperse(10));
  int compared = 0;
  for (const auto& [p, b] : packings_with_rattlers(pot, 11, 8, 200)) {
    if (compared >= 4) break;
    BranchOptions coarse, fine;
    fine.max_step = 0.0025;
    Branch bc(pot, b, 0, coarse), bf(pot, b, 0, fine);
    BranchPoint sc, sf;
    ASSERT_TRUE(bc.start(p.cell, p.x, sc));
    ASSERT_TRUE(bf.start(p.cell, p.x, sf));
    const Branch::Result rc = bc.follow(sc, 0.5), rf = bf.follow(sf, 0.5);
    if (rc.end != rf.end) continue;  // a different first event: compared elsewhere
    ++compared;
    EXPECT_NEAR(rc.last.gamma, rf.last.gamma, 1e-11);
    for (int i = 0; i < pot.n(); ++i)
      if (b.rattler[static_cast<std::size_t>(i)]) {
        EXPECT_NEAR(rc.last.x[2 * i], rf.last.x[2 * i], 1e-9) << "rattler " << i;
        EXPECT_NEAR(rc.last.x[2 * i + 1], rf.last.x[2 * i + 1], 1e-9) << "rattler " << i;
      }
  }
  EXPECT_GE(compared, 2);
}
