#pragma once
// Energy minimizers for massless particles: Polak–Ribière conjugate gradients (the
// published method), FIRE, and Levenberg–Marquardt on the overlap residuals (a
// Newton-type method that suits these tiny systems, docs/methods.md §10.2).
//
// A minimizer sees an Objective (energy + gradient, optionally Gauss–Newton pieces),
// never particles. It returns a MinimizeSummary with the stop reason, counts and final
// residuals (Ceres/LAMMPS style).
//
// Convergence (docs/methods.md §10.2): near the jamming onset V/N ≈ 1e-16 and the energy is known
// only to ~1e-8 relative (the overlap δ = (σ − r)/σ ≈ 1e-8 inherits the rounding of r,
// ~1e-16 σ), so a criterion on the energy change cannot work. Minimizers stop on
//   * ZeroEnergy:     V/N < zero_energy_per_particle (the packing has gaps: unjammed),
//   * ForceConverged: max_i |∇_i V| < force_tolerance × typical contact force + force_floor
//                     (forces are sums of terms each known to ~1e-16, so below ~1e-15
//                     a force is rounding noise: at V/N ≈ 1e-16 contact forces are ~1e-8
//                     and the floor is ~1e-7 of them),
//   * EnergyChange:   |ΔV|/N < energy_change_per_particle (the published criterion; off
//                     by default because it stops minimizers that creep),
//   * MaxIterations / Stalled (no further progress possible in double precision).
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "sim/disks.hpp"

