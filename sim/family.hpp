#pragma once
// Geometrical families by continuation (docs/methods.md §6).
//
// A family is one contact network over a continuous strain interval. Its states solve the
// network's constraint equations (sim/jamming_point.hpp)
//     r_c(x, L; γ) = |x_j − x_i + L·(m + nγ, n)| − σ_ij = 0   for every contact c,
// with φ free (through L) and translations fixed by minimum-norm steps; the contact forces
// follow from force balance J_xᵀ f = 0, J_Lᵀ f = 1. Positions are never re-wrapped along a
// trace, so the offsets (m, n) of a contact stay constant (the lattice basis a1 = (L, 0),
// a2 = (γL, L) moves with γ).
//
// Continuation (docs/methods.md §6, the event-driven continuation of §5.1). The family's
// backbone is followed by sim/branch.hpp (Branch): tangent predictor, Gauss–Newton
// corrector of the jamming point, and three margins that are each zero at an end:
//   (b) force      the smallest contact force over the mean (a contact opens),
//   (c) gap        (r − σ)/σ of the nearest non-contact backbone pair image (a contact closes),
//   (d) stability  λ_3/λ_max − ms_threshold of the stiffness matrix Σ n̂n̂ᵀ/σ² (docs/methods.md
//                  §3, §10.3), and (a) a corrector that does not converge even for tiny
//                  steps (a fold, or a hyperstatic junction whose constraints hold at one
//                  strain only).
// The end is the first root of the smallest margin, located by the Illinois method to
// |Δγ| ≤ locate_tolerance (1e-12), the same location as the events of `transitions`.
// Branch sees the backbone disks only (a system of its own) and advances γ upwards; the
// lower direction is traced in the mirror image x → −x (γ → −γ, offsets (m, n) → (−m, n),
// docs/methods.md §1). Samples are taken every `step` in γ and at both ends; between
// samples the corrector takes steps of at most `step`, shorter where a margin is
// predicted to reach zero.
// Ends. cause: force (a contact force reached zero), contact (a gap closed), unstable,
// no_solution, or range (the strain range was reached; the family is clipped there).
// Classification (docs/methods.md §5): from the end state, candidate networks are the old one with at
// most one contact removed and at most one near-touching pair image (gap < 1e-7) added;
// each is continued `just_past` (then `past`) beyond the end and accepted if valid and
// continuous (no particle moves more than 1e-5); its φ_J at the end strain itself is
// phi_next. One accepted candidate with one lost and one gained
// contact: kink; with only a loss or only a gain: continuous (e.g. a hyperstatic junction
// at γ = 0 losing its extra contact). No stable continuation: jump — the protocol re-jams
// from the end state strained a further `past` (affine step, then jam_from, docs/methods.md §5), and
// the packing it lands on seeds the neighbour family. A protocol landing that moves no
// backbone particle more than 1e-5 σ_s non-affinely (a continuation the candidate search
// missed, e.g. a rattler joining the backbone) is recorded as a kink with empty lost/gained.
//
// Rattlers are not part of a family: they move affinely with the cell along a trace, are
// pushed back into their cage at every sample where that makes them overlap (gradient steps on the overlap,
// then, if those stall, placed at the point of largest clearance in the whole cell), and
// are used to start the protocol at a jump. A family ends on a rattler (cause contact) only
// where no point of the cell has room for it (located by bisection on that, to
// locate_tolerance), so its ends depend on the backbone alone,
// not on where the rattler rode. A particle caged exactly in one packing and rattling in
// another gives two networks with different keys: "twins" of docs/methods.md §10.13 are two families.
#include <cstdint>
#include <string>
#include <vector>

#include "sim/jamming.hpp"
#include "sim/network_key.hpp"
#include "sim/packing.hpp"
#include "sim/symmetry.hpp"

