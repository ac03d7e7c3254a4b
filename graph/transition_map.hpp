#pragma once
// The integer-strain transition map as stored by `msfam transitions`
// (data/schema/map.md): the deterministic map /map/dest, φ_J per state, and the observed
// (from, to, count) transitions of noisy or repeated runs. Input of `msfam orbits`.
#include <cstdint>
#include <string>
#include <vector>

#include "graph/functional_graph.hpp"
#include "graph/stochastic_map.hpp"

namespace msfam::io {
class H5Writer;
}

namespace msfam::graph {

struct TransitionMap {
  std::int64_t n = 0;               ///< particles (root attribute `n`)
  std::int64_t catalog_states = 0;  ///< states 0 .. catalog_states-1 come from the catalog
  std::int64_t repeats = 1;         ///< repeats per start (1 = deterministic run)
  std::vector<StateId> dest;        ///< [K], -1 = unknown
  std::vector<double> phi_j;        ///< [K]
  TransitionCounts transitions;     ///< may be empty (E = 0)

  [[nodiscard]] std::int64_t states() const { return static_cast<std::int64_t>(dest.size()); }
  /// The start states of the shearing runs: the catalog's states.
  [[nodiscard]] std::vector<StateId> starts() const;
  /// Throws std::runtime_error with a one-line message naming the first inconsistency
  /// (sizes, dest or transition states out of range, negative counts, catalog_states > K).
  void validate(const std::string& where = "map") const;
};

/// Reads and validates a map file; errors (missing file, missing dataset or attribute,
/// inconsistent sizes, out-of-range states) are std::runtime_error with one line that
/// names the file. Attributes n, states, catalog_states, repeats are required. /map/transitions is optional (read as empty if absent).
/// A slice of a map (provenance parameters state_begin, state_end not the whole catalog) is refused.
[[nodiscard]] TransitionMap read_transition_map(const std::string& path);

/// Writes the datasets and the attributes n, states, catalog_states, repeats of
/// data/schema/map.md (not the provenance attributes, which the caller adds).
void write_transition_map(io::H5Writer& out, const TransitionMap& map);

}  // namespace msfam::graph