namespace msfam::sim {

/// One row of the Gauss–Newton factor of a pair energy V = Σ_k V2(r_k) (one row per
/// overlapping pair image k of particles i < j): J̃_k = sqrt(c_k) ∂r_k/∂x, i.e. −a on
/// particle i and +a on particle j with a = sqrt(c_k) n̂_k, and the residual
/// b_k = t_k / sqrt(c_k) (t = dV2/dr, c = d²V2/dr², n̂ the unit vector from i to the image
/// of j). Then the Gauss–Newton matrix is J̃ᵀJ̃ (blocks c n̂n̂ᵀ, Potential::hessian with
/// gauss_newton) and the gradient is J̃ᵀb. For α = 2: a = n̂/σ, b = −δ, V = ½Σb².
struct GaussNewtonRow {
  int i = 0, j = 0;
  double ax = 0, ay = 0;
  double b = 0;
  double force = 0;  ///< t = dV2/dr, for the typical contact force
};

/// Add the symmetric 2×2 block K = [[kxx, kxy], [kxy, kyy]] of one pair (i, j) to a
/// 2N×2N matrix h (column-major, leading dimension ld): +K on the (i,i) and (j,j)
/// blocks, −K on (i,j) and (j,i) — the Hessian of a pair energy, or its Gauss–Newton
/// part a aᵀ from a GaussNewtonRow.
inline void add_pair_block(double* h, Eigen::Index ld, int i, int j, double kxx, double kxy, double kyy) {
  const Eigen::Index ii = 2 * i, jj = 2 * j;
  auto at = [&](Eigen::Index r, Eigen::Index c) -> double& { return h[r + c * ld]; };
  at(ii, ii) += kxx;
  at(ii + 1, ii) += kxy;
  at(ii, ii + 1) += kxy;
  at(ii + 1, ii + 1) += kyy;
  at(jj, jj) += kxx;
  at(jj + 1, jj) += kxy;
  at(jj, jj + 1) += kxy;
  at(jj + 1, jj + 1) += kyy;
  at(ii, jj) -= kxx;
  at(ii + 1, jj) -= kxy;
  at(ii, jj + 1) -= kxy;
  at(ii + 1, jj + 1) -= kyy;
  at(jj, ii) -= kxx;
  at(jj + 1, ii) -= kxy;
  at(jj, ii + 1) -= kxy;
  at(jj + 1, ii + 1) -= kyy;
}

class Objective {
 public:
  virtual ~Objective() = default;
  [[nodiscard]] virtual int dimension() const = 0;
  /// Number of particles, for per-particle energies.
  [[nodiscard]] virtual int particles() const = 0;
  /// Energy; g receives the gradient (never null).
  virtual double value_gradient(const Vec& x, Vec& g) = 0;
  /// Energy, gradient and Hessian (for Newton-type minimizers). With gauss_newton, H is
  /// only the positive semi-definite Gauss–Newton part of it (see Potential::hessian).
  virtual double value_gradient_hessian(const Vec& x, Vec& g, Mat& H, bool gauss_newton) = 0;
  /// Whether value_gradient_rows() is available (Levenberg–Marquardt then solves its
  /// Gauss–Newton steps from the rows, in contact space when that is smaller).
  [[nodiscard]] virtual bool has_gauss_newton_rows() const { return false; }
  /// Energy; g receives the gradient and rows (cleared first) the Gauss–Newton factor.
  virtual double value_gradient_rows(const Vec& x, Vec& g, std::vector<GaussNewtonRow>& rows);
  /// Typical contact force |dV2/dr| at x (scale for the force criterion); 0 if none.
  virtual double force_scale(const Vec& x) = 0;
  /// Curvature dᵀ∇²V d at the point of the most recent value_gradient() call, or NaN if
  /// the objective cannot give it cheaply (then CG guesses its first trial step).
  virtual double curvature_at_last(const Vec& /*d*/) { return std::numeric_limits<double>::quiet_NaN(); }
  /// The model line minimum along d from the last evaluation's pair terms (line_minimum
  /// in sim/potential.hpp); NaN when not provided.
  virtual double line_minimum_at_last(const Vec& /*d*/) { return std::numeric_limits<double>::quiet_NaN(); }
};

/// NonFinite: the energy or a force is NaN/inf (non-physical input: NaN positions or
/// diameters, a degenerate cell); the minimizer stops at once instead of iterating.
enum class StopReason { ZeroEnergy, ForceConverged, EnergyChange, MaxIterations, Stalled, NonFinite };
const char* to_string(StopReason r);

struct MinimizeOptions {
  int max_iterations = 20000;
  double zero_energy_per_particle = 1e-16;  ///< V/N below this: unjammed (docs/methods.md §2)
  double force_tolerance = 1e-9;            ///< relative to the typical contact force
  double force_floor = 1e-15;               ///< absolute rounding floor of a force (ε/σ_s)
  double energy_change_per_particle = 0.0;  ///< published criterion; 0 = off
  double max_step = 0.25;                   ///< largest displacement of one disk per step (σ_s)
  /// LM model matrix: the full Hessian (false) or its Gauss–Newton part JᵀJ of the
  /// overlap residuals (true). The Hessian of a repulsive packing has negative tangential
  /// terms (t/r < 0), so along the floppy modes of an unjammed packing it is indefinite
  /// and the Cholesky of H + μI fails until μ has doubled past them, most of the fast
  /// protocol's factorisations at N = 6. JᵀJ is positive semi-definite, so every
  /// factorisation succeeds, and on the zero-residual problem of an unjammed packing
  /// Gauss–Newton converges quadratically; near the jamming onset (V/N ≈ 1e-16) the
  /// dropped terms are O(δ) ≈ 1e-8 of the kept ones. At large overlaps (a compressed
  /// packing) it converges only linearly, so the fast protocols use it (their jammed
  /// states are within ~1e-3 of φ_J) and the default stays the full Hessian.
  bool gauss_newton = false;
  /// LM damping after the first rejected step of a minimization: μ is raised to at least
  /// this fraction of the largest diagonal entry of the model matrix (then doubled with a
  /// doubling factor, as after any rejection); 0 = plain doubling. The first step (μ =
  /// 1e-8 of that diagonal) is a Gauss–Newton step, exact enough for most of the fast
  /// protocol's unjammed steps. When it is rejected the model is poor at that scale (a
  /// rearrangement); doubling from 1e-8 changes the step only once μ reaches the small
  /// eigenvalues of the model, so long runs of rejections were typical. 1e-2 of the
  /// diagonal is about where those runs ended; jumping there saves their evaluations and
  /// changes the outcome of a few trials (measured: bench/notes/2026-12-lab-notebook.md,
  /// "LM: a damping jump").
  double lm_rejection_damping = 1e-2;
  /// CG's first trial step along d: the line minimum of the model in which each
  /// overlapping pair keeps its curvature until it opens (sim::line_minimum) instead of
  /// the Newton step −g·d / dᵀHd, which is short whenever a pair opens before it. CG's
  /// theory assumes exact line searches; with this step (and cg_curvature_condition =
  /// 0.3) a reference-protocol trial needs far fewer iterations and evaluations for the
  /// same catalog (bench/notes/2026-12-lab-notebook.md, "CG: a breakpoint line step"); false = the Newton step.
  bool cg_breakpoint_step = true;
  /// CG's curvature condition |g(a)·d| ≤ c2 |g(0)·d| (strong Wolfe; c2 < 1/2 keeps
  /// Polak–Ribière+ directions descending). 0.3: with the breakpoint step most trial
  /// steps that fail the test overshoot because a pair closes along d (outside the
  /// model); 0.3 accepts more of them, fewer evaluations than 0.1 for the same catalog.
  /// With the Newton step instead of the breakpoint step 0.3 is worse than 0.1.
  double cg_curvature_condition = 0.3;
  /// Called with (iteration, energy) after every accepted step (tests, diagnostics).
  std::function<void(int, double)> observer;
  /// Empty when valid, else a one-line reason.
  [[nodiscard]] std::string validate() const;
};

struct MinimizeSummary {
  StopReason reason = StopReason::MaxIterations;
  int iterations = 0;
  int evaluations = 0;           ///< energy+gradient evaluations
  int hessian_evaluations = 0;   ///< Gauss–Newton / Hessian assemblies
  double energy = 0;             ///< final V
  double max_force = 0;          ///< final max |∇_i V|
  double relative_force = 0;     ///< max_force / typical contact force (0 if no contact)
  [[nodiscard]] bool jammed() const { return reason != StopReason::ZeroEnergy; }
  [[nodiscard]] std::string brief() const;
};

enum class MinimizerKind { CG, FIRE, LM };
const char* to_string(MinimizerKind k);
/// "cg", "fire", "lm" (also "newton"); throws std::invalid_argument for anything else.
MinimizerKind minimizer_from_string(const std::string& name);

MinimizeSummary minimize_cg(Objective& f, Vec& x, const MinimizeOptions& opt);
MinimizeSummary minimize_fire(Objective& f, Vec& x, const MinimizeOptions& opt);
MinimizeSummary minimize_lm(Objective& f, Vec& x, const MinimizeOptions& opt);
MinimizeSummary minimize(MinimizerKind kind, Objective& f, Vec& x, const MinimizeOptions& opt);

/// Largest per-particle force magnitude max_i |(g_2i, g_2i+1)|.
double max_particle_force(const Vec& g);

}  // namespace msfam::sim
