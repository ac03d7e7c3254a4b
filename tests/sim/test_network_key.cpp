// Canonical contact-network keys (sim/network_key.hpp): invariance under the symmetries
// of simple shear, completeness where the published eigenvalue key fails.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <set>

#include "sim/enumerate.hpp"
#include "sim/network_key.hpp"
#include "sim/symmetry.hpp"

using namespace msfam::sim;

namespace {

const std::vector<double> kSizes6 = {1, 1, 1, 1.4, 1.4, 1.4};

// Relabel particles by perm (new index of old particle i is perm[i]).
std::vector<NetworkEdge> relabel(const std::vector<NetworkEdge>& e, const std::vector<int>& perm) {
  std::vector<NetworkEdge> out;
  for (auto c : e) {
    c.i = perm[static_cast<std::size_t>(c.i)];
    c.j = perm[static_cast<std::size_t>(c.j)];
    if (c.i > c.j) c = {c.j, c.i, -c.m, -c.n};
    out.push_back(c);
  }
  return out;
}

// Move particle p by the lattice vector w_p: o_c → o_c + w_i − w_j.
std::vector<NetworkEdge> regauge(const std::vector<NetworkEdge>& e, const std::vector<std::array<int, 2>>& w) {
  std::vector<NetworkEdge> out = e;
  for (auto& c : out) {
    c.m += w[static_cast<std::size_t>(c.i)][0] - w[static_cast<std::size_t>(c.j)][0];
    c.n += w[static_cast<std::size_t>(c.i)][1] - w[static_cast<std::size_t>(c.j)][1];
  }
  return out;
}

// An isostatic-looking network on 3 small + 3 large particles with several image
// offsets (two pairs touch through two images).
std::vector<NetworkEdge> sample_network() {
  return {{0, 1, 0, 0}, {0, 2, 1, 0}, {0, 3, 0, 0}, {0, 3, 0, 1}, {1, 2, 0, 0}, {1, 4, 0, -1},
          {1, 5, 0, 0}, {2, 4, 0, 0}, {2, 5, -1, 1}, {3, 4, 0, 0}, {3, 5, 1, 0}, {4, 5, 0, 0},
          {4, 5, 1, 0}};
}

// Same-size permutation from a seed.
std::vector<int> random_same_size_perm(std::mt19937& rng) {
  std::vector<int> s = {0, 1, 2}, l = {3, 4, 5};
  std::shuffle(s.begin(), s.end(), rng);
  std::shuffle(l.begin(), l.end(), rng);
  return {s[0], s[1], s[2], l[0], l[1], l[2]};
}

}  // namespace

TEST(NetworkKey, InvariantUnderRelabelingGaugeAndHalfTurn) {
  const auto e = sample_network();
  const NetworkKey k0 = canonical_network_key(kSizes6, e);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> shift(-2, 2);
  for (int trial = 0; trial < 200; ++trial) {
    auto f = relabel(e, random_same_size_perm(rng));
    std::vector<std::array<int, 2>> w(6);
    for (auto& wi : w) wi = {shift(rng), shift(rng)};
    f = regauge(f, w);
    if (trial % 2) for (auto& c : f) { c.m = -c.m; c.n = -c.n; }  // rotation by π
    std::shuffle(f.begin(), f.end(), rng);                        // contact order
    if (trial % 3 == 0) for (auto& c : f) c = {c.j, c.i, -c.m, -c.n};  // orientation
    const NetworkKey k = canonical_network_key(kSizes6, f);
    ASSERT_EQ(k, k0) << "trial " << trial;
    ASSERT_EQ(k.hash, k0.hash);
  }
}

TEST(NetworkKey, HalfTurnIdentifiedOnlyWhenAsked) {
  const auto e = sample_network();
  auto neg = e;
  for (auto& c : neg) { c.m = -c.m; c.n = -c.n; }
  EXPECT_EQ(canonical_network_key(kSizes6, e), canonical_network_key(kSizes6, neg));
  NetworkKeyOptions o;
  o.half_turn = false;
  // This network is not its own half-turn image up to relabeling and gauge.
  EXPECT_NE(canonical_network_key(kSizes6, e, o), canonical_network_key(kSizes6, neg, o));
}

TEST(NetworkKey, SwappingASmallAndALargeParticleChangesTheKey) {
  const auto e = sample_network();
  const auto f = relabel(e, {3, 1, 2, 0, 4, 5});
  EXPECT_NE(canonical_network_key(kSizes6, e), canonical_network_key(kSizes6, f));
}

