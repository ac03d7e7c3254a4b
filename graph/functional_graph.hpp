#pragma once
// Deterministic transition graphs: the integer-strain map i -> dest[i] is a functional
// graph (every state has at most one successor), docs/methods.md §7.
//
// Definitions used throughout graph/ (docs/methods.md §5 "integer-strain transition map", §7):
// - One step of the map is one unit of strain (γ -> γ + 1), so lengths measured in steps
//   are strains in units of the box length.
// - A periodic orbit is a cycle of the functional graph; its period T is the number of
//   distinct states on it.
// - The transient length of a state is the number of steps needed to reach a state that
//   lies on a cycle (0 for a state on a cycle).
// - The basin of an orbit is the set of all states whose trajectory reaches it; the basin
//   INCLUDES the orbit's own states, so basin_size >= period.
// - γ_t^max of an orbit is the longest transient among the states of its basin, in strain
//   units.
// - A state whose trajectory reaches a state with an unknown destination (dest = -1, e.g.
//   a run that failed or left the catalog) is "undetermined": it has no orbit, no
//   transient and belongs to no basin.
//
// Why this representation: a functional graph needs no adjacency structure at all — the
// dest array IS the graph — so cycles, transients and basins are found by one iterative
// walk that visits each state once (O(K) time, O(K) memory, no recursion), which keeps
// 10^6-state maps well under a second (bench/graph, bench/RESULTS.md "Kernels and graphs").
#include <cstdint>
#include <span>
#include <vector>

namespace msfam::graph {

using StateId = std::int64_t;
/// Destination of a state whose successor is not known.
inline constexpr StateId kUnknownState = -1;

/// One periodic orbit of a functional graph.
struct Orbit {
  /// The orbit's states in map order (states[k+1] = dest[states[k]]), rotated so that the
  /// smallest state id comes first.
  std::vector<StateId> states;
  /// Number of states in the basin, orbit states included.
  std::int64_t basin_size = 0;
  /// γ_t^max: longest transient in the basin (strain units).
  std::int64_t transient_max = 0;
  [[nodiscard]] std::int64_t period() const { return static_cast<std::int64_t>(states.size()); }
};

struct FunctionalAnalysis {
  /// Orbits sorted by basin size (largest first), ties by smallest state id.
  std::vector<Orbit> orbits;
  /// Per state: index into `orbits`, or -1 if undetermined.
  std::vector<std::int64_t> orbit_of;
  /// Per state: transient length (0 on a cycle), or -1 if undetermined.
  std::vector<std::int64_t> transient;
  /// Per state: position in orbits[orbit_of[i]].states of the first cycle state its
  /// trajectory reaches (its own position if it is on the cycle); -1 if undetermined.
  /// Used to align trajectories in phase (tree diagram).
  std::vector<std::int64_t> entry_position;
  /// Basins as CSR: the basin of orbit o is basin_states[basin_offsets[o] ..
  /// basin_offsets[o+1]), state ids ascending, orbit states included.
  std::vector<std::int64_t> basin_offsets;
  std::vector<StateId> basin_states;
  /// Number of undetermined states.
  std::int64_t undetermined = 0;

  [[nodiscard]] std::span<const StateId> basin(std::size_t o) const {
    return {basin_states.data() + basin_offsets[o],
            static_cast<std::size_t>(basin_offsets[o + 1] - basin_offsets[o])};
  }
  [[nodiscard]] bool on_cycle(StateId i) const {
    return transient[static_cast<std::size_t>(i)] == 0;
  }
};

/// Cycles, transients and basins of the functional graph i -> dest[i].
/// dest[i] must be in [0, K) or kUnknownState; throws std::invalid_argument naming the
/// first offending entry otherwise. Iterative, O(K) time and memory.
[[nodiscard]] FunctionalAnalysis analyze_functional_graph(std::span<const StateId> dest);

/// The contraction curve: distinct[t] = number of distinct states in f^t(starts), i.e.
/// still visited after t units of strain when every start is followed (t = 0, 1, ...).
/// Trajectories that reach a state with unknown destination drop out of the count.
/// The curve ends at the first t at which every remaining state lies on a cycle (from
/// then on it is constant) or the set is empty, or at max_strain if that is >= 0.
/// Computed from merge times of trajectories, not by iterating the set (which costs
/// Σ_t distinct[t], quadratic in K for deep trees): O(K log K), iterative.
struct ContractionCurve {
  std::vector<std::int64_t> distinct;
  std::int64_t starts = 0;  ///< number of distinct start states
};
[[nodiscard]] ContractionCurve contraction_curve(std::span<const StateId> dest,
                                                 const FunctionalAnalysis& analysis,
                                                 std::span<const StateId> starts,
                                                 std::int64_t max_strain = -1);

}  // namespace msfam::graph
