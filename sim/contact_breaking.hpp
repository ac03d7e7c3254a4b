#pragma once
// Contact-breaking moves: from an MS packing at its jamming point, open one contact of the
// isostatic backbone network, follow the one floppy mode that opens it until another
// contact closes, and re-jam from there with a protocol (docs/methods.md §9,
// "Contact-breaking moves").
//
// The network at its jamming point z₀ = (x_backbone, L) has 2N' − 1 contacts c with
// r_c(z) = σ_c (sim/jamming_point.hpp) and a Jacobian J of full row rank whose null space is
// the two translations. Opening contact c alone leaves one floppy mode: the path z(s) with
//   r_k(z(s)) = σ_k  (k ≠ c),   r_c(z(s)) = σ_c + s,   s ≥ 0,
// whose tangent dz/ds = J⁺ e_c is the minimum-norm solution of J dz = e_c (no translation).
// Along it φ falls at first: force balance Jᵀf = e_L (the L column normalised to 1) gives
// dL/ds = fᵀ J dz/ds = f_c > 0 for a stable packing, so the move is the one the issue calls
// "the direction that lowers φ". It is followed by predictor (tangent) and Gauss–Newton
// corrector (minimum-norm steps, the jamming-point solver's) in steps that move no disk
// by more than `step`, until a backbone pair image that is not a network contact closes
// (located by bisection in s to `gap_tolerance`), the corrector fails (the path folds),
// or the disks have travelled `max_travel` in all. Rattlers move affinely with L.
//
// Where the path ends the new contact and the 2N' − 2 kept ones form a network with as
// many constraints as an isostatic one: the next packing along this edge of the
// configuration-space polytope of the linear-programming jamming algorithms (Torquato &
// Jiao, PRE 82, 061302 (2010)). It is turned into an MS packing by the protocol: the
// end point is decompressed affinely by `decompress` in φ and re-jammed with
// jam_from_start (as a kick's start), then analysed as a trial's stop. So a state has
// 2N' − 1 moves, one per contact, deterministic for a given protocol.
//
// A hyperstatic backbone (2N' − 1 + e contacts, e > 0: common at γ = 0, where symmetric
// packings carry redundant contacts) stays rigid when one contact opens. Its moves are
// the edges of its degenerate vertex instead: the extreme rays of the cone of directions
// that open no contact to first order, {t : J t ≥ 0} modulo translations. Each ray keeps
// 2N' − 2 independent contacts closed, so it is the floppy mode of an isostatic
// subnetwork — the network less a set D of e contacts, with full row rank — with one
// more contact c opened, t = J_D⁺ e_c, that opens every dropped contact too
// (J_d t > 0 for d ∈ D; the gap watch then covers them like any other pair). Rays found
// from several (D, c) are kept once. Without them the move graph has no edge out of a
// hyperstatic state: at N = 8, γ = 0 (25 of 165 classes hyperstatic) closure under the
// isostatic moves alone stopped at 155 classes, the full-backbone states of lowest φ_J
// among those missed, reached only through hyperstatic neighbours (bench/RESULTS.md
// "Complete catalogs"). Excess above `max_excess` (3) is not broken (C(2N'+e, e)
// subsets).
//
// Rattlers ride affinely along the path; at its end those the backbone ran into are
// pushed off (push_off_overlaps) before the re-jam, so the protocol starts from a state
// whose only overlaps are none.
#include <string>
#include <utility>
#include <vector>

#include "sim/packing.hpp"

