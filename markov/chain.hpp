#pragma once
// Markov chains from simulated transitions.
//
// Input: observed (from, to, count) pairs on K states — the `/map/transitions` datasets of
// `msfam transitions` (data/schema/map.md). The chain is the row-stochastic matrix
//     P_ij = c_ij / Σ_j c_ij            (maximum-likelihood estimate from the counts).
// A state with no observed outgoing transition gets P_ii = 1 and is flagged unobserved: a
// dead end of the data, kept so that probability is conserved (the alternative, dropping
// the state, would make the rows that lead to it sub-stochastic).
//
// Stationary distribution π (π P = π, Σ π = 1). A chain from noisy shear runs is in general
// *reducible*: a deterministic map has one closed class per periodic orbit. π is then not
// unique, so we define it as the Cesàro limit from a start distribution p0 (uniform unless
// given): π = Σ_c a_c π_c over the closed classes c (strongly connected components with no
// edge leaving them), where
//  - π_c is the unique stationary distribution of P restricted to c: solve
//    (P_c^T − I) x = 0 with one equation replaced by the normalisation x_r = 1, a sparse
//    LU solve by UMFPACK (SuiteSparse, through Eigen's UmfPackSupport), then rescale to
//    Σ x = 1 (the normalisation Σ x = 1 as the replaced equation would be a dense row,
//    which wrecks the fill-in of the LU — see chain.cpp);
//  - a_c = p0(c) + Σ_{i transient} z_i R_ic, the probability of ending in c, with
//    R_ic = Σ_{j∈c} P_ij and z the expected visits to transient states,
//    (I − Q)^T z = p0|_transient, Q the transient block (Kemeny & Snell, "Finite Markov
//    Chains", §3.2; one extra sparse LU solve for all classes together).
// Transient states get weight exactly 0. For an irreducible chain this is the plain
// normalised solve of the issue.
//
// Check: power iteration p ← p P from p0 — of the lazy chain p ← ½(p + p P) when some
// closed class has no self-loop and may be periodic. The lazy chain has the same stationary
// distributions and no periodicity, so it converges to the same π even when a closed class
// is a deterministic cycle (where p P^n itself would oscillate). Power iteration needs
// ~ (mixing time)·ln(1/tol) sparse products: fast on well-mixed chains, slow on local ones
// (diffusive mixing), the opposite of the direct solve's cost (LU fill-in), so the two
// are complementary checks rather than rivals.
//
// The matrix is stored twice: P row-major and Pᵀ row-major, so that the step p ← p P is a
// row-major sparse matrix-vector product Pᵀ p, one independent dot product per row
// (deterministic for any thread count).
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace msfam::markov {

using SparseRM = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

struct Chain {
  std::int64_t states = 0;
  SparseRM P;                          ///< row-stochastic, P(i, j) = Prob(i → j)
  SparseRM Pt;                         ///< Pᵀ, row-major
  std::vector<std::uint8_t> observed;  ///< 1 if state i has observed outgoing transitions
  std::int64_t observations = 0;       ///< Σ counts
};

/// Build the chain; K = states (0 → 1 + largest index seen). Throws std::invalid_argument
/// for mismatched lengths, indices outside [0, K) or negative counts.
[[nodiscard]] Chain chain_from_counts(std::int64_t states, const std::vector<std::int64_t>& from,
                                      const std::vector<std::int64_t>& to,
                                      const std::vector<std::int64_t>& count);
/// Build a chain directly from a row-stochastic matrix (rows must sum to 1 within 1e-12).
[[nodiscard]] Chain chain_from_matrix(SparseRM P);

/// One master-equation step of the chain: returns p P.
[[nodiscard]] Eigen::VectorXd chain_step(const Chain& c, const Eigen::VectorXd& p);
/// The same into q (resized), on `threads` threads when the chain has ≥ 2·10^5 non-zeros.
/// Each entry is one row's dot product in a fixed order: identical for any thread count.
void chain_step(const Chain& c, const Eigen::VectorXd& p, Eigen::VectorXd& q, int threads);

struct ChainClasses {
  std::vector<int> component;   ///< SCC id of each state
  std::vector<int> closed_id;   ///< closed-class index of each state, −1 if transient
  int closed_classes = 0;
  std::int64_t transient = 0;
};
/// Strongly connected components (iterative Tarjan, no recursion) and closed classes.
[[nodiscard]] ChainClasses chain_classes(const Chain& c);

struct StationaryResult {
  Eigen::VectorXd pi;
  std::string method;            ///< "umfpack" or "power"
  double residual = 0;           ///< ‖π P − π‖_1
  std::int64_t iterations = 0;   ///< power iteration only
  bool converged = true;
  bool lazy = false;             ///< power iteration used ½(I + P)
  int closed_classes = 0;
  std::int64_t transient = 0;
  double seconds = 0;
};

/// The LU factors of a closed class would exceed the memory limit (UMFPACK's symbolic
/// estimate). Random chains with long-range transitions are expanders whose LU fills in
/// almost completely (a 10^4-state one needs ~1 GB and a minute); such chains are solved
/// by power iteration instead.
struct DirectSolveTooLarge : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Direct solve (UMFPACK). p0 empty = uniform start. Throws DirectSolveTooLarge when
/// UMFPACK's estimate of the numeric factorisation exceeds max_lu_bytes.
[[nodiscard]] StationaryResult stationary_direct(const Chain& c, const Eigen::VectorXd& p0 = {},
                                                 double max_lu_bytes = 2e9);
/// Lazy power iteration until ‖p_{n+1} − p_n‖_1 < tol or max_iter.
[[nodiscard]] StationaryResult stationary_power(const Chain& c, double tol = 1e-14,
                                                std::int64_t max_iter = 1000000,
                                                const Eigen::VectorXd& p0 = {}, int threads = 1);

/// Number of states with π_i > threshold.
[[nodiscard]] std::int64_t significant_states(const Eigen::VectorXd& pi, double threshold);

/// A random sparse irreducible, aperiodic chain for tests and benchmarks: state i goes to
/// i+1 (mod K), stays with some probability, and jumps to `extra` states drawn uniformly
/// from i−window … i+window (mod K; window = 0: from all states); weights are
/// uniform(0.1, 1) from stream (seed, i), rows normalised. A finite window mimics the
/// locality of physical transition maps (moves between similar packings) and keeps the LU
/// fill-in of the direct solve O(K·window); window = 0 is an expander (dense LU fill).
[[nodiscard]] Chain random_chain(std::int64_t states, int extra, std::uint64_t seed,
                                 std::int64_t window = 0);

}  // namespace msfam::markov
