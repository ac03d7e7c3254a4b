#include "sim/jamming_point.hpp"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/QR>

namespace msfam::sim {

void network_residuals(const Disks& disks, const Cell& cell, const Vec& x, const Backbone& b,
                       const std::vector<int>& idx, Vec& r, Mat* J) {
  const auto nc = static_cast<Eigen::Index>(b.contacts.size());
  r.resize(nc);
  if (J) J->setZero(nc, 2 * b.size + 1);
  for (Eigen::Index k = 0; k < nc; ++k) {
    const Contact& c = b.contacts[static_cast<std::size_t>(k)];
    const double ox = c.m + c.n * cell.gamma, oy = c.n;  // image offset per unit L
    const double vx = x[2 * c.j] - x[2 * c.i] + cell.L * ox;
    const double vy = x[2 * c.j + 1] - x[2 * c.i + 1] + cell.L * oy;
    const double dist = std::hypot(vx, vy);
    r[k] = dist - disks.sigma(c.i, c.j);
    if (!J) continue;
    const double nx = vx / dist, ny = vy / dist;
    const int a = idx[static_cast<std::size_t>(c.i)], bb = idx[static_cast<std::size_t>(c.j)];
    (*J)(k, 2 * bb) += nx;
    (*J)(k, 2 * bb + 1) += ny;
    (*J)(k, 2 * a) -= nx;
    (*J)(k, 2 * a + 1) -= ny;
    (*J)(k, 2 * b.size) = nx * ox + ny * oy;
  }
}
namespace {


/// Forces of network b from its Jacobian J at a solution (network_forces); gram: J's
/// GramSolver, which an isostatic network's force balance uses (a hyperstatic one solves
/// its weighted balance on its own).
std::vector<double> forces_of(const Disks& disks, const Backbone& b, const Mat& J, const GramSolver& gram,
                              double* balance_residual) {
  Vec rhs = Vec::Zero(2 * b.size + 1);
  rhs[2 * b.size] = 1.0;
  Vec f;
  if (static_cast<int>(b.contacts.size()) <= 2 * b.size - 1) {
    f = gram.tall(rhs);  // isostatic: the unique solution
  } else {
    // Hyperstatic: force balance leaves a family of self-stresses; the one a compressed
    // packing carries in the limit of zero overlap is the elastic one, which minimises
    // Σ f_c²/k_c with the harmonic contact stiffness k_c = 1/σ_c² (docs/methods.md §2).
    // With g_c = σ_c f_c that is the minimum-norm g of (J D⁻¹)ᵀ g = [0; 1], D = diag(σ_c).
    Vec sigma(J.rows());
    for (Eigen::Index k = 0; k < J.rows(); ++k) {
      const Contact& c = b.contacts[static_cast<std::size_t>(k)];
      sigma[k] = disks.sigma(c.i, c.j);
    }
    const Mat At = (sigma.cwiseInverse().asDiagonal() * J).transpose();
    f = min_norm_solve(At, rhs).cwiseQuotient(sigma);
  }
  if (balance_residual) *balance_residual = (J.transpose() * f - rhs).cwiseAbs().maxCoeff();
  return {f.data(), f.data() + f.size()};
}

/// Tangent of network b at a solution (x, cell) from its Jacobian there (jamming_point_tangent).
Vec tangent_of(const Cell& cell, const Vec& x, const Backbone& b, const GramSolver& gram) {
  Vec dr_dgamma(static_cast<Eigen::Index>(b.contacts.size()));
  for (Eigen::Index k = 0; k < dr_dgamma.size(); ++k) {
    const Contact& c = b.contacts[static_cast<std::size_t>(k)];
    const double vx = x[2 * c.j] - x[2 * c.i] + cell.L * (c.m + c.n * cell.gamma);
    const double vy = x[2 * c.j + 1] - x[2 * c.i + 1] + cell.L * c.n;
    dr_dgamma[k] = vx / std::hypot(vx, vy) * cell.L * c.n;
  }
  return gram.wide(-dr_dgamma);
}

}  // namespace

// The Gram route costs a fraction of the complete orthogonal decomposition (the
// decompositions were most of a jamming-point solve at N = 6).
Vec min_norm_solve(const Mat& A, const Vec& rhs) {
  const bool wide = A.rows() <= A.cols();
  const Eigen::LLT<Mat> llt(wide ? Mat(A * A.transpose()) : Mat(A.transpose() * A));
  if (llt.info() == Eigen::Success) {
    const auto d = llt.matrixLLT().diagonal();
    if (d.minCoeff() > 1e-7 * d.maxCoeff()) {
      return wide ? Vec(A.transpose() * llt.solve(rhs)) : Vec(llt.solve(A.transpose() * rhs));
    }
  }
  return Eigen::CompleteOrthogonalDecomposition<Mat>(A).solve(rhs);
}

GramSolver::GramSolver(const Mat& J) : GramSolver(J, Mat(J * J.transpose())) {}

GramSolver::GramSolver(const Mat& J, const Mat& gram) : J_(&J), llt_(gram) {
  if (llt_.info() == Eigen::Success) {
    const auto d = llt_.matrixLLT().diagonal();
    full_rank_ = d.minCoeff() > 1e-7 * d.maxCoeff();
  }
}

Vec GramSolver::wide(const Vec& rhs) const {
  if (full_rank_) return J_->transpose() * llt_.solve(rhs);
  return min_norm_solve(*J_, rhs);
}

Vec GramSolver::tall(const Vec& rhs) const {
  if (full_rank_) return llt_.solve(*J_ * rhs);
  return Eigen::CompleteOrthogonalDecomposition<Mat>(J_->transpose()).solve(rhs);
}

JammingPoint solve_jamming_point(const Disks& disks, const Cell& cell, const Vec& x0,
                                 const Backbone& b, double tolerance, int max_iterations, bool with_tangent) {
  JammingPoint jp;
  jp.cell = cell;
  jp.x = x0;
  if (b.size == 0 || b.contacts.empty()) {
    jp.failure = "empty backbone";
    return jp;
  }
  const auto idx = b.index();
  const int nb = b.size;
  Vec r;
  Mat J;
  double best = std::numeric_limits<double>::infinity();
  int stagnant = 0, stalled = 0;
  for (jp.iterations = 0; jp.iterations < max_iterations; ++jp.iterations) {
    network_residuals(disks, jp.cell, jp.x, b, idx, r, &J);
    const double res = r.cwiseAbs().maxCoeff();
    jp.max_residual = res;
    if (res <= tolerance) {
      jp.converged = true;
      break;
    }
    // Quadratic convergence stalls at the rounding floor: accept once no progress is made.
    if (res < 1e-13 && res >= 0.5 * best) {
      if (++stagnant >= 2) {
        jp.converged = true;
        break;
      }
    }
    // Far above it, no progress means no solution: the constraints of a hyperstatic
    // network that are inconsistent at this strain have a least-squares minimum with a
    // residual > 0, and Gauss–Newton converges to it linearly. Stop after three
    // iterations that gain less than 10 % each (a fold converges linearly at ratio 1/2).
    if (res >= 1e-13) stalled = res >= 0.9 * best ? stalled + 1 : 0;
    if (stalled >= 3) {
      jp.failure = "Gauss-Newton stalled (max residual " + std::to_string(res) + ")";
      return jp;
    }
    best = std::min(best, res);
    const Vec step = min_norm_solve(J, -r);
    for (std::size_t i = 0; i < idx.size(); ++i) {
      if (idx[i] < 0) continue;
      jp.x[2 * static_cast<Eigen::Index>(i)] += step[2 * idx[i]];
      jp.x[2 * static_cast<Eigen::Index>(i) + 1] += step[2 * idx[i] + 1];
    }
    // Rattlers move with the cell (affine), so they keep their place in their cage.
    const double L_new = jp.cell.L + step[2 * nb];
    if (!(L_new > 0)) {
      jp.failure = "cell side became non-positive";
      return jp;
    }
    const double s = L_new / jp.cell.L;
    for (std::size_t i = 0; i < idx.size(); ++i)
      if (idx[i] < 0) jp.x.segment<2>(2 * static_cast<Eigen::Index>(i)) *= s;
    jp.cell.L = L_new;
  }
  if (!jp.converged) {
    jp.failure = "Gauss-Newton did not converge (max residual " + std::to_string(jp.max_residual) + ")";
    return jp;
  }
  jp.phi_j = disks.phi(jp.cell.L);
  // Contacts at the solution and forces from force balance [J_xᵀ; J_Lᵀ] f = [0; 1].
  jp.contacts = b.contacts;
  for (std::size_t k = 0; k < jp.contacts.size(); ++k) {
    Contact& c = jp.contacts[k];
    c.vx = jp.x[2 * c.j] - jp.x[2 * c.i] + jp.cell.L * (c.m + c.n * jp.cell.gamma);
    c.vy = jp.x[2 * c.j + 1] - jp.x[2 * c.i + 1] + jp.cell.L * c.n;
    c.r = std::hypot(c.vx, c.vy);
  }
  // Forces from force balance (f ≥ 0 repulsive: dV/dL = −Σ f_c ∂r_c/∂L < 0, so the
  // normalisation is Σ f_c ∂r_c/∂L = 1; unique when J has full row rank). J is the
  // Jacobian at the solution (the last iteration built it before its convergence test);
  // the force balance and the tangent share its Gram factor.
  const GramSolver gram(J);
  jp.forces = forces_of(disks, b, J, gram, &jp.balance_residual);
  if (with_tangent) jp.tangent = tangent_of(jp.cell, jp.x, b, gram);
  jp.forces_positive = true;
  for (double fc : jp.forces) jp.forces_positive = jp.forces_positive && fc > 0;
  return jp;
}

std::vector<double> network_forces(const Disks& disks, const Cell& cell, const Vec& x, const Backbone& b,
                                   double* balance_residual) {
  if (b.size == 0 || b.contacts.empty()) return {};
  Vec r;
  Mat J;
  network_residuals(disks, cell, x, b, b.index(), r, &J);
  return forces_of(disks, b, J, GramSolver(J), balance_residual);
}

Vec jamming_point_tangent(const Disks& disks, const Cell& cell, const Vec& x, const Backbone& b) {
  if (b.size == 0 || b.contacts.empty()) return {};
  Vec r;
  Mat J;
  network_residuals(disks, cell, x, b, b.index(), r, &J);
  return tangent_of(cell, x, b, GramSolver(J));
}

}  // namespace msfam::sim
