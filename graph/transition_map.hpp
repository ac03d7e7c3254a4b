#pragma once
// The integer-strain transition map as stored by `msfam transitions`
// (data/schema/map.md): the deterministic map /map/dest, φ_J per state, and the observed
// (from, to, count) transitions of noisy or repeated runs. Input of `msfam orbits`; read
// and written by io/map_file.hpp (the owner of the map format).
#include <cstdint>
#include <string>
#include <vector>

#include "graph/functional_graph.hpp"
#include "graph/stochastic_map.hpp"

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
  /// Throws std::invalid_argument with a one-line message naming the first inconsistency
  /// (sizes, dest or transition states out of range, negative counts, catalog_states > K).
  void validate(const std::string& where = "map") const;
};

}  // namespace msfam::graph
