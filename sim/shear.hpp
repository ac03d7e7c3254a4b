#pragma once
// Quasistatic shear at zero pressure (docs/methods.md §5): strain steps, MS recovery, contact
// networks and family-switch events (jumps and kinks).
//
// One strain step of size h from a state (cell {L, γ}, positions x):
//   1. affine shift x_i → x_i + h·y_i with γ → γ + h (positions and lattice move together,
//      so a contact's image offsets (m, n) are unchanged by the step);
//   2. re-jam from that state to zero pressure (the window 1e-16 < V/N < 2e-16), then
//      analyze (MS test, exact φ_J). While the contact network survives the step, the
//      re-jam is a continuation: Newton solve of the network's jamming point at the new
//      strain, then compression into the window (the packing every protocol reaches, to
//      ~1e-15 in φ_J, at a fraction of the cost). When it does not survive (forces turn
//      negative, a gap closes, the result is not MS or has another network) the chosen
//      protocol re-jams from the affinely shifted state (jam_from); that is where the
//      protocol can matter (docs/methods.md §2). continuation = false re-jams with the protocol always;
//   3. if the result is not MS (docs/methods.md §10.9), nudge along the softest non-translation mode
//      of the backbone's dynamical matrix (±nudge, then ±2·nudge, …) and re-jam. A state
//      that stays non-MS (e.g. the straight chain of large disks) is kept and marked: it is
//      real and passes with further strain, so the next step simply starts from it.
//
// Contact networks. Along one trajectory particles keep their labels, so a network is the
// sorted list of backbone contacts (i, j, m, n) with offsets in the *unwrapped* gauge:
// positions are stored wrapped into the cell together with integer lattice counters w_i
// (unwrapped X_i = x_i + w_i,m a1 + w_i,n a2), and a contact seen at image offset (m, n)
// of the wrapped positions has unwrapped offset (m + w_i,m − w_j,m, n + w_i,n − w_j,n).
// That list changes exactly when a contact is made or broken, never by wrapping. For
// comparisons *across* trajectories (families, periods) each record also carries a
// label-invariant key: the hash of the exact canonical form of the backbone network with
// image offsets (sim/network_key.hpp: nauty labelling, particle size as colour, gauge of
// the offsets fixed, rotation by π identified). Equal networks up to relabeling of
// same-size disks, translation and −I have equal keys; the certificate itself is a
// complete invariant, the stored 64-bit hash of it collides with probability ~2^-64 per
// pair. Offsets are expressed in the lattice basis of the reduced strain γ − round(γ) (halves up), so
// the same network at γ and γ + 1 has the same key. Event detection never uses the key.
//
// Events. Within a step the current network is carried by continuation as far as it goes;
// where it ends (a force reaches zero, a gap closes, stability is lost) the end strain is
// bisected on the predicate "the continuation to this strain succeeds with the same
// network" down to event_resolution (Newton solves only), the protocol re-jams once from
// the last state on the old network across the bracket, and the new network is carried on.
// Several changes inside one step are found one after another. If the protocol returns
// the old network (the continuation failed for a numerical reason) the step is finished
// by the protocol and a further change gets a whole-step bracket (`refined` = false); so
// do noisy steps and continuation = false without refine_events. With continuation =
// false and refine_events, a change is bisected with protocol re-jams from the step's
// start. Classification over the bracket [γ_lo, γ_hi] (docs/methods.md §10.10):
//   * jump: the largest non-affine displacement of particles that are in the backbone on
//     both sides (rattlers excluded; affine part and dilation removed by comparing
//     fractional coordinates, mean translation removed) exceeds max(jump_displacement,
//     20·(γ_hi − γ_lo)). A smooth change moves ~(γ_hi − γ_lo) ≲ 1e-6; jumps move
//     0.01 … 1 σ_s.
//   * kink: no finite displacement, exactly one contact lost and one gained.
//   * continuous: no finite displacement but another change (a contact only lost or only
//     gained, e.g. a hyperstatic junction at γ = 0 losing its extra contact, or a rattler
//     joining the backbone).
// A jump must raise φ_J (docs/methods.md §5). It is checked on refined brackets without noise, and a
// jump that lowers φ_J is flagged (`phi_violation`), never altered. Like is compared with
// like: φ_after (the new network at γ_hi) against the *old* network's φ_J at the same
// strain γ_hi, from the constraint solve of the old network continued across the bracket
// (its forces may have turned negative there; the Newton solve does not care). Comparing
// with φ_before at γ_lo instead flags, on a branch falling with slope s < 0, every jump
// smaller than |s|·(γ_hi − γ_lo) (N = 20 run 4: 9 of 10 flags, bench/notes/2026-12-lab-notebook.md "## shear").
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "sim/branch.hpp"
#include "sim/packing.hpp"
#include "sim/rng.hpp"