TEST(NetworkKey, CospectralGraphsConfuseTheEigenvalueKeyNotTheCanonicalForm) {
  // The smallest connected cospectral pair on 6 vertices (found by exhaustive search
  // over all graphs on 6 vertices; spectrum −1.903, −1, −1, 0.194, 1, 2.709).
  const std::vector<NetworkEdge> a = {{0, 1, 0, 0}, {0, 2, 0, 0}, {0, 3, 0, 0}, {0, 4, 0, 0},
                                      {0, 5, 0, 0}, {1, 2, 0, 0}, {3, 4, 0, 0}};
  const std::vector<NetworkEdge> b = {{0, 1, 0, 0}, {0, 2, 0, 0}, {0, 3, 0, 0}, {1, 2, 0, 0},
                                      {1, 3, 0, 0}, {2, 4, 0, 0}, {3, 5, 0, 0}};
  EXPECT_TRUE(same_spectrum(connectivity_spectrum(6, a), connectivity_spectrum(6, b), 1e-12));
  // Not isomorphic: degree sequences differ (5,2,2,2,2,1 vs 3,3,3,3,1,1), under any colouring.
  for (const auto& sizes : {std::vector<double>(6, 1.0), kSizes6})
    EXPECT_NE(canonical_network_key(sizes, a), canonical_network_key(sizes, b));
}

TEST(NetworkKey, DifferentImageOffsetsOnTheSameGraphToldApart) {
  // A triangle 0-1-2 with net winding (0,0) versus (1,0), plus the same graph elsewhere.
  const std::vector<double> d = {1, 1, 1};
  const std::vector<NetworkEdge> flat = {{0, 1, 0, 0}, {1, 2, 0, 0}, {0, 2, 0, 0}};
  const std::vector<NetworkEdge> wound = {{0, 1, 0, 0}, {1, 2, 0, 0}, {0, 2, -1, 0}};
  const std::vector<NetworkEdge> wound_y = {{0, 1, 0, 0}, {1, 2, 1, 1}, {0, 2, 0, 0}};
  EXPECT_TRUE(same_spectrum(connectivity_spectrum(3, flat), connectivity_spectrum(3, wound)));
  const auto kf = canonical_network_key(d, flat), kw = canonical_network_key(d, wound),
             ky = canonical_network_key(d, wound_y);
  EXPECT_NE(kf, kw);
  EXPECT_NE(kw, ky);
  EXPECT_NE(kf, ky);
  // Winding (1,0) and (−1,0) are half-turn images of each other.
  const std::vector<NetworkEdge> wound_back = {{0, 1, 0, 0}, {1, 2, 0, 0}, {0, 2, 1, 0}};
  EXPECT_EQ(kw, canonical_network_key(d, wound_back));
  // On the 6-particle sample: moving one contact to another image changes the key
  // (its cycles' windings change), although the 0/1 connectivity does not.
  auto e = sample_network();
  auto f = e;
  f[1].m += 1;
  EXPECT_TRUE(same_spectrum(connectivity_spectrum(6, e), connectivity_spectrum(6, f)));
  EXPECT_NE(canonical_network_key(kSizes6, e), canonical_network_key(kSizes6, f));
}

TEST(NetworkKey, RattlersCountOnlyBySize) {
  auto e = sample_network();
  // Drop every contact of particle 2 (it becomes a rattler); relabeling the rattler with
  // another small particle that is also free gives the same key.
  std::vector<NetworkEdge> f;
  for (const auto& c : e)
    if (c.i != 2 && c.j != 2) f.push_back(c);
  const auto k = canonical_network_key(kSizes6, f);
  EXPECT_EQ(k, canonical_network_key(kSizes6, relabel(f, {1, 0, 2, 3, 4, 5})));
  EXPECT_NE(k, canonical_network_key(kSizes6, e));
}

TEST(NetworkKey, BadInputThrows) {
  EXPECT_THROW(canonical_network_key(kSizes6, std::vector<NetworkEdge>{{0, 6, 0, 0}}),
               std::invalid_argument);
  EXPECT_THROW(canonical_network_key(kSizes6, std::vector<NetworkEdge>{{1, 1, 0, 0}}),
               std::invalid_argument);
}

