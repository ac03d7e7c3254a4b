#pragma once
// Exact jamming point of a contact network (docs/methods.md §2 "Exact jamming point").
//
// Unknowns: the 2N' backbone coordinates and the cell side L (the one scale; γ fixed).
// Constraints, one per backbone contact c = (i, j, m, n):
//   r_c(x, L) = |x_j − x_i + L·(m + nγ, n)| − σ_ij = 0.
// An isostatic backbone has 2N' − 1 contacts: as many as the unknowns less the two
// translations. Hyperstatic ones (docs/methods.md §10.4: some N = 4 packings have 9 contacts on 4
// particles) make the system overdetermined but consistent, so we solve it as least
// squares by Gauss–Newton with minimum-norm steps (complete orthogonal decomposition),
// which also absorbs the translation null space. φ_J = area/L² follows to ~1e-15.
//
// Contact forces from force balance: J_xᵀ f = 0 on every backbone particle, normalised
// by the conjugate of L, J_Lᵀ f = 1 (f_c > 0 repulsive). Isostatic networks give a
// unique f; all components must be positive for a stable jammed packing.
#include <string>
#include <vector>

#include <Eigen/Cholesky>

#include "sim/stability.hpp"

namespace msfam::sim {

struct JammingPoint {
  bool converged = false;
  std::string failure;           ///< why not, if !converged
  Cell cell;                     ///< cell at the jamming point (γ unchanged)
  double phi_j = 0;
  Vec x;                         ///< backbone at the jamming point; rattlers as given
  std::vector<Contact> contacts; ///< backbone contacts re-evaluated at the solution (r = σ)
  std::vector<double> forces;    ///< normalised contact forces, one per contact
  bool forces_positive = false;
  double balance_residual = 0;   ///< largest component of [J_xᵀ; J_Lᵀ] f − [0; 1] (≈ 1e-15 when the network carries the load)
  double max_residual = 0;       ///< max |r_c − σ_c| at the solution
  int iterations = 0;
  Vec tangent;                   ///< jamming_point_tangent at the solution, if asked for (with_tangent)
};

/// Constraint residuals r_c = |x_j − x_i + L·(m + nγ, n)| − σ_c of network b at (x, cell)
/// (one per contact) and, if J is not null, their Jacobian: rows contacts, columns the 2N'
/// backbone coordinates (backbone index order, idx = b.index()), then L.
void network_residuals(const Disks& disks, const Cell& cell, const Vec& x, const Backbone& b,
                       const std::vector<int>& idx, Vec& r, Mat* J);

/// Minimum-norm least-squares solution z of A z ≈ rhs. When A has full rank that is
/// z = Aᵀ(AAᵀ)⁻¹ rhs (A wide: the Newton step, rows = contacts, every isostatic network)
/// or z = (AᵀA)⁻¹Aᵀ rhs (A tall: the force balance), from a Cholesky of the small Gram
/// matrix. Hyperstatic or degenerate networks make it singular or ill-conditioned
/// (Cholesky pivot ratio below 1e-7, i.e. a condition number above 1e14): then the
/// complete orthogonal decomposition of A. Both give the same z where both apply.
Vec min_norm_solve(const Mat& A, const Vec& rhs);

/// Both minimum-norm solves with one Jacobian J (rows = contacts) from one Cholesky of its
/// Gram matrix J Jᵀ, which they share: the wide system J z = rhs (a Newton step, a
/// tangent), z = Jᵀ(J Jᵀ)⁻¹ rhs, and the tall one Jᵀ f = rhs (an isostatic force
/// balance), f = (J Jᵀ)⁻¹ J rhs. The same rule as min_norm_solve: an ill-conditioned Gram
/// matrix (pivot ratio below 1e-7) falls back to min_norm_solve. J must outlive it.
class GramSolver {
 public:
  /// Gram matrix formed by Eigen's product J·Jᵀ.
  explicit GramSolver(const Mat& J);
  /// Gram matrix given by the caller (e.g. formed coefficient by coefficient).
  GramSolver(const Mat& J, const Mat& gram);
  [[nodiscard]] Vec wide(const Vec& rhs) const;
  [[nodiscard]] Vec tall(const Vec& rhs) const;

 private:
  const Mat* J_;
  Eigen::LLT<Mat> llt_;
  bool full_rank_ = false;
};

/// Solve from a nearby state (x, cell) whose backbone is `b` (e.g. a packing just above
/// jamming). tolerance: stop when max |r_c − σ_c| ≤ tolerance (σ_s units). with_tangent:
/// also the tangent along γ (jamming_point_tangent), from the same factorisation as the
/// forces (the Cholesky of J Jᵀ at the solution serves both).
inline constexpr double kJammingPointTolerance = 4e-16;
inline constexpr int kJammingPointIterations = 50;
JammingPoint solve_jamming_point(const Disks& disks, const Cell& cell, const Vec& x,
                                 const Backbone& b, double tolerance = kJammingPointTolerance,
                                 int max_iterations = kJammingPointIterations, bool with_tangent = false);

/// Contact forces of network b at (x, cell) from force balance [J_xᵀ; J_Lᵀ] f = [0; 1]
/// (least squares). Unique for an isostatic network; for a hyperstatic one, the elastic
/// self-stress (the limit of a compressed packing's forces: minimum Σ σ_c² f_c², i.e.
/// Σ f_c²/k_c with the harmonic stiffness k_c = 1/σ_c²). `balance_residual`: the
/// residual's largest component (≈ 0 when the network can carry the load at (x, cell)).
std::vector<double> network_forces(const Disks& disks, const Cell& cell, const Vec& x, const Backbone& b,
                                   double* balance_residual = nullptr);

/// Tangent of a network's jamming point along the strain, at a solution (x, cell) of its
/// constraints: J·dz = −∂r/∂γ with ∂r_c/∂γ = n̂_x·L·n_c (the image offset of contact c
/// is L·(m + nγ, n)), minimum-norm so that it carries no translation. dz holds the 2N'
/// backbone coordinates (backbone index order) and then dL/dγ. Empty if the backbone is.
/// For a hyperstatic network whose constraints stay consistent along γ (a symmetric
/// packing) the least-squares tangent is exact.
Vec jamming_point_tangent(const Disks& disks, const Cell& cell, const Vec& x, const Backbone& b);

}  // namespace msfam::sim
