#include "sim/minimize.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <fmt/core.h>

namespace msfam::sim {

const char* to_string(StopReason r) {
  switch (r) {
    case StopReason::ZeroEnergy: return "zero-energy";
    case StopReason::ForceConverged: return "force-converged";
    case StopReason::EnergyChange: return "energy-change";
    case StopReason::MaxIterations: return "max-iterations";
    case StopReason::Stalled: return "stalled";
    case StopReason::NonFinite: return "non-finite";
  }
  return "?";
}

const char* to_string(MinimizerKind k) {
  switch (k) {
    case MinimizerKind::CG: return "cg";
    case MinimizerKind::FIRE: return "fire";
    case MinimizerKind::LM: return "lm";
  }
  return "?";
}

MinimizerKind minimizer_from_string(const std::string& name) {
  if (name == "cg") return MinimizerKind::CG;
  if (name == "fire") return MinimizerKind::FIRE;
  if (name == "lm" || name == "newton") return MinimizerKind::LM;
  throw std::invalid_argument("unknown minimizer '" + name + "' (cg, fire, lm)");
}

std::string MinimizeOptions::validate() const {
  if (max_iterations < 1) return "max_iterations must be >= 1";
  if (!(zero_energy_per_particle >= 0)) return "zero_energy_per_particle must be >= 0";
  if (!(force_tolerance > 0)) return "force_tolerance must be > 0";
  if (!(force_floor >= 0)) return "force_floor must be >= 0";
  if (!(energy_change_per_particle >= 0)) return "energy_change_per_particle must be >= 0";
  if (!(max_step > 0)) return "max_step must be > 0";
  if (!(lm_rejection_damping >= 0)) return "lm_rejection_damping must be >= 0";
  if (!(cg_curvature_condition > 0 && cg_curvature_condition < 1)) return "cg_curvature_condition must be in (0, 1)";
  return {};
}

std::string MinimizeSummary::brief() const {
  return fmt::format("{}: {} iterations, {} evaluations, {} hessians, V={:.3e}, |F|max={:.3e} "
                     "({:.2e} of the contact force)",
                     to_string(reason), iterations, evaluations, hessian_evaluations, energy,
                     max_force, relative_force);
}

double Objective::value_gradient_rows(const Vec& /*x*/, Vec& /*g*/, std::vector<GaussNewtonRow>& /*rows*/) {
  throw std::logic_error("Objective::value_gradient_rows: not provided by this objective");
}

double max_particle_force(const Vec& g) {
  double m2 = 0;
  for (Eigen::Index i = 0; i + 1 < g.size(); i += 2)
    m2 = std::max(m2, g[i] * g[i] + g[i + 1] * g[i + 1]);
  return std::sqrt(m2);
}

namespace {

/// Rounding error of V near jamming: each overlap δ = 1 − r/σ carries an absolute error
/// of ~1e-16, so V = ½Σδ² is uncertain by ~Σ δ·1e-16 ≤ 1e-16·sqrt(2V·n_c). We take
/// n_c ≈ 3N contacts and a safety factor of 10. Energy "increases" below this are noise.
double energy_noise(double e, int particles) {
  return 1e-15 * std::sqrt(6.0 * particles * std::max(e, 0.0)) + 1e-300;
}

/// Shared stop test. Returns true (and fills s.reason) when the minimizer should stop.
/// force_scale() gives the typical contact force at x (Objective::force_scale, or the
/// minimizer's own record of the contacts at x).
template <class ForceScale>
bool converged(Objective& f, const Vec& g, double e, double e_prev, const MinimizeOptions& opt,
               MinimizeSummary& s, ForceScale&& force_scale) {
  const int n = f.particles();
  s.energy = e;
  s.max_force = max_particle_force(g);
  if (!std::isfinite(e) || !g.allFinite()) {
    s.relative_force = std::numeric_limits<double>::quiet_NaN();
    s.reason = StopReason::NonFinite;
    return true;
  }
  if (e / n < opt.zero_energy_per_particle) {
    s.relative_force = 0;
    s.reason = StopReason::ZeroEnergy;
    return true;
  }
  if (opt.energy_change_per_particle > 0 && std::abs(e_prev - e) / n < opt.energy_change_per_particle) {
    s.reason = StopReason::EnergyChange;
    s.relative_force = s.max_force / std::max(force_scale(), 1e-300);
    return true;
  }
  // Cheap pre-test before the extra pass that computes the contact-force scale: for
  // α = 2 a typical contact force is ~sqrt(2V/n_c) with n_c ≲ 3N contacts; the factor 10
  // below keeps the pre-test far on the safe side of that estimate.
  const double estimate = std::sqrt(2.0 * e / (6.0 * n));
  if (s.max_force < 10.0 * opt.force_tolerance * estimate + opt.force_floor) {
    const double scale = force_scale();
    s.relative_force = scale > 0 ? s.max_force / scale : 0;
    if (s.max_force < opt.force_tolerance * scale + opt.force_floor) {
      s.reason = StopReason::ForceConverged;
      return true;
    }
  }
  return false;
}

/// Close a summary that ends without convergence (stalled, out of iterations).
template <class ForceScale>
MinimizeSummary& give_up(MinimizeSummary& s, StopReason reason, const Vec& g, double e,
                         ForceScale&& force_scale) {
  s.reason = reason;
  s.energy = e;
  s.max_force = max_particle_force(g);
  const double scale = force_scale();
  s.relative_force = scale > 0 ? s.max_force / scale : 0;
  return s;
}

/// Solve (A + μI) p = b by Cholesky factorisation LLᵀ of A + μI (A small, dense and
/// symmetric bit for bit, as Potential::hessian assembles it). Returns false if A + μI
/// is not positive definite.
///
/// L(i,j) = (A_ij − Σ_{k<j} L_ik L_jk)·(1/L_jj), then forward and back substitution with
/// divisions. L is kept row-major (a copy of the column-major symmetric A is its own
/// transpose), so each inner product runs over contiguous memory, and four rows i are
/// updated together: four independent dependency chains instead of one, each summed in
/// the same order as a plain loop (no reassociation, so the result does not change).
/// Plain loops: Eigen's dynamic-size LLT costs ~10x more instructions at these sizes
/// (blocking and dispatch overhead), and the factorisation is a large share of a trial.
struct CholeskyWork {
  std::vector<double> L;
  std::vector<double> rhs, y;  ///< contact-space right-hand side and solution (RowModel)
  std::vector<double> dd;      ///< D and 1/D of an LDLᵀ factorisation
};

// The LDLᵀ kernel and the column elimination (sim/ldlt_kernel.inc), in two copies of
// one text: unrolled for compile-time sizes, plain loops for runtime sizes.
namespace unrolled {
#if defined(__GNUC__) && !defined(__clang__)
#define MSFAM_UNROLL _Pragma("GCC unroll 16")
#else
#define MSFAM_UNROLL
#endif
#include "sim/ldlt_kernel.inc"
#undef MSFAM_UNROLL
}  // namespace unrolled
namespace looped {
#define MSFAM_UNROLL
#include "sim/ldlt_kernel.inc"
#undef MSFAM_UNROLL
}  // namespace looped

/// The factorisation and the two substitutions on raw storage: L holds the symmetric
/// n×n matrix (row- or column-major alike) and is overwritten by its factor; b and p
/// must not overlap.
bool cholesky_solve_in_place(double* L, Eigen::Index n, double mu, const double* b, double* p) {
  for (Eigen::Index i = 0; i < n; ++i) L[i * n + i] += mu;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double* Lj = L + j * n;
    double d = Lj[j];
    for (Eigen::Index k = 0; k < j; ++k) d -= Lj[k] * Lj[k];
    if (!(d > 0)) return false;
    d = std::sqrt(d);
    L[j * n + j] = d;
    looped::eliminate_column(L, n, j, Lj, 1.0 / d);
  }
  std::copy(b, b + n, p);
  for (Eigen::Index i = 0; i < n; ++i) {  // L y = b
    const double* Li = L + i * n;
    double v = p[i];
    for (Eigen::Index k = 0; k < i; ++k) v -= Li[k] * p[k];
    p[i] = v / Li[i];
  }
  for (Eigen::Index i = n - 1; i >= 0; --i) {  // Lᵀ p = y
    double v = p[i];
    for (Eigen::Index k = i + 1; k < n; ++k) v -= L[k * n + i] * p[k];
    p[i] = v / L[i * n + i];
  }
  return true;
}

using LdltSolver = bool (*)(double*, double, const double*, double*, double*);
template <Eigen::Index n>
bool ldlt_fixed(double* A, double mu, const double* b, double* p, double* dd) {
  return unrolled::ldlt_kernel(A, std::integral_constant<Eigen::Index, n>{}, mu, b, p, dd);
}
/// Compile-time sizes 0 … 12: the contact-space and dense Gauss–Newton systems up to
/// N = 6 (2N coordinates, m < 2N rows). The unrolled code grows as n²: by n ≈ 18 one
/// kernel outgrows the 32 KB instruction cache, and a table up to 24 made the N = 10 LM
/// minimizations slower despite fewer instructions; larger systems take the loop version.
template <Eigen::Index... n>
constexpr std::array<LdltSolver, sizeof...(n)> ldlt_table(std::integer_sequence<Eigen::Index, n...>) {
  return {&ldlt_fixed<n>...};
}
constexpr auto kLdltFixed = ldlt_table(std::make_integer_sequence<Eigen::Index, 13>{});

bool ldlt_solve_in_place(double* A, Eigen::Index n, double mu, const double* b, double* p, double* dd) {
  if (n < static_cast<Eigen::Index>(kLdltFixed.size())) return kLdltFixed[static_cast<std::size_t>(n)](A, mu, b, p, dd);
  return looped::ldlt_kernel(A, n, mu, b, p, dd);
}

bool cholesky_solve(const Mat& A, double mu, const Vec& b, Vec& p, CholeskyWork& w) {
  const Eigen::Index n = A.rows();
  w.L.assign(A.data(), A.data() + n * n);  // L[i*n + k] = A(k, i) = A(i, k)
  p.resize(n);
  return cholesky_solve_in_place(w.L.data(), n, mu, b.data(), p.data());
}

/// Scale factor that keeps the largest per-disk displacement of step a·d below max_step.
double step_cap(const Vec& d, double max_step) {
  const double m = max_particle_force(d);
  return m > 0 ? max_step / m : std::numeric_limits<double>::infinity();
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Polak–Ribière+ conjugate gradients with a line search on the directional derivative
// (bracketing, then safeguarded secant), which stays accurate where energy differences
// are below rounding (docs/methods.md §10.2). Strong-Wolfe-type acceptance: sufficient decrease
// (c1 = 1e-4, up to energy noise) and |g(a)·d| ≤ c2 |g(0)·d| (MinimizeOptions::
// cg_curvature_condition, 0.3).
// First trial step: the line minimum of V's model along d from the objective's last
// evaluation (Objective::line_minimum_at_last, sim::line_minimum: every overlapping pair
// keeps its curvature until it opens, a loop over the contacts). V is piecewise quadratic
// in the overlaps, so this point usually passes the Wolfe test at once (the misses are
// pairs that close along d, outside the model), and CG's iterations come close to those
// of exact line searches. The Newton step a = −g·d / dᵀHd (MinimizeOptions::
// cg_breakpoint_step = false) is short whenever a pair opens first, and the scaled
// previous step is worse still (docs/methods.md §10.8; measured: bench/notes/2026-12-lab-notebook.md,
// "CG: a breakpoint line step"). Without a model (or
// with a = NaN from it), the Newton step, else the previous step scaled by the ratio of
// directional derivatives.
MinimizeSummary minimize_cg(Objective& f, Vec& x, const MinimizeOptions& opt) {
  MinimizeSummary s;
  const int n = f.particles();
  // Workspaces kept per thread across calls (as in lm_loop): the reference protocol runs
  // thousands of short minimizations per trial, and their allocations showed in the profile.
  struct Work {
    Vec g, gt, xt, d;
  };
  thread_local Work w;
  Vec &g = w.g, &gt = w.gt, &xt = w.xt, &d = w.d;
  g.resize(x.size());
  gt.resize(x.size());
  xt.resize(x.size());
  d.resize(x.size());
  auto scale_at_x = [&] { return f.force_scale(x); };
  double e = f.value_gradient(x, g);
  ++s.evaluations;
  d = -g;
  double e_prev = std::numeric_limits<double>::infinity();
  double alpha_prev = 1.0, gd_prev = 0;
  bool last_eval_at_x = true;  // f's most recent evaluation was at x (curvature valid)
  constexpr double c1 = 1e-4;
  const double c2 = opt.cg_curvature_condition;
  for (s.iterations = 0; s.iterations < opt.max_iterations; ++s.iterations) {
    if (converged(f, g, e, e_prev, opt, s, scale_at_x)) return s;
    double gd = g.dot(d);
    if (!(gd < 0)) {  // not a descent direction: restart with steepest descent
      d = -g;
      gd = -g.squaredNorm();
    }
    const double cap = step_cap(d, opt.max_step);
    double a = s.iterations == 0 || gd_prev == 0 ? 1.0 : alpha_prev * gd_prev / gd;
    if (last_eval_at_x) {
      const double step = opt.cg_breakpoint_step ? f.line_minimum_at_last(d) : std::numeric_limits<double>::quiet_NaN();
      if (std::isfinite(step)) {
        a = step;
      } else {
        const double curv = f.curvature_at_last(d);
        if (curv > 0 && std::isfinite(curv)) a = -gd / curv;
      }
    }
    a = std::min(std::max(a, 1e-12), cap);
    const double noise = energy_noise(e, n);
    double a_lo = 0, gd_lo = gd, a_hi = std::numeric_limits<double>::infinity(), gd_hi = 0;
    bool have_hi_slope = false, accepted = false;
    double e_t = e;
    for (int ls = 0; ls < 40; ++ls) {
      xt = x + a * d;
      e_t = f.value_gradient(xt, gt);
      ++s.evaluations;
      const double gdt = gt.dot(d);
      const bool decrease_ok = e_t <= e + c1 * a * gd + noise;
      if (decrease_ok && std::abs(gdt) <= c2 * std::abs(gd)) {
        accepted = true;
        break;
      }
      if (!decrease_ok || gdt > 0) {
        a_hi = a;
        gd_hi = gdt;
        have_hi_slope = gdt > 0;
      } else {
        a_lo = a;
        gd_lo = gdt;
      }
      if (std::isinf(a_hi)) {
        if (a >= cap) {  // step limit reached while still descending: take it
          accepted = true;
          break;
        }
        a = std::min(2.0 * a, cap);
      } else {
        const double w = a_hi - a_lo;
        double next = have_hi_slope ? a_lo - gd_lo * w / (gd_hi - gd_lo) : a_lo + 0.5 * w;
        next = std::clamp(next, a_lo + 0.1 * w, a_hi - 0.1 * w);
        if (w < 1e-16 * std::max(1.0, a_hi)) break;
        a = next;
      }
    }
    if (!accepted) {
      // No acceptable point along d: if we were not on steepest descent, restart there.
      if (a_lo > 0) {
        xt = x + a_lo * d;
        e_t = f.value_gradient(xt, gt);
        ++s.evaluations;
      } else if (d != -g) {
        d = -g;
        gd_prev = 0;
        last_eval_at_x = false;
        continue;
      } else {
        return give_up(s, StopReason::Stalled, g, e, scale_at_x);
      }
      a = a_lo;
    }
    // Polak–Ribière+: β = max(0, g_new·(g_new − g)/|g|²); restart every 2N iterations.
    const double gg = g.squaredNorm();
    double beta = gg > 0 ? std::max(0.0, gt.dot(gt - g) / gg) : 0.0;
    if ((s.iterations + 1) % std::max<Eigen::Index>(x.size(), 1) == 0) beta = 0;
    x.swap(xt);
    g.swap(gt);
    e_prev = e;
    e = e_t;
    last_eval_at_x = true;  // the accepted point was the last one evaluated
    if (opt.observer) opt.observer(s.iterations, e);
    d = -g + beta * d;
    alpha_prev = a;
    gd_prev = gd;
  }
  return give_up(s, StopReason::MaxIterations, g, e, scale_at_x);
}

// ---------------------------------------------------------------------------------------
// FIRE (Bitzek et al., PRL 97, 170201 (2006)) with unit masses and semi-implicit Euler
// steps, made monotone: a step that raises the energy beyond rounding noise is undone,
// velocities are zeroed and dt halved (so the energy never rises).
MinimizeSummary minimize_fire(Objective& f, Vec& x, const MinimizeOptions& opt) {
  constexpr double dt0 = 0.1, dt_max = 0.5, f_inc = 1.1, f_dec = 0.5, alpha0 = 0.1, f_alpha = 0.99;
  constexpr int n_min = 5;
  MinimizeSummary s;
  const int n = f.particles();
  Vec g(x.size()), gt(x.size()), xt(x.size()), v = Vec::Zero(x.size());
  auto scale_at_x = [&] { return f.force_scale(x); };
  double e = f.value_gradient(x, g);
  ++s.evaluations;
  double e_prev = std::numeric_limits<double>::infinity();
  double dt = dt0, alpha = alpha0;
  int n_pos = 0, rejections = 0;
  for (s.iterations = 0; s.iterations < opt.max_iterations; ++s.iterations) {
    if (converged(f, g, e, e_prev, opt, s, scale_at_x)) return s;
    const double power = -g.dot(v);
    if (power > 0) {
      if (++n_pos > n_min) {
        dt = std::min(dt * f_inc, dt_max);
        alpha *= f_alpha;
      }
    } else {
      n_pos = 0;
      dt *= f_dec;
      alpha = alpha0;
      v.setZero();
    }
    v -= dt * g;
    const double vn = v.norm(), fn = g.norm();
    if (fn > 0) v = (1.0 - alpha) * v - alpha * (vn / fn) * g;
    Vec step = dt * v;
    const double cap = step_cap(step, opt.max_step);
    if (cap < 1.0) step *= cap;
    xt = x + step;
    const double e_t = f.value_gradient(xt, gt);
    ++s.evaluations;
    if (e_t > e + energy_noise(e, n)) {  // uphill: undo, stop the motion, smaller dt
      v.setZero();
      dt *= f_dec;
      alpha = alpha0;
      n_pos = 0;
      if (++rejections > 60 || dt < 1e-14) {
        return give_up(s, StopReason::Stalled, g, e, scale_at_x);
      }
      continue;
    }
    rejections = 0;
    x.swap(xt);
    g.swap(gt);
    e_prev = e;
    e = e_t;
    if (opt.observer) opt.observer(s.iterations, e);
  }
  return give_up(s, StopReason::MaxIterations, g, e, scale_at_x);
}

// ---------------------------------------------------------------------------------------
// Levenberg–Marquardt-damped Newton: step (H + μI) p = −g with the exact Hessian H,
// gain ratio ϱ = actual/predicted decrease, μ updated as in Nielsen (1999):
// ϱ > 0 → μ ← μ·max(1/3, 1 − (2ϱ−1)³), else μ ← μ·ν, ν ← 2ν. Far from a minimum (or
// where H is indefinite) large μ makes it steepest descent; near one it is Newton and
// converges quadratically where CG creeps (docs/methods.md §10.2). μI also regularises the two
// translation modes and contact-free rattlers, whose Hessian rows vanish. A step whose
// energy change is within rounding noise is accepted if it lowers the force: that is
// how it converges where energy-only acceptance stalls.
namespace {

/// LM's model of the energy at a point: the dense 2N×2N Hessian (or its Gauss–Newton
/// part) assembled by the objective.
struct DenseModel {
  Mat A;
  double evaluate(Objective& f, const Vec& x, Vec& g, bool gauss_newton) {
    return f.value_gradient_hessian(x, g, A, gauss_newton);
  }
  [[nodiscard]] double max_diagonal() const { return A.diagonal().maxCoeff(); }
  /// p with (A + μI) p = g; false if A + μI is not positive definite.
  bool solve(double mu, const Vec& g, Vec& p, CholeskyWork& w) const { return cholesky_solve(A, mu, g, p, w); }
  void swap(DenseModel& o) noexcept { A.swap(o.A); }
};

/// The Gauss–Newton model kept as its factor rows (Objective::value_gradient_rows):
/// J̃ with one row per overlapping pair image, GN matrix J̃ᵀJ̃, gradient g = J̃ᵀb.
/// The LM step solves (J̃ᵀJ̃ + μI) p = g. When there are fewer rows m than coordinates
/// (a floppy, compressing packing) the push-through identity
///   (J̃ᵀJ̃ + μI)⁻¹ J̃ᵀ = J̃ᵀ (J̃J̃ᵀ + μI)⁻¹,   so   p = J̃ᵀ y,  (J̃J̃ᵀ + μI) y = b,
/// gives the same step from an m×m factorisation, and neither matrix ever needs the
/// dense 2N×2N assembly. (J̃J̃ᵀ)_kl = Σ over the particles rows k and l share of
/// ±a_k·a_l (+ if the particle is on the same side of both pairs).
struct RowModel {
  std::vector<GaussNewtonRow> rows;
  Mat M;  ///< 2N×2N workspace for J̃ᵀJ̃ (when m ≥ 2N)
  /// J̃J̃ᵀ (m×m, row-major) of these rows and whether it is current: a rejected LM step
  /// re-solves with a larger μ on the same rows, so it is built once per evaluation.
  std::vector<double> gram;
  bool gram_valid = false;
  /// The sparsity of gram: the particle pairs (i, j) of the rows it was last built for,
  /// and its nonzero entries (k ≥ l, rows sharing a particle) with their factor ±1, ±2.
  /// Consecutive evaluations of one minimization mostly have the same contacts in the
  /// same order; then only the nonzero entries are recomputed (about half of them at
  /// N = 6), and the particle comparisons, which were most of the build, are skipped.
  struct SharedParticle {
    Eigen::Index k, l;
    double same;
  };
  std::vector<std::pair<int, int>> gram_pairs;
  std::vector<SharedParticle> gram_nonzero;
  double evaluate(Objective& f, const Vec& x, Vec& g, bool /*gauss_newton*/) {
    gram_valid = false;
    return f.value_gradient_rows(x, g, rows);
  }
  [[nodiscard]] double max_diagonal() const {
    // diag(J̃ᵀJ̃) per coordinate: Σ over the rows touching the particle of a_x² (a_y²).
    thread_local std::vector<double> d;
    int n = 0;
    for (const auto& r : rows) n = std::max(n, r.j + 1);
    d.assign(2 * static_cast<std::size_t>(n), 0.0);
    for (const auto& r : rows) {
      d[2 * r.i] += r.ax * r.ax;
      d[2 * r.i + 1] += r.ay * r.ay;
      d[2 * r.j] += r.ax * r.ax;
      d[2 * r.j + 1] += r.ay * r.ay;
    }
    return d.empty() ? 0.0 : *std::max_element(d.begin(), d.end());
  }
  /// Mean |dV2/dr| over the contacts: Potential::typical_force without a pair scan.
  [[nodiscard]] double typical_force() const {
    double sum = 0;
    for (const auto& r : rows) sum += std::abs(r.force);
    return rows.empty() ? 0.0 : sum / static_cast<double>(rows.size());
  }
  /// (J̃J̃ᵀ)_kl = Σ over the particles rows k and l share of ±a_k·a_l (+ if the particle
  /// is on the same side of both pairs; the two images of one pair share both: 2a·a).
  void build_gram() {
    const auto m = static_cast<Eigen::Index>(rows.size());
    bool same_pairs = static_cast<Eigen::Index>(gram_pairs.size()) == m;
    for (Eigen::Index k = 0; same_pairs && k < m; ++k)
      same_pairs = gram_pairs[k].first == rows[k].i && gram_pairs[k].second == rows[k].j;
    if (!same_pairs) {
      gram.assign(static_cast<std::size_t>(m * m), 0.0);
      gram_pairs.resize(static_cast<std::size_t>(m));
      gram_nonzero.clear();
      for (Eigen::Index k = 0; k < m; ++k) {
        const GaussNewtonRow& rk = rows[k];
        gram_pairs[k] = {rk.i, rk.j};
        for (Eigen::Index l = 0; l <= k; ++l) {
          const GaussNewtonRow& rl = rows[l];
          const int same = (rk.i == rl.i) + (rk.j == rl.j) - (rk.i == rl.j) - (rk.j == rl.i);
          if (same != 0) gram_nonzero.push_back({k, l, static_cast<double>(same)});
        }
      }
    }
    for (const SharedParticle& e : gram_nonzero) {
      const GaussNewtonRow& rk = rows[e.k];
      const GaussNewtonRow& rl = rows[e.l];
      const double v = e.same * (rk.ax * rl.ax + rk.ay * rl.ay);
      gram[e.k * m + e.l] = v;
      gram[e.l * m + e.k] = v;
    }
    gram_valid = true;
  }
  bool solve(double mu, const Vec& g, Vec& p, CholeskyWork& w) {
    const auto m = static_cast<Eigen::Index>(rows.size());
    const Eigen::Index dim = g.size();
    if (m >= dim) {  // J̃ᵀJ̃ + μI directly: blocks a aᵀ (= c n̂n̂ᵀ)
      M.setZero(dim, dim);
      for (const auto& r : rows) add_pair_block(M.data(), dim, r.i, r.j, r.ax * r.ax, r.ax * r.ay, r.ay * r.ay);
      w.dd.resize(static_cast<std::size_t>(2 * dim));
      p.resize(dim);
      return ldlt_solve_in_place(M.data(), dim, mu, g.data(), p.data(), w.dd.data());
    }
    if (!gram_valid) build_gram();
    // Factor a copy (std::vector: no reallocation once grown to the largest m).
    w.L.assign(gram.begin(), gram.end());
    w.rhs.resize(static_cast<std::size_t>(m));
    w.y.resize(static_cast<std::size_t>(m));
    for (Eigen::Index k = 0; k < m; ++k) w.rhs[k] = rows[k].b;
    w.dd.resize(static_cast<std::size_t>(2 * m));
    if (!ldlt_solve_in_place(w.L.data(), m, mu, w.rhs.data(), w.y.data(), w.dd.data())) return false;
    const double* y = w.y.data();
    p.setZero(dim);
    for (Eigen::Index k = 0; k < m; ++k) {
      const GaussNewtonRow& r = rows[k];
      p[2 * r.j] += r.ax * y[k];
      p[2 * r.j + 1] += r.ay * y[k];
      p[2 * r.i] -= r.ax * y[k];
      p[2 * r.i + 1] -= r.ay * y[k];
    }
    return true;
  }
  void swap(RowModel& o) noexcept {
    rows.swap(o.rows);
    gram.swap(o.gram);
    std::swap(gram_valid, o.gram_valid);
    gram_pairs.swap(o.gram_pairs);
    gram_nonzero.swap(o.gram_nonzero);
  }
};

template <class Model>
MinimizeSummary lm_loop(Objective& f, Vec& x, const MinimizeOptions& opt, Model& A, Model& At) {
  MinimizeSummary s;
  const int n = f.particles();
  const Eigen::Index dim = x.size();
  // Workspaces kept per thread across calls: a compression protocol runs hundreds of
  // short minimizations per trial, and their allocations showed in the profile.
  struct Work {
    Vec g, gt, xt, p;
    CholeskyWork chol;
  };
  thread_local Work w;
  Vec &g = w.g, &gt = w.gt, &xt = w.xt, &p = w.p;
  g.resize(dim);
  gt.resize(dim);
  xt.resize(dim);
  p.resize(dim);
  auto scale_at_x = [&] {
    if constexpr (std::is_same_v<Model, RowModel>) {
      return A.typical_force();
    } else {
      return f.force_scale(x);
    }
  };
  const bool use_gn = opt.gauss_newton;
  double e = A.evaluate(f, x, g, use_gn);
  ++s.evaluations;
  ++s.hessian_evaluations;
  double mu = 1e-8 * std::max(A.max_diagonal(), 1e-12), nu = 2.0;
  double e_prev = std::numeric_limits<double>::infinity();
  int failures = 0;
  bool rejected_before = false;
  for (s.iterations = 0; s.iterations < opt.max_iterations; ++s.iterations) {
    if (converged(f, g, e, e_prev, opt, s, scale_at_x)) return s;
    // Cholesky of H + μI; if H + μI is not positive definite, raise μ (the step is then
    // closer to steepest descent) and try again.
    if (!A.solve(mu, g, p, w.chol)) {
      mu = std::max(mu * nu, 1e-8 * std::max(A.max_diagonal(), 1e-12));
      nu *= 2.0;
      if (++failures > 60) {
        return give_up(s, StopReason::Stalled, g, e, scale_at_x);
      }
      continue;
    }
    p = -p;
    // Predicted decrease of the quadratic model m(p) = g·p + ½pᵀHp. From (H + μI)p = −g,
    // pᵀHp = −g·p − μ|p|², so no matrix-vector product is needed; a step scaled by c
    // (the displacement cap) predicts −(c g·p + ½c²(−g·p − μ|p|²)).
    const double gp = g.dot(p), pp = p.squaredNorm();
    const double cap = std::min(1.0, step_cap(p, opt.max_step));
    if (cap < 1.0) p *= cap;
    const double predicted = -(cap * gp + 0.5 * cap * cap * (-gp - mu * pp));
    xt = x + p;
    const double e_t = At.evaluate(f, xt, gt, use_gn);
    ++s.evaluations;
    ++s.hessian_evaluations;
    const double actual = e - e_t;
    const double gain = predicted > 0 ? actual / predicted : -1.0;
    const bool noise_level = std::abs(actual) <= energy_noise(e, n);
    if ((gain > 0 && !noise_level) ||
        (noise_level && max_particle_force(gt) < max_particle_force(g))) {
      x.swap(xt);
      g.swap(gt);
      A.swap(At);
      e_prev = e;
      e = e_t;
      if (opt.observer) opt.observer(s.iterations, e);
      const double t = 2.0 * std::clamp(gain, 0.0, 1.0) - 1.0;
      mu *= std::max(1.0 / 3.0, 1.0 - t * t * t);
      mu = std::max(mu, 1e-300);
      nu = 2.0;
      failures = 0;
    } else {
      // The first rejection of the minimization: jump to a damping that changes the
      // step (MinimizeOptions::lm_rejection_damping), then double as usual.
      if (!rejected_before && opt.lm_rejection_damping > 0)
        mu = std::max(mu, opt.lm_rejection_damping * std::max(A.max_diagonal(), 1e-12));
      rejected_before = true;
      mu *= nu;
      nu *= 2.0;
      if (++failures > 60) {
        return give_up(s, StopReason::Stalled, g, e, scale_at_x);
      }
    }
  }
  return give_up(s, StopReason::MaxIterations, g, e, scale_at_x);
}

}  // namespace

MinimizeSummary minimize_lm(Objective& f, Vec& x, const MinimizeOptions& opt) {
  // Models per thread, kept across calls (no allocation per minimization).
  if (opt.gauss_newton && f.has_gauss_newton_rows()) {
    thread_local RowModel a, b;
    return lm_loop(f, x, opt, a, b);
  }
  thread_local DenseModel a, b;
  return lm_loop(f, x, opt, a, b);
}

MinimizeSummary minimize(MinimizerKind kind, Objective& f, Vec& x, const MinimizeOptions& opt) {
  switch (kind) {
    case MinimizerKind::CG: return minimize_cg(f, x, opt);
    case MinimizerKind::FIRE: return minimize_fire(f, x, opt);
    case MinimizerKind::LM: return minimize_lm(f, x, opt);
  }
  throw std::logic_error("minimize: bad kind");
}

}  // namespace msfam::sim
