#pragma once
// The complete family map over a strain range (docs/methods.md §6): enumerate seeds on a
// strain grid, trace every packing into its family (sim/family.hpp), follow every family
// end to its neighbour, and merge families found more than once.
//
// Exact construction (method "exact"):
//   1. enumerate MS packings at γ_s = γ_min + s·Δγ (s = 0 … S, γ_S = γ_max), T trials each;
//   2. for the states of each strain in turn: a state already on a traced family (same
//      canonical key, γ_s inside the family, same state at γ_s up to translation, same-size
//      relabeling and −I: sim/family.hpp on_family) is assigned to it; the others are
//      traced (in parallel) and merged in state order, a traced family whose seed lies on
//      one merged before it being dropped as a duplicate;
//   3. every family end with a neighbour state (kink continuation or jump landing) is
//      looked up or traced in rounds, until no end leads to an untraced family;
//   4. each grid state records its family: the map is complete for the grid when every
//      state has one;
//   5. adaptive refinement (refine_rounds > 0): a family shorter than Δγ that lies between
//      two grid strains and is entered by no traced family's end (both its ends are jumps
//      out of it and no jump lands on it) is found by no step above. Each refinement round
//      enumerates (same trials / until_complete as the grid) at the midpoint of every
//      active strain interval, traces the states that lie on no traced family, and floods
//      their ends (step 3). An interval whose midpoint gave a new family is split in two,
//      both halves active in the next round; the others are closed. Round 1 has every grid
//      interval active. The refinement stops when a round adds no family (converged) or
//      after refine_rounds rounds. Every round and strain is recorded. What it can still
//      miss: a family that lies strictly inside an interval whose midpoint showed nothing
//      new and that no end leads onto (the map is complete for families that span a
//      sampled strain, and for families reachable across an end from those).
// The result does not depend on the thread count (tracing is deterministic per seed and
// merging is sequential in a fixed order).
//
// Published construction (method "grid", Gao et al. 2009): the same enumerations; each
// state at γ_s is followed by continuation to γ_{s±1} (or to where its network ends), and
// states at neighbouring strains with equal contact networks are linked; a family is a
// connected chain, its ends taken at the last grid strain it was enumerated at ± the
// distance its network survived. The network equality used is the published one
// (connectivity spectrum) or, with grid_exact_key, the canonical key. It uses the Δγ grid
// only, never the refinement strains of step 5.
//
// Statistics (docs/methods.md §6): N_f (families of positive length; zero-length junctions, e.g.
// hyperstatic packings at γ = 0 that lose a contact at once, are counted apart),
// ⟨N_s^p(γ)⟩ = Σ lengths / (γ_max − γ_min), ⟨φ_J(γ)⟩ (strain average of the mean φ_J of
// the families present at γ), the length distribution and its exponential decay length ξ
// (maximum likelihood with families clipped by the range as censored: ξ = Σ ℓ / number
// of families with no clipped end), the mean curvature C (mean over families of
// (φ'_end − φ'_begin)/ℓ = mean d²φ_J/dγ² on the family), and concavity (families whose
// smallest second difference of φ_J is below −concavity_tolerance).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sim/enumerate.hpp"
#include "sim/family.hpp"

