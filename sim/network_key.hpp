#pragma once
// Identity of a contact network across trajectories and strains (docs/methods.md §4 "Canonical
// contact networks", §10.12): an exact, label-invariant canonical form, and the published key
// (eigenvalues of the 0/1 connectivity matrix) for comparison.
//
// What is compared. A network is the multigraph of backbone contacts on the N particles,
// each contact c = (i, j, m, n) carrying the lattice offset of the touching image:
// the contact vector is v_c = x_j + m·a1 + n·a2 − x_i with a1 = (L, 0), a2 = (γL, L)
// (sim/potential.hpp). Two networks are the same iff one maps onto the other by the
// symmetries of simple shear (docs/methods.md §4, §10.11):
//   * relabeling of same-size particles (vertex colour = diameter);
//   * translation: moving particle i by a lattice vector w_i (re-wrapping, or a rigid
//     translation that carries particles across the boundary) changes every offset by a
//     coboundary, o_c → o_c + w_i − w_j. The gauge is fixed below, so the key does not
//     depend on how positions were wrapped;
//   * rotation by π (−I): it maps the lattice onto itself with a1 → −a1, a2 → −a2, so
//     every offset changes sign, o_c → −o_c (optional, on by default).
// The other roto-inversions of the square (at integer/half-integer strain) are NOT
// identified: they make polarizations, distinct states (docs/methods.md §4). Offsets are in the
// basis (a1, a2) of the strain they were measured at; along a family the basis moves
// continuously with γ and offsets stay constant, so keys are comparable at any strain.
// (γ and γ+1 have the same lattice but a2 differs by a1; compare within one period.)
//
// Canonical form (exact). Offsets are gauge dependent, so they cannot be vertex or edge
// colours before the labels are fixed. Instead:
//   1. nauty (densenauty) canonically labels the coloured underlying multigraph: particle
//      vertices coloured by diameter, one subdivision vertex per touching pair coloured by
//      the pair's number of contacts (images). Particles without contacts (rattlers) are
//      left out and only counted per size. nauty also returns the automorphism group
//      generators; the group is enumerated by closure.
//   2. For each labelling ℓ∘α (α an automorphism) and each sign s = ±1 the offsets are
//      gauge-fixed: a breadth-first spanning forest in label order, roots at gauge 0, each
//      new vertex v reached from u gauged so that the lexicographically smallest offset of
//      the u→v contacts becomes (0, 0) (the order of parallel contacts' offsets does not
//      depend on the gauge, so this is well defined). The contacts are then written as
//      sorted (ℓ(i), ℓ(j), m, n) with ℓ(i) < ℓ(j).
//   3. The key is the lexicographically smallest such list over (α, s), with the colour
//      sequence in front. Isomorphic networks have the same set of lists, so the same key;
//      and the key lists every contact with its offset, so equal keys mean isomorphic
//      networks: it is a complete invariant.
// Cost: one nauty call plus |Aut|·2 gauge fixings of O(contacts). Generic contact
// networks have trivial or tiny groups; the closure stops with std::runtime_error above
// max_group (10^6) elements. Thread safe (Debian's nauty keeps its workspace in TLS).
#include <compare>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace msfam::sim {

/// One contact: particles i, j and the offset (m, n) of the touching image of j.
struct NetworkEdge {
  int i = 0, j = 0, m = 0, n = 0;
  friend bool operator==(const NetworkEdge&, const NetworkEdge&) = default;
  friend auto operator<=>(const NetworkEdge&, const NetworkEdge&) = default;
};

/// Any list of records with fields i, j, m, n (sim::Contact, sim::LabeledContact, …).
template <class C>
std::vector<NetworkEdge> network_edges(const std::vector<C>& contacts) {
  std::vector<NetworkEdge> e;
  e.reserve(contacts.size());
  for (const auto& c : contacts) e.push_back({c.i, c.j, c.m, c.n});
  return e;
}

/// The canonical form: certificate (a complete description in canonical labels) and a
/// 64-bit hash of it. Equality and order compare the certificate.
struct NetworkKey {
  /// [N, distinct diameters D, D diameters in 1e-9 σ_s units, colour index of each
  ///  labelled particle (contacted ones first, in canonical order), number of contacts,
  ///  then (a, b, m, n) per contact, sorted]
  std::vector<std::int32_t> certificate;
  std::uint64_t hash = 0;
  friend bool operator==(const NetworkKey& a, const NetworkKey& b) {
    return a.hash == b.hash && a.certificate == b.certificate;
  }
  friend std::strong_ordering operator<=>(const NetworkKey& a, const NetworkKey& b) {
    if (auto c = a.hash <=> b.hash; c != 0) return c;
    return a.certificate <=> b.certificate;
  }
  [[nodiscard]] std::string hex() const;  ///< the hash as 16 hex digits
};

struct NetworkKeyOptions {
  bool half_turn = true;          ///< identify a network with its image under −I
  std::size_t max_group = 1000000;  ///< largest automorphism group enumerated
};

/// Canonical key of the network `edges` on particles with these diameters.
/// Throws std::invalid_argument on a bad particle index or a contact of a particle with
/// its own image at zero offset.
NetworkKey canonical_network_key(const std::vector<double>& diameter,
                                 std::span<const NetworkEdge> edges,
                                 const NetworkKeyOptions& opt = {});

/// The published key (docs/methods.md §4, §6): ascending eigenvalues of the N×N 0/1 connectivity
/// matrix (A_ij = 1 iff i and j touch through at least one image; offsets ignored).
std::vector<double> connectivity_spectrum(int n, std::span<const NetworkEdge> edges);

/// Published comparison: equal spectra within `tolerance` eigenvalue by eigenvalue.
bool same_spectrum(const std::vector<double>& a, const std::vector<double>& b,
                   double tolerance = 1e-9);

}  // namespace msfam::sim
