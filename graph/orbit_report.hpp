#pragma once
// The report of `msfam orbits` (docs/methods.md §7): periodic orbits with γ_t^max, period T, mean φ_J
// and basins of the deterministic map; the contraction curve; and, when the map has
// splitting (or on request), SCCs, closed classes and absorption probabilities of the
// stochastic map. Lives in graph/ so it is tested without the CLI; tools/cmd_orbits.cpp
// only parses options and prints. File layout: data/schema/orbits.md.
#include <cstdint>
#include <string>
#include <vector>

#include "graph/functional_graph.hpp"
#include "graph/stochastic_map.hpp"
#include "graph/transition_map.hpp"

namespace msfam::graph {

enum class ClassesMode {
  automatic,  ///< stochastic analysis iff /map/transitions shows splitting or repeats > 1
  always,
  never,
};

struct OrbitReportOptions {
  ClassesMode classes = ClassesMode::automatic;
  /// Contraction curve length; -1 = until every start has reached its orbit.
  std::int64_t contraction_max_strain = -1;
  StochasticOptions stochastic{};
};

struct OrbitReport {
  std::int64_t n = 0;
  std::int64_t states = 0;
  std::int64_t catalog_states = 0;
  std::int64_t repeats = 1;
  std::vector<StateId> dest;
  std::vector<double> phi_j;

  FunctionalAnalysis functional;
  /// Per orbit: mean φ_J over the orbit's states (not over the basin).
  std::vector<double> orbit_mean_phi_j;
  /// Per orbit: how many start (catalog) states its basin holds.
  std::vector<std::int64_t> orbit_basin_starts;
  /// Per orbit: mean transient over its basin (orbit states, with transient 0, included).
  std::vector<double> orbit_mean_transient;
  ContractionCurve contraction;

  bool has_classes = false;
  StochasticAnalysis stochastic;
  /// Per closed class: mean φ_J over its states; and the probability that a start drawn
  /// uniformly from the catalog states ends in it (mean of absorption over starts).
  std::vector<double> class_mean_phi_j;
  std::vector<double> class_start_probability;

  double seconds = 0.0;  ///< wall time of the analysis
};

/// Analyses a validated map (throws what the analyses throw on inconsistent input).
[[nodiscard]] OrbitReport make_orbit_report(const TransitionMap& map,
                                            const OrbitReportOptions& options = {});

/// The human-readable orbit table, basin report, contraction curve and classes.
[[nodiscard]] std::string report_table(const OrbitReport& report);

}  // namespace msfam::graph