namespace msfam::sim {

struct FamilyMapOptions {
  int n = 6;
  double alpha = 2.0;
  double gamma_min = 0.0, gamma_max = 0.5;
  double dgamma = 0.01;            ///< seed grid spacing Δγ
  std::int64_t trials = 2000;      ///< enumeration trials per grid strain (the cap with until_complete)
  /// > 0: each grid enumeration stops once the Good–Turing unseen mass of its states is
  /// below this (EnumerationOptions::until_complete). The map's completeness rests on the
  /// grid enumerations: a family entered by no traced family's end is found only by a seed.
  double until_complete = 0;
  std::uint64_t seed = 1;
  int threads = 1;
  ProtocolOptions enumeration_protocol = ProtocolOptions::named("fast");
  CatalogOptions catalog;
  FamilyOptions family;            ///< gamma_min/max are set from the range
  bool follow_neighbours = true;
  int refine_rounds = 0;           ///< step 5: at most this many refinement rounds (0: off)
  double concavity_tolerance = 1e-6;
  std::function<void(const std::string&)> log;  ///< progress messages (stderr)
};

/// The enumerated states of one grid strain and the family each lies on (−1: none).
struct GridStrain {
  double gamma = 0;
  int classes = 0;
  std::vector<double> phi;           ///< φ_J per state
  std::vector<std::int64_t> family;  ///< family index per state
  std::vector<NetworkState> states;  ///< seeds (kept for the grid method)
  std::vector<NetworkKey> keys;
};

/// One refinement round (step 5): the midpoints it enumerated and what they gave.
struct RefineRound {
  std::vector<double> gamma;             ///< strains enumerated (midpoints of active intervals)
  std::vector<std::int64_t> new_states;  ///< per strain: states on no family before this round
  std::vector<std::int64_t> new_families;///< per strain: new (valid) families traced from its states
  std::int64_t families_added = 0;       ///< new families in this round, neighbour flood included
};

struct FamilyMap {
  FamilyMapOptions options;
  std::vector<Family> families;
  std::vector<GridStrain> grid;
  std::vector<GridStrain> refined;       ///< refinement enumerations, in round order
  std::vector<int> refined_round;        ///< round (1, 2, …) of each refined strain
  std::vector<RefineRound> rounds;
  bool refine_converged = false;         ///< the last round added no family
  std::int64_t traces = 0;           ///< trace_family calls (duplicates included)
  std::int64_t duplicates = 0;       ///< traced families dropped as already known
  std::int64_t neighbour_rounds = 0;
  double seconds_enumerate = 0, seconds_trace = 0;
};

/// Enumerate the grid (step 1).
std::vector<GridStrain> enumerate_grid(const FamilyMapOptions& opt);

/// Enumerate one strain with the grid's options (trials, until_complete, protocol) and
/// the given seed.
GridStrain enumerate_strain(const FamilyMapOptions& opt, double gamma, std::uint64_t seed);

/// Steps 2–5 on an enumerated grid (step 5 enumerates the refinement strains itself).
FamilyMap build_family_map(const FamilyMapOptions& opt, std::vector<GridStrain> grid);

/// Index of the family that state s (key k) lies on, or −1.
std::int64_t find_family(const Potential& pot, const std::vector<Family>& families,
                         const NetworkKey& k, const NetworkState& s);

struct FamilyStatistics {
  int n_families = 0;              ///< positive length
  int n_junctions = 0;             ///< zero length (< 1e-7)
  int n_invalid = 0;               ///< seeds that were not valid states of their network
  double mean_distinct_polarized = 0;  ///< ⟨N_s^p(γ)⟩
  double mean_phi_j = 0;           ///< ⟨φ_J(γ)⟩
  double mean_length = 0;
  double xi = 0;                   ///< censored-exponential decay length of P(ℓ)
  int censored = 0;                ///< families with a clipped end
  double mean_curvature = 0;       ///< C
  int n_nonconcave = 0;
  std::vector<std::int64_t> nonconcave;  ///< their indices
  int ends_kink = 0, ends_jump = 0, ends_continuous = 0, ends_failed = 0, ends_range = 0;
  int jumps_down = 0;              ///< jumps that lowered φ_J (docs/methods.md §5: none expected)
  int ambiguous_ends = 0;          ///< more than one continuation accepted
  // N_s^p(γ) on a fine grid
  std::vector<double> curve_gamma, curve_phi;
  std::vector<std::int64_t> curve_count;
};

FamilyStatistics family_statistics(const FamilyMap& map, int curve_points = 2001);

/// Pairs (a, b), a < b, of valid family records that are one family traced twice: same
/// network key, overlapping strain intervals, and the same state (same_state, 1e-6) at the
/// middle of the overlap. Each such pair is a defect of the map (an end that depended on
/// something outside the network, e.g. where a rattler rode); the map should have none.
std::vector<std::pair<std::int64_t, std::int64_t>> overlapping_records(const Potential& pot,
                                                                      const std::vector<Family>& families);

/// Distinct states (same_state) at strain γ over the families that contain it.
int states_at(const Potential& pot, const std::vector<Family>& families, double gamma);

/// The published grid construction on the same grid. Families as chains of grid states.
struct GridFamily {
  double gamma_begin = 0, gamma_end = 0;  ///< estimated ends
  double mean_phi_j = 0;
  std::vector<std::pair<int, int>> members;  ///< (grid strain, state)
  std::int64_t exact_family = -1;   ///< the exact family of its first member (−1: none)
  int exact_families_spanned = 0;   ///< distinct exact families among its members
};

struct GridMethodOptions {
  bool exact_key = false;  ///< link by canonical key instead of connectivity spectrum
};

std::vector<GridFamily> grid_families(const Potential& pot, const FamilyMap& map,
                                      const GridMethodOptions& gopt);

}  // namespace msfam::sim
