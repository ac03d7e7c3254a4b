#pragma once
// Stochastic transition graphs (docs/methods.md §7, "Splitting"): the map observed from noisy
// or bifurcating runs, as counts of (from -> to) pairs. The row-normalised counts are a
// Markov chain P_ij = c_ij / Σ_j c_ij on the K states.
//
// Definitions:
// - Strongly connected components (SCCs) of the directed graph with an edge i -> j for
//   every observed pair (c_ij > 0). Computed with Boost.Graph's strong_components (Tarjan)
//   on a compressed_sparse_row_graph. Boost >= 1.74 (Debian 12) runs the underlying
//   depth-first search with an explicit stack unless BOOST_RECURSIVE_DFS is defined, so
//   it is safe at 10^6 states (tests/graph checks a 10^6-state path and cycle).
// - A closed (attractor) class is an SCC with no edge leaving it: once entered, never
//   left. All other states are transient. A state with no observed outgoing transition is
//   a closed class of its own marked `observed = false` (a dead end of the data, not
//   necessarily of the dynamics).
// - period of a closed class: gcd of the lengths of its cycles (1 = aperiodic; a
//   deterministic T-cycle has period T); 0 for an unobserved dead end.
// - absorption(i, c): probability that the chain started at i ends in closed class c.
//   For transient states it solves the absorbing-chain system (I − Q) X = R, Q the
//   transient-to-transient block of P and R_ic = Σ_{j in c} P_ij (Kemeny & Snell,
//   "Finite Markov Chains", §3); 1 for the own class of a closed state, 0 otherwise.
// - expected_steps(i): expected number of steps (units of strain) before the chain
//   started at i enters a closed class, solving (I − Q) τ = 1; 0 on closed classes.
// The sparse LU is UMFPACK (SuiteSparse) through Eigen's UmfPackSupport; one
// factorisation serves every right-hand side.
#include <cstdint>
#include <string>
#include <vector>

#include <boost/graph/compressed_sparse_row_graph.hpp>

#include "graph/functional_graph.hpp"

namespace msfam::graph {

/// Observed transitions, as in /map/transitions of a map file (data/schema/map.md).
/// Repeated (from, to) pairs are summed.
struct TransitionCounts {
  std::int64_t states = 0;  ///< K
  std::vector<StateId> from;
  std::vector<StateId> to;
  std::vector<std::int64_t> count;
};

/// Edge payload of the transition graph.
struct TransitionEdge {
  std::int64_t count = 0;    ///< times from -> to was observed (summed over entries)
  double probability = 0.0;  ///< count / (all observed transitions out of `from`)
};

/// The transition graph (docs/methods.md §7): the K states as vertices, one edge per distinct
/// observed (from, to) pair. A compressed-sparse-row Boost graph: built once from sorted
/// edges, half the memory of an adjacency_list at 10^6 states, and what strong_components
/// needs (vertex list + incidence). A deterministic map is the special case of one edge
/// per known state (counts_from_functional).
using TransitionGraph =
    boost::compressed_sparse_row_graph<boost::directedS, boost::no_property, TransitionEdge>;

/// Builds the graph; validates like analyze_stochastic.
[[nodiscard]] TransitionGraph make_transition_graph(const TransitionCounts& counts);

/// Count 1 for every known i -> dest[i] (how a deterministic run writes its transitions).
[[nodiscard]] TransitionCounts counts_from_functional(std::span<const StateId> dest);

struct ClosedClass {
  std::vector<StateId> states;  ///< ascending
  std::int64_t period = 0;
  bool observed = true;  ///< false: a single state with no observed outgoing transition
};

struct StochasticOptions {
  /// Solve for absorption probabilities and expected steps (needs the UMFPACK solve).
  bool absorption = true;
  /// Refuse the dense K x C absorption matrix above this many entries (memory guard);
  /// the analysis then reports absorption_solved = false with a message. Default 2e8
  /// (1.6 GB of doubles).
  std::int64_t max_absorption_entries = 200'000'000;
};

struct StochasticAnalysis {
  std::int64_t states = 0;
  std::int64_t edges = 0;  ///< distinct observed (from, to) pairs
  /// True if some state has more than one distinct observed destination.
  bool splitting = false;
  std::vector<std::int64_t> component;  ///< SCC id per state, 0 .. components-1
  std::int64_t components = 0;
  /// Closed classes sorted by smallest member.
  std::vector<ClosedClass> classes;
  /// Per state: index into `classes`, -1 if transient.
  std::vector<std::int64_t> class_of;
  /// Row-major K x classes.size() (empty if not solved).
  std::vector<double> absorption;
  /// Per state (empty if not solved).
  std::vector<double> expected_steps;
  bool absorption_solved = false;
  /// Largest |row sum of absorption − 1| and the ∞-norm residual of the linear solve.
  double max_row_sum_error = 0.0;
  double residual = 0.0;
  std::string message;  ///< what was (not) solved and why

  [[nodiscard]] double absorption_at(StateId i, std::size_t c) const {
    return absorption[static_cast<std::size_t>(i) * classes.size() + c];
  }
  [[nodiscard]] std::int64_t transient_states() const;
};

/// Validates the counts (same lengths, states in [0, K), counts >= 0; zero counts are
/// ignored — throws
/// std::invalid_argument naming the first bad entry) and analyses them.
[[nodiscard]] StochasticAnalysis analyze_stochastic(const TransitionCounts& counts,
                                                    const StochasticOptions& options = {});

}  // namespace msfam::graph