namespace msfam::sim {

struct FamilyOptions {
  double step = 1e-3;              ///< sample spacing in γ, and the largest continuation step
  double locate_tolerance = 1e-12; ///< ends are located to this in γ (Illinois on the margins)
  double gamma_min = 0.0, gamma_max = 0.5;  ///< strain range: families are clipped to it
  double contact_tolerance = 1e-9; ///< |r − σ| that counts as a contact at a jamming point
  double near_gap = 1e-7;          ///< gap (σ_s) of a pair image that may join at an end
  double just_past = 4e-9;         ///< first distance past an end continuations are tried (γ)
  double past = 1e-7;              ///< second distance past an end continuations are tried (γ)
  double jump_offset = 1e-6;       ///< a jump is re-jammed from the end state strained this far
                                   ///  (ShearOptions::jump_offset, sim/shear.hpp)
  double ms_threshold = 1e-10;     ///< relative stiffness eigenvalue threshold (docs/methods.md §10.3)
  ProtocolOptions protocol = ProtocolOptions::named("reference");  ///< re-jam at jumps
  AnalysisOptions analysis;
};

/// A state on a network: cell (its γ), all positions (rattlers ride along affinely), and
/// the backbone (rattler flags and contacts with offsets in the gauge of x).
struct NetworkState {
  Cell cell;
  Vec x;
  Backbone backbone;
};

/// One sample of a family.
struct FamilyPoint {
  double gamma = 0;
  double L = 0;
  double phi = 0;
  double dphi = 0;                 ///< dφ_J/dγ from the tangent
  double min_force = 0;            ///< smallest normalised contact force
  double min_gap = 0;              ///< smallest gap of a non-contact pair image (σ_s)
  Vec x;                           ///< positions (backbone exact; rattlers affine)
};

enum class EndType : std::int8_t { Range = 0, Kink = 1, Jump = 2, Continuous = 3, Failed = 4 };
enum class EndCause : std::int8_t { Range = 0, Force = 1, Contact = 2, Unstable = 3, NoSolution = 4 };
const char* to_string(EndType t);
const char* to_string(EndCause c);

struct FamilyEnd {
  double gamma = 0;                ///< last strain on the family (the end, to locate_tolerance)
  double bracket = 0;              ///< width of the final Illinois bracket (0: not bracketed)
  EndType type = EndType::Range;
  EndCause cause = EndCause::Range;
  /// Contacts (original labels) lost and gained across the end, in the family gauge; for a
  /// kink found by a protocol landing, gained ones are in the gauge of `next`.
  std::vector<NetworkEdge> lost, gained;
  double phi_end = 0;              ///< φ_J at the end
  double phi_next = 0;             ///< φ_J of the neighbour at the end strain (jump: the
                                   ///  packing landed on, jump_offset past the end)
  double displacement = 0;         ///< largest non-affine move of a backbone particle (jump)
  bool has_next = false;
  NetworkState next;               ///< the neighbour's state just past the end
  bool next_ms = false;            ///< jump: the protocol landed in an MS packing
  int candidates_valid = 0;        ///< continuations accepted (more than one: ambiguous)
  std::int64_t neighbour = -1;     ///< family index of the neighbour (set by the map)
};

struct Family {
  std::vector<double> diameter;
  NetworkKey key;                  ///< canonical key of the backbone network
  Backbone backbone;               ///< contacts in the gauge of points[k].x
  std::vector<FamilyPoint> points; ///< ascending γ; front/back are the ends
  FamilyEnd lower, upper;
  double seed_gamma = 0;
  bool valid_seed = true;          ///< false: the seed itself was not a valid state
  std::string failure;
  int solves = 0;                  ///< Gauss–Newton solves spent (continuation and end location)
  [[nodiscard]] double gamma_begin() const { return points.empty() ? 0 : points.front().gamma; }
  [[nodiscard]] double gamma_end() const { return points.empty() ? 0 : points.back().gamma; }
  [[nodiscard]] double length() const { return gamma_end() - gamma_begin(); }
  /// ∫φ_J dγ / length by the trapezoid rule on the samples (φ_J at the seed if length 0).
  [[nodiscard]] double mean_phi() const;
  /// Mean curvature (dφ/dγ(end) − dφ/dγ(begin)) / length: the mean of d²φ_J/dγ².
  [[nodiscard]] double mean_curvature() const;
  /// Smallest second difference of φ_J between neighbouring samples (concavity check).
  [[nodiscard]] double min_curvature() const;
};

/// The network state of an analysed MS packing at its exact jamming point: backbone
/// contacts re-read from x_jam (|r − σ| ≤ contact_tolerance), rattlers at their positions.
NetworkState state_from_packing(const Packing& p, const FamilyOptions& opt);

/// Canonical key of a state's backbone network (rattlers as isolated vertices).
NetworkKey network_key_of(const std::vector<double>& diameter, const Backbone& b);

/// Trace the family through `seed` in both directions within [gamma_min, gamma_max].
Family trace_family(const Potential& pot, const NetworkState& seed, const FamilyOptions& opt);

/// The family's exact state at strain γ (continued from the nearest sample); false if γ
/// is outside the family or the solve fails.
bool family_state_at(const Potential& pot, const Family& f, double gamma, NetworkState& out,
                     double* phi = nullptr);

/// Backbone geometry of a network state (for same_state comparisons).
StateGeometry geometry_of(const std::vector<double>& diameter, const NetworkState& s);

/// True iff the state lies on family f: same key, γ inside the family, and the family's
/// state at that strain is the same state (same_state within `tolerance`).
bool on_family(const Potential& pot, const Family& f, const NetworkKey& key,
               const NetworkState& s, double tolerance = 1e-6);

}  // namespace msfam::sim