namespace msfam::sim {

struct ShearOptions {
  double dgamma = 1e-3;            ///< strain step δγ
  ProtocolOptions protocol;        ///< re-jam protocol (for_protocol: first fast step 1e-5)
  AnalysisOptions analysis;        ///< MS threshold
  double event_resolution = 1e-6;  ///< bisection stops at γ_hi − γ_lo ≤ this
  bool refine_events = true;       ///< bisection on; off: events bracketed by the step only
  int max_events_per_step = 16;
  double jump_displacement = 1e-3; ///< σ_s; non-affine backbone displacement of a jump
  double phi_jump_tolerance = 1e-12; ///< a jump with φ_after < φ_before − this is a violation
  /// Try network continuation first (Newton solve of the current contact network at the
  /// new strain, then the protocol's window placement); the protocol re-jams only when
  /// the network does not survive the step. Off: the protocol re-jams every step.
  bool continuation = true;
  int rejam_budget = 60;           ///< fast protocol: minimizations per re-jam attempt
  int lm_max_iterations = 300;     ///< per LM minimization in a re-jam (stalls, not slow convergence, exceed it)
  /// When a continued network fails to be placed in the window and a rattler, carried
  /// affinely, overlaps its cage at φ_J: push only the overlapping rattlers out
  /// (replace_rattlers) and place again.
  bool rattler_replacement = true;
  int max_recoveries = 6;          ///< nudge + re-jam attempts when a re-jam is not MS
  double nudge = 1e-4;             ///< σ_s, largest particle displacement of a nudge
  double noise = 0;                ///< σ_s, Gaussian displacement after each step (0 = none)
  std::uint64_t seed = 1;          ///< noise stream (seed, stream), sim/rng.hpp
  std::uint64_t stream = 0;
  /// Event-driven shear (shear_by_events, docs/methods.md §5.1) for whole paths without
  /// noise: each network is followed exactly between events, kinks pivot without a re-jam,
  /// and only jumps are re-jammed by the protocol. Off: fixed strain steps of dgamma.
  bool event_driven = true;
  BranchOptions branch;            ///< steps and event location of the continuation
  /// A jump is re-jammed by the protocol from the old network's window state at the event,
  /// strained affinely by this much (a fixed, documented part of the protocol: the state
  /// the protocol starts from does not depend on the step or the event tolerance).
  double jump_offset = 1e-6;
  /// A network that a pivot starts is checked this far past its event (all its margins
  /// positive there); well above event_tolerance, well below any strain between events.
  double settle = 1e-10;

