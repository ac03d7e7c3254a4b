#pragma once
// Audit of an accepted MS packing (docs/methods.md §3, §10.15): how far each of the
// decisions that let it into a catalog is from going the other way.
//
//  * contacts against 2N' − 1: the backbone of a jammed packing at its jamming point has
//    at least as many contacts as its 2N' coordinates plus L less the two translations
//    (docs/methods.md §2). More is hyperstatic (allowed, counted, docs/methods.md §10.4);
//    fewer is hypostatic: the network cannot carry a pressure (no self-stress with
//    J_Lᵀ f = 1), so it is not a jammed packing, whatever the MS test at the protocol's
//    stop said. Rejected.
//  * force balance: the residual of [J_xᵀ; J_Lᵀ] f = [0; 1] at the jamming point (≈ 1e-15
//    for a network that carries the load) and the smallest contact force relative to the
//    mean (a force near 0 is a contact about to open: the state sits at a family end).
//  * smallest gap (r − σ_ij)/σ_ij of the pair images that are not contacts, backbone and
//    rattlers alike, at the jamming point (a gap near 0 is a contact about to close, or
//    one the protocol's stop missed).
//  * load on the rattlers at the protocol's stop: the largest overlap δ of a pair image
//    that involves a rattler, relative to the largest backbone overlap. A rattler that
//    carries load (a disk squeezed between two others, collinear: two contacts, so removed
//    as a rattler) is part of the load path the MS test of the backbone does not see.
//  * MS margin: the smallest counted eigenvalue of the jamming-point stiffness matrix over
//    λ_max (the fingerprint's third, after the two translations) against the MS threshold.
//
// A state is flagged `near` when a margin is within AuditOptions' factors of its
// threshold; flagged states stay in the catalog (they are counted, not dropped).
#include <string>
#include <vector>

#include "sim/packing.hpp"

namespace msfam::sim {

struct AuditOptions {
  double ms_threshold = AnalysisOptions{}.ms_threshold;
  double margin_factor = 10;    ///< MS margin below margin_factor·ms_threshold: near
  double gap_near = 1e-6;       ///< non-contact gap (relative) below this: near
  double force_near = 1e-6;     ///< smallest force / mean force below this: near
  double balance_tolerance = 1e-9;  ///< force-balance residual above this: the network does not carry the load
  double rattler_load_near = 1e-6;  ///< rattler overlap / largest backbone overlap above this: near
};

struct StateAudit {
  int backbone_size = 0;
  int contacts = 0;
  int isostatic = 0;            ///< 2N' − 1
  int excess = 0;               ///< contacts − isostatic (> 0 hyperstatic, < 0 hypostatic)
  double min_gap = 0;           ///< smallest relative gap of a non-contact pair image at the jamming point (+inf if none within 0.5σ)
  double min_force = 0;         ///< smallest contact force / mean contact force
  double balance_residual = 0;  ///< force balance at the jamming point
  double rattler_load = 0;      ///< largest rattler overlap / largest backbone overlap at the stop
  double ms_margin = 0;         ///< smallest counted stiffness eigenvalue / λ_max (jamming point)
  bool hypostatic = false;      ///< excess < 0
  bool unbalanced = false;      ///< balance_residual > balance_tolerance, or a force ≤ 0
  bool near_gap = false, near_force = false, near_ms = false, loaded_rattler = false;
  [[nodiscard]] bool rejected() const { return hypostatic || unbalanced; }
  [[nodiscard]] bool near() const { return near_gap || near_force || near_ms || loaded_rattler; }
  /// "" if accepted, else why not.
  [[nodiscard]] std::string reason() const;
};

/// Audit one MS packing (as analyze() returns it, or as read back from a catalog file:
/// x, cell, x_jam, jam_cell, rattler, contacts, fingerprint are used).
StateAudit audit_state(const Potential& pot, const Packing& p, const AuditOptions& opt = {});

struct AuditSummary {
  int states = 0;
  int isostatic = 0, hyperstatic = 0, hypostatic = 0, unbalanced = 0;
  int near_gap = 0, near_force = 0, near_ms = 0, loaded_rattler = 0;
  int near = 0;                 ///< states with any near flag
  double min_gap = 0, min_force = 0, min_ms_margin = 0, max_rattler_load = 0, max_balance_residual = 0;
  void add(const StateAudit& a);
};

}  // namespace msfam::sim