namespace msfam::sim {

struct ContactBreakOptions {
  double step = 0.02;            ///< σ_s: largest disk displacement per predictor step
  double max_travel = 1.0;       ///< σ_s: the path ends after this much (sum of the steps' largest displacements)
  double gap_tolerance = 1e-12;  ///< the closing contact's s is located to this (σ_s)
  double decompress = 0.02;      ///< the re-jam starts at φ(end point) − decompress
  /// 1: one move per edge. 2: also, where the end vertex is unstable (its re-jam ends in
  /// another packing; with vertex_test: it is not an MS packing itself), the moves of
  /// that vertex's network but the edge back.
  int depth = 1;
  /// Test every end vertex as a packing first (vertex_packing): one that is MS is the
  /// move's result — no re-jam, and not broken at depth 2 (its edges are its own moves
  /// once it is in the catalog). false: every end vertex is re-jammed (binaries before).
  bool vertex_test = true;
  [[nodiscard]] std::string validate() const;
};

/// A packing's backbone network at its exact jamming point, ready to be broken.
struct BreakableNetwork {
  Backbone backbone;
  JammingPoint point;   ///< converged, contacts re-evaluated at the solution
  bool isostatic = false;
  /// Moves of this network: one per contact if isostatic, else none.
  [[nodiscard]] int moves() const { return isostatic ? static_cast<int>(point.contacts.size()) : 0; }
};

/// The network of an MS packing: backbone from the contacts at the protocol's stop,
/// jamming point solved from there (as analyze() does). moves() == 0 if the solve fails.
BreakableNetwork breakable_network(const Potential& pot, const Packing& packing);

/// Every contact-breaking move of a packing: the isostatic (sub)networks and, per move,
/// which network and which of its contacts opens (see above). An isostatic packing has
/// one network and 2N' − 1 moves; a hyperstatic one (excess ≤ max_excess) one network per
/// dropped set that has a move, and one move per distinct edge of its vertex.
struct BreakMoves {
  std::vector<BreakableNetwork> networks;
  std::vector<std::pair<int, int>> moves;  ///< (network, contact), in a fixed order
};
BreakMoves break_moves(const Potential& pot, const Packing& packing, int max_excess = 3);

enum class BreakEnd : std::int8_t {
  GapClosed = 0,  ///< a pair image that is not a contact closed
  Travel = 1,     ///< max_travel reached first
  Fold = 2,       ///< the corrector failed (the path does not continue), or the cell collapsed (φ > 0.95)
};
const char* to_string(BreakEnd e);

/// Where the floppy mode of a network with contact `contact` opened leads.
struct BreakPath {
  BreakEnd end = BreakEnd::Fold;
  Cell cell;                 ///< at the end point
  Vec x;                     ///< every disk at the end point (backbone on the path, rattlers affine)
  double phi = 0;            ///< φ at the end point
  double opened_gap = 0;     ///< s at the end point: r_c − σ_c of the opened contact (σ_s)
  Contact closed;            ///< the pair image that closed (GapClosed), offsets absolute
  double max_residual = 0;   ///< max |r_k − σ_k| of the kept contacts at the end point
  double smallest_gap = 0;   ///< smallest (r − σ)/σ of a non-contact backbone pair image there (≥ −gap_tolerance)
  int steps = 0;
};

/// Follow the floppy mode of `net` with contact index `contact` (into net.point.contacts) opened.
BreakPath follow_floppy_mode(const Potential& pot, const BreakableNetwork& net, int contact,
                             const ContactBreakOptions& opt = {});

/// One contact-breaking move: the path above, then the re-jam and the analysis of its stop.
/// A path that folds at s = 0 (no step could be taken) gives a packing with
/// mechanically_stable false.
Packing break_contact_and_rejam(const Potential& pot, const BreakableNetwork& net, int contact,
                                const ProtocolOptions& protocol, const AnalysisOptions& analysis,
                                const ContactBreakOptions& opt = {});

/// A move with depth 2 (see ContactBreakOptions::depth): the move of break_contact_and_rejam
/// first; then, if the path closed a contact at a vertex V that the re-jam left (it ended
/// at another φ_J than V's, |Δφ| > 1e-9), the network of V — the kept 2N' − 2 contacts and
/// the one that closed, positions and cell of the end point — broken at each of its
/// contacts but the one that closed (that edge leads back), each re-jammed. Why: a state
/// whose every edge ends at an unstable vertex (N = 8, γ = 0: φ_J = 0.6828551689, 11
/// trials in 1.5·10⁶) is no state's single-edge neighbour; it is the neighbour of a vertex
/// that is one (bench/RESULTS.md "Complete catalogs").
std::vector<Packing> break_contact_deep(const Potential& pot, const BreakableNetwork& net, int contact,
                                        const ProtocolOptions& protocol, const AnalysisOptions& analysis,
                                        const ContactBreakOptions& opt = {});

/// The end vertex of a path as a packing, without a re-jam from afar. The rattlers are
/// pushed off the backbone (as before a re-jam), positions and cell scaled to φ(1 + 2·10⁻⁸)
/// (overlaps δ/σ ≈ 10⁻⁸) and analysed; the vertex is accepted only if that network is
/// isostatic with every force positive, no loaded rattler and no force or gap near zero
/// (audit_state) — a stable vertex, a local maximum of φ — and then relaxed into the
/// target window by a local re-jam (jam_from, the reference protocol, first Δφ 10⁻⁷)
/// that must come back to the vertex's φ_J (1e-9) with the same contacts. Otherwise
/// mechanically_stable is false and the move re-jams as before. Why the screen: a
/// compressed vertex is not relaxed and the MS test at fixed L passes any rigid network,
/// so without it unstable and degenerate vertices (negative forces; 87 spurious classes at
/// N = 8) were accepted. What it finds: MS packings whose basin under every protocol is
/// tiny — N = 8, γ = 0: φ_J = 0.7066594583 (1 kick in 504,250, no trial in 1.5·10⁶) is the
/// end vertex of depth-2 moves of other classes (bench/RESULTS.md "Complete catalogs").
Packing vertex_packing(const Potential& pot, const BreakableNetwork& net, const BreakPath& path,
                       const AnalysisOptions& analysis);

/// The network at a path's end vertex: net's contacts but `contact`, plus the one that
/// closed (last), at the end point (forces not solved). Its moves are those of depth 2.
BreakableNetwork end_vertex_network(const BreakableNetwork& net, int contact, const BreakPath& path);

/// A move's result from its path end: vertex_packing if opt.vertex_test and the vertex is
/// an MS packing, else rejam_path_end.
Packing resolve_path_end(const Potential& pot, const BreakableNetwork& net, const BreakPath& path,
                         const ProtocolOptions& protocol, const AnalysisOptions& analysis, const ContactBreakOptions& opt);

/// The re-jam of a path's end (see the header comment): rattlers pushed off, decompressed
/// by opt.decompress, jam_from_start, analysed. A path with no step gives a failed packing.
Packing rejam_path_end(const Potential& pot, const BreakableNetwork& net, const BreakPath& path,
                       const ProtocolOptions& protocol, const AnalysisOptions& analysis, const ContactBreakOptions& opt);

/// What identifies a path's end point for de-duplication (sim/explore.hpp: a round's sweep
/// re-jams or tests each end point once): φ there and the sorted shortest-image distances
/// of all N(N−1)/2 disk pairs, rattlers included — invariant under translation, relabelling
/// and the lattice symmetries, so the same vertex reached along different edges (or its
/// symmetry image) has the same key up to the path's rounding (~10⁻¹² σ_s).
struct VertexKey {
  double phi = 0;
  std::vector<double> distances;
  /// Same point: |Δφ| ≤ 1e-10 and every distance within 1e-8 σ_s.
  [[nodiscard]] bool same(const VertexKey& o) const;
};
VertexKey vertex_key(const Potential& pot, const Cell& cell, const Vec& x);

}  // namespace msfam::sim