namespace {
// Backbone contacts of a state geometry found from distances: |r − σ| < 1e-9.
std::vector<NetworkEdge> contacts_of(const StateGeometry& g) {
  std::vector<NetworkEdge> e;
  const std::size_t n = g.position.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double s = 0.5 * (g.diameter[i] + g.diameter[j]);
      const double dx = g.position[j].x() - g.position[i].x(), dy = g.position[j].y() - g.position[i].y();
      g.cell.for_each_image(dx, dy, s + 1e-9, [&](double vx, double vy, double r2, int, int) {
        if (std::sqrt(r2) < s - 1e-9) return;
        int m, nn;
        g.cell.image_offsets(dx, dy, vx, vy, m, nn);
        e.push_back({static_cast<int>(i), static_cast<int>(j), m, nn});
      });
    }
  return e;
}
}  // namespace

TEST(NetworkKey, RealPackingsPolarizationsAndSymmetriesAtGammaZero) {
  // The N=6 catalog at γ=0 (20 eigenvalue classes, 68 states when complete, docs/methods.md §4). Polarizations of
  // a class share the 0/1 connectivity spectrum (same graph); the canonical key tells
  // every state apart, and the number of distinct keys among a state's 8 lattice-symmetry
  // images is its polarization count (images under −I fall together).
  EnumerationOptions o;
  o.n = 6;
  o.gamma = 0.0;
  o.trial_end = 6000;
  o.seed = 3;
  o.threads = 2;
  o.protocol = ProtocolOptions::named("fast");
  const auto r = enumerate(o);
  // (6000 trials reach 19 of the 20 classes; the full 20/68 needs ~2e4, test_enumeration)
  ASSERT_GE(r.catalog.distinct(), 18);
  ASSERT_GE(r.catalog.distinct_polarized(), 60);
  std::set<NetworkKey> keys;
  std::set<std::vector<long long>> spectra;
  std::mt19937 rng(11);
  for (const auto& st : r.catalog.states()) {
    const StateGeometry& g = st.geometry;
    const auto e = contacts_of(g);
    ASSERT_EQ(e.size(), st.packing.contacts.size());
    const NetworkKey k = canonical_network_key(g.diameter, e);
    // The key from the packing's own contact list (the protocol's wrap gauge, particles
    // renumbered to the backbone) agrees.
    {
      std::vector<int> idx;
      std::vector<double> bd;
      for (std::size_t i = 0; i < st.packing.rattler.size(); ++i) {
        idx.push_back(st.packing.rattler[i] ? -1 : static_cast<int>(bd.size()));
        if (!st.packing.rattler[i]) bd.push_back(st.packing.diameter[i]);
      }
      auto pe = network_edges(st.packing.contacts);
      for (auto& c : pe) c = {idx[static_cast<std::size_t>(c.i)], idx[static_cast<std::size_t>(c.j)], c.m, c.n};
      EXPECT_EQ(k, canonical_network_key(bd, pe));
    }
    keys.insert(k);
    std::vector<long long> sp;
    for (double v : connectivity_spectrum(static_cast<int>(g.diameter.size()), e))
      sp.push_back(std::llround(v * 1e8));
    spectra.insert(sp);
    // Translation + relabeling + half turn, recomputed from positions.
    StateGeometry h = transformed(g, -Mat2::Identity());
    const Vec2 t(std::uniform_real_distribution<double>(0, 3)(rng), 1.3);
    for (auto& p : h.position) p += t;
    std::vector<int> perm(h.position.size());
    std::iota(perm.begin(), perm.end(), 0);
    // shuffle within each size (the backbone lists small disks before large ones)
    const auto n_small = std::count(g.diameter.begin(), g.diameter.end(), 1.0);
    std::shuffle(perm.begin(), perm.begin() + n_small, rng);
    std::shuffle(perm.begin() + n_small, perm.end(), rng);
    StateGeometry h2 = h;
    for (std::size_t i = 0; i < perm.size(); ++i) {
      h2.position[static_cast<std::size_t>(perm[i])] = h.position[i];
      h2.diameter[static_cast<std::size_t>(perm[i])] = h.diameter[i];
    }
    EXPECT_EQ(canonical_network_key(h2.diameter, contacts_of(h2)), k);
    std::set<NetworkKey> images;
    for (const Mat2& R : lattice_symmetries(g.cell)) {
      const auto gi = transformed(g, R);
      images.insert(canonical_network_key(gi.diameter, contacts_of(gi)));
    }
    EXPECT_EQ(static_cast<int>(images.size()), count_polarizations(g));
  }
  // every state its own key; the published key cannot even separate polarizations
  EXPECT_EQ(keys.size(), r.catalog.states().size());
  EXPECT_LE(spectra.size(), static_cast<std::size_t>(r.catalog.distinct()));
}