  /// Defaults for a protocol by name ("reference" or "fast"); throws std::invalid_argument.
  static ShearOptions for_protocol(const std::string& name);
  [[nodiscard]] std::string validate() const;
};

/// A backbone contact with image offsets in the unwrapped gauge of a trajectory.
struct LabeledContact {
  int i = 0, j = 0, m = 0, n = 0;
  friend bool operator==(const LabeledContact&, const LabeledContact&) = default;
  friend auto operator<=>(const LabeledContact&, const LabeledContact&) = default;
};
using Network = std::vector<LabeledContact>;  ///< sorted

/// How a state was re-jammed: network continuation, the chosen protocol, or (when the
/// fast protocol ran out of its budget, or a CG/FIRE re-jam failed) the reference
/// protocol's φ bisection with LM.
enum class Rejam : std::int8_t { None = 0, Continuation = 1, Protocol = 2, Fallback = 3 };

/// One configuration on a shear path.
struct ShearState {
  std::int64_t step = 0;
  Cell cell;                     ///< cell.gamma is the strain of this state
  Vec x;                         ///< protocol's final positions, wrapped into the cell
  std::vector<std::int64_t> wrap;  ///< 2N lattice counters (w_m, w_n) per particle
  // derived (recomputed from cell, x, wrap by evaluate())
  Packing packing;               ///< analysis (MS flag, φ_J, rattlers)
  Network network;               ///< backbone contacts, unwrapped gauge
  int recoveries = 0;            ///< nudges needed to reach MS (or tried, if not MS)
  Rejam rejam = Rejam::None;
  [[nodiscard]] bool ms() const { return packing.mechanically_stable; }
  /// φ_J when MS, else the protocol's φ (NaN if the re-jam failed).
  [[nodiscard]] double phi() const;
};

/// Per-step record of a trajectory.
struct ShearRecord {
  std::int64_t step = 0;
  double gamma = 0;
  double phi_j = 0;            ///< ShearState::phi()
  double phi_protocol = 0;
  bool ms = false;
  int recoveries = 0;
  Rejam rejam = Rejam::None;
  int backbone_size = 0;
  int n_contacts = 0;
  std::uint64_t network_key = 0; ///< hash of the canonical network form (network_key)
  double max_nonaffine = 0;    ///< largest non-affine backbone displacement in this step (σ_s)
};

enum class EventType { Jump = 0, Kink = 1, Continuous = 2 };
const char* to_string(EventType t);

struct ShearEvent {
  std::int64_t step = 0;       ///< the step (k → k+1 has step k+1) inside which it happened
  double gamma_lo = 0, gamma_hi = 0;  ///< refined bracket: old network at lo, new at hi
  [[nodiscard]] double gamma() const { return 0.5 * (gamma_lo + gamma_hi); }
  EventType type = EventType::Kink;
  double phi_before = 0, phi_after = 0;
  double displacement = 0;     ///< largest non-affine backbone displacement across the bracket
  Network lost, gained;
  bool phi_violation = false;  ///< a jump that lowered φ_J (docs/methods.md §5 says it cannot)
  /// φ_J of the old network at gamma_hi (the reference of the φ check; see jump_lowers_phi),
  /// NaN where the check was not made (not a refined jump, noise) or no reference was found.
  double phi_old_branch = std::numeric_limits<double>::quiet_NaN();
  bool ms_before = true, ms_after = true;
  int probes = 0;              ///< continuations spent on the bisection
  bool refined = false;        ///< bracket from the bisection (else: a protocol sub-step)
  /// The new state came from a protocol re-jam (a jump, or an event the continuation could
  /// not resolve); false for events the event-driven shear resolved by continuation itself
  /// (kinks, contacts lost by a network that stays jammed). The fixed-step shear marks
  /// every event re-jammed.
  bool rejammed = true;
  BranchEnd cause = BranchEnd::Reached;  ///< event-driven shear: what ended the old branch
};

/// Work of an event-driven path (shear_by_events).
struct EventPathStats {
  std::int64_t branch_points = 0;  ///< accepted continuation steps
  std::int64_t corrections = 0;    ///< Newton solves of networks (event location included)
  std::int64_t pivots = 0;         ///< events resolved by the continuation (no re-jam)
  std::int64_t rejams = 0;         ///< events re-jammed by the protocol
  std::int64_t cage_rejams = 0;    ///< of them, where a rattler's cage closed on it
  std::int64_t ambiguous = 0;      ///< pivots with more than one admissible network
  std::int64_t landing_junctions = 0;  ///< states whose jamming point touches a pair more (pivoted)
  std::int64_t stepping = 0;       ///< fixed protocol steps (non-MS states, failed starts)
  // why the fixed steps were taken (each counts the fallbacks, not the steps)
  std::int64_t fallback_no_branch = 0;  ///< the state is not MS or its network cannot start
  std::int64_t fallback_stuck = 0;      ///< a branch started from a state folds at once
  std::int64_t fallback_rattler = 0;    ///< a second cage closing within dgamma of one just re-jammed
  std::int64_t fallback_burst = 0;      ///< more than 8 events within one dgamma
  EventPathStats& operator+=(const EventPathStats& o) {
    branch_points += o.branch_points;
    corrections += o.corrections;
    pivots += o.pivots;
    rejams += o.rejams;
    cage_rejams += o.cage_rejams;
    ambiguous += o.ambiguous;
    landing_junctions += o.landing_junctions;
    stepping += o.stepping;
    fallback_no_branch += o.fallback_no_branch;
    fallback_stuck += o.fallback_stuck;
    fallback_rattler += o.fallback_rattler;
    fallback_burst += o.fallback_burst;
    return *this;
  }
};

/// The φ check of a jump: the old branch's φ_J at gamma_hi is, in order of preference,
/// phi_old_at_hi (the old network's constraint solve at gamma_hi), or the linear
/// extrapolation phi_before + slope·(gamma_hi − gamma_lo) (slope dφ_J/dγ of the old branch
/// at gamma_lo), or phi_before itself (neither available). The jump lowers φ_J iff
/// phi_after < that − tolerance. Returns the reference used (NaN only if phi_before is).
double old_branch_phi(double gamma_lo, double gamma_hi, double phi_before, double phi_old_at_hi,
                      double slope);
bool jump_lowers_phi(double phi_after, double old_branch_phi_at_hi, double tolerance);

/// Label-invariant key of a backbone network at strain gamma: the 64-bit hash of
/// canonical_network_key (sim/network_key.hpp) with offsets in the basis of the reduced
/// strain γ − round(γ) (see the header comment).
std::uint64_t network_key(const Network& net, const std::vector<double>& diameter, double gamma);

/// Build a state from a packing (e.g. a catalog entry's protocol state): wrap counters 0.
ShearState initial_state(const Potential& pot, const Cell& cell, const Vec& x,
                         const ShearOptions& opt);

/// Recompute the derived fields (analysis, network) of a state from cell, x and wrap.
void evaluate(const Potential& pot, ShearState& s, const ShearOptions& opt);

/// One strain step of size h from `from`: affine shift, re-jam, MS check and recovery.
/// The result's step is from.step + 1 unless told otherwise.
ShearState strain_step(const Potential& pot, const ShearState& from, double h,
                       const ShearOptions& opt);

/// Re-place the rattlers that overlap a neighbour at positions x (rattler[i] = 1 for a
/// rattler; the backbone and the other rattlers stay fixed): gradient steps of their
/// harmonic overlap energy until no overlap is left. Accepted (true, x changed) only if
/// every moved rattler stays in its cage: it moved by at most max_move_factor × its initial
/// overlap, and its neighbours within gap cage_margin (σ_s; every image counted) are the
/// same before and after. False (x partly changed: discard it) if no rattler overlaps, the
/// overlap does not go, or a rattler would leave its cage.
bool replace_rattlers(const Disks& d, const Cell& cell, Vec& x, const std::vector<std::uint8_t>& rattler,
                      double max_move_factor = 2.0, double cage_margin = 0.25);

/// Largest non-affine displacement of particles in the backbone of both states (σ_s),
/// mean translation removed.
double nonaffine_displacement(const ShearState& a, const ShearState& b);

/// Record of a state (max_nonaffine filled by the caller).
ShearRecord make_record(const ShearState& s);

/// Event-driven quasistatic shear of `start` (an MS state or not) to strain gamma_end
/// (docs/methods.md §5.1): the network is followed by continuation (sim/branch.hpp) from
/// event to event; an event where a contact closes is resolved by the pivot of the enlarged
/// network (a kink), one where a contact opens and the rest stays jammed by dropping it,
/// and every other end (the network unjams, folds or loses rigidity, a rattler is caged)
/// by a protocol re-jam from the old network's window state at the event, strained by
/// jump_offset. States that are not MS advance by protocol steps of dgamma until one is.
/// Events are appended to `events`; the returned state is at gamma_end exactly.
ShearState shear_by_events(const Potential& pot, const ShearState& start, double gamma_end,
                           const ShearOptions& opt, std::vector<ShearEvent>& events,
                           EventPathStats* stats = nullptr);

/// A whole shear path: its records, events, stored frames and its current state. Its
/// evolution depends only on `current` and the step count, so a path restored from a
/// file continues exactly as the uninterrupted run would (the noise stream is
/// re-positioned by skipping the draws of the steps already taken: 2N per step).
struct ShearPath {
  double gamma0 = 0;               ///< strain of step 0
  std::int64_t total_steps = 0;    ///< steps to take in all
  double gamma_end = 0;            ///< strain of the last step (exactly)
  int frame_stride = 0;            ///< store positions every this many steps (0 = never)
  ShearState current;
  std::vector<ShearRecord> records;
  std::vector<ShearEvent> events;
  struct Frame {
    std::int64_t step;
    Cell cell;
    Vec x;  ///< wrapped
  };
  std::vector<Frame> frames;
  [[nodiscard]] bool done() const { return current.step >= total_steps; }
  /// Strain of step k: γ0 + k·δγ, and exactly gamma_end at the last step.
  [[nodiscard]] double gamma_at(std::int64_t k, double dgamma) const;
};

/// Start a path from a state: records step 0 (and frame 0 if frame_stride > 0).
ShearPath start_path(ShearState s0, double gamma_max, int frame_stride, const ShearOptions& opt);

/// Advance the path by up to max_steps steps (all remaining if max_steps < 0).
void advance_path(const Potential& pot, ShearPath& path, std::int64_t max_steps,
                  const ShearOptions& opt);

}  // namespace msfam::sim
