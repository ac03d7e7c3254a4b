#pragma once
// The integer-strain transition map (docs/methods.md §5): every MS state of the γ = 0 catalog is
// sheared quasistatically to γ = 1 and the packing reached is identified in the catalog.
//
// Identification (docs/methods.md §10.11). The γ = 1 lattice equals the γ = 0 one (a2 = (L, L) =
// a1 + (0, L)), so the packing reached is the same periodic configuration in the γ = 0
// cell: its positions are re-wrapped there (fractional u → u + v, i.e. "x → x − y" in the
// sheared frame; Cartesian positions are unchanged) and compared by
// same_state (translations, same-size relabeling and rotation by π only — not the 90°
// rotations or mirrors that tell polarizations apart). A cheap first key: |Δφ_J| below
// phi_tolerance. Packings reached that are not in the catalog are appended as new states
// (in start order, so the result does not depend on scheduling) and, if follow_new is set,
// sheared too, round after round, until no new state appears or max_new is reached.
//
// Parallel over (start, repeat) tasks with OpenMP; each task's result depends only on its
// start state and its random stream (seed, start·2^32 + repeat), and the assembly into the
// map is sequential in task order, so the map is identical for any thread count.
#include <cstdint>
#include <functional>
#include <vector>

#include "sim/catalog.hpp"
#include "sim/shear.hpp"

namespace msfam::sim {

struct PathOutcome;

struct TransitionOptions {
  ShearOptions shear;
  int repeats = 1;                 ///< per start (noisy runs; 1 when deterministic)
  int threads = 1;
  bool follow_new = true;          ///< shear states not in the catalog as well
  int max_new = 1000;              ///< stop appending after this many new states
  double phi_tolerance = 1e-9;     ///< first key for the identification
  double position_tolerance = 1e-6;  ///< same_state tolerance per disk (σ_s)
  std::function<void(std::int64_t)> progress;  ///< called with tasks done (any thread)
  /// Round 0 shears the catalog states [start_begin, start_end) (a slice of the map; -1 =
  /// to the end); the new states it finds are followed as usual.
  int start_begin = 0;
  int start_end = -1;
  /// Paths finished by an earlier run (a checkpoint, the slices of a merge): returns the
  /// stored outcome of shearing `start` (state `state`, repeat `repeat`), or nullptr.
  /// A stored path is not sheared again; its state reached is identified anew from its
  /// end configuration, so the result is the one of an uninterrupted run.
  std::function<const PathOutcome*(const Packing& start, int state, int repeat)> finished;
  /// Called (from any thread, the caller serialises) for every path sheared in this call.
  std::function<void(const Packing& start, const PathOutcome&)> path_done;
};

/// The result of shearing one start state by one unit of strain.
struct PathOutcome {
  int start = 0;
  int repeat = 0;
  int dest = -1;                   ///< state reached; −1 if not MS at γ = 1 or not identified
  bool ms_end = false;
  double phi_start = 0, phi_end = 0;
  std::int64_t steps = 0;
  std::int64_t not_ms_steps = 0;   ///< steps that ended in a non-MS state (after recovery)
  std::int64_t recoveries = 0;     ///< steps that needed a nudge
  std::vector<ShearEvent> events;
  EventPathStats work;             ///< event-driven paths: continuation steps, solves, re-jams
  double seconds = 0;
  Cell end_cell;                   ///< the configuration reached (γ = start + 1), before the
  Vec end_x;                       ///< re-wrap into the γ = 0 cell (at_zero_strain)
};

/// A state of the map: a catalog state or one found while shearing.
struct MapState {
  Packing packing;                 ///< at γ = 0 (new states: mapped back from γ = 1)
  StateGeometry geometry;
  int found_from = -1;             ///< new states: the start that first reached it
};

struct TransitionResult {
  int catalog_states = 0;
  std::vector<MapState> states;    ///< catalog states, then new ones
  std::vector<int> dest;           ///< per state: deterministic destination (−1 unknown / noisy)
  std::vector<PathOutcome> paths;  ///< every task, in (start, repeat) order
  struct Count {
    int from, to;
    std::int64_t count;
  };
  std::vector<Count> transitions;  ///< sorted by (from, to)
  [[nodiscard]] int new_states() const { return static_cast<int>(states.size()) - catalog_states; }
  double seconds = 0;
};

/// Map a state reached at integer strain γ back to the γ = 0 cell (same lattice, re-wrap) and
/// analyze it there (MS test, jamming point, fingerprint at γ = 0).
Packing at_zero_strain(const Potential& pot, const ShearState& s, const AnalysisOptions& opt = {});

/// Shear one state from γ = 0 to 1 (unless gamma_max says otherwise) with noise stream
/// `stream` and return the final state alongside the outcome.
PathOutcome shear_to_one(const Potential& pot, const Packing& start, const ShearOptions& opt,
                         ShearState* final_state = nullptr);

TransitionResult transition_map(const Potential& pot, const Catalog& catalog,
                                const TransitionOptions& opt);

}  // namespace msfam::sim
