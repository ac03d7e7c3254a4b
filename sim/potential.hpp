#pragma once
// Total energy V = Σ_{i<j} Σ_images V2(r_ij) of the disks in a shear-periodic cell, its
// analytic gradient and Hessian, and the Gauss–Newton pieces (docs/methods.md §1, §3).
//
// The physics law (PairLaw) is kept apart from the loop over pairs and images
// (for_each_contact). Every periodic image within the cutoff σ_ij contributes: small
// cells have pairs touching through several images (docs/methods.md §10.1). O(N²) pairs, no
// neighbour lists: these systems are tiny.
//
// Sign conventions: a contact stores the separation v = x_j + m·a1 + n·a2 − x_i from
// particle i to the touching image of j, r = |v|, δ = (σ_ij − r)/σ_ij > 0.
// Hessian 2×2 blocks per contact, with n̂ = v/r, t = dV2/dr, c = d²V2/dr²:
//   K = c n̂n̂ᵀ + (t/r)(I − n̂n̂ᵀ);  H_ii += K, H_jj += K, H_ij −= K, H_ji −= K
// which is the dynamical matrix of docs/methods.md §3 (M_ij = −K).
#include <type_traits>
#include <vector>

#include "sim/cell.hpp"
#include "sim/disks.hpp"
#include "sim/minimize.hpp"
#include "sim/pair_law.hpp"

namespace msfam::sim {

struct Contact {
  int i = 0, j = 0;    ///< particles, i < j
  int m = 0, n = 0;    ///< absolute lattice offsets of the image of j
  double vx = 0, vy = 0;
  double r = 0;        ///< centre distance
  double sigma = 0;    ///< contact distance σ_ij
  /// δ = (σ − r)/σ: σ − r is exact for r ≥ σ/2, so δ is accurate to ~1 ulp relative, as
  /// in the pair loops of Potential (1 − r/σ carried an absolute error of ~1e-16).
  [[nodiscard]] double delta() const { return (sigma - r) / sigma; }
};

/// One overlapping pair image as the Hessian sees it: the 2×2 block K = c n̂n̂ᵀ +
/// (t/r)(I − n̂n̂ᵀ) of particles i, j (see the header comment). Recorded by
/// energy_gradient() on request, so that the curvature dᵀHd along a search direction
/// costs a loop over the few contacts instead of another pair scan (CG line search).
struct PairTerm {
  int i = 0, j = 0;
  double nx = 0, ny = 0;   ///< unit vector from i to the image of j
  double c = 0;            ///< d²V2/dr²
  double t_over_r = 0;     ///< (dV2/dr)/r
  double r = 0;            ///< pair distance |v|
  double sigma = 0;        ///< contact distance σ_ij (> r: the pair overlaps)
};

/// dᵀHd = Σ_terms Δᵀ K Δ with Δ = d_j − d_i: the curvature of V along d at the point
/// where the terms were recorded.
double curvature(const std::vector<PairTerm>& terms, const Vec& d);

/// The minimum along x + a·d (a > 0) of the model in which every recorded pair keeps its
/// curvature until it opens and then drops out. Pair k opens where |v_k + a Δ_k| = σ_k,
/// the positive root of a²|Δ|² + 2a r (n̂·Δ) + r² − σ² = 0 (exact, any law); before that
/// it adds s_k + q_k a to the directional derivative, s_k = (dV/dr)(n̂·Δ), q_k = Δᵀ K Δ.
/// Walking the opening points in order, the first zero of the piecewise-linear
/// derivative is the step; if every pair opens first, the last opening point (V = 0
/// beyond it). NaN when the model has no minimum (no curvature left) or d does not
/// descend in it. Pairs that close along d are not in the model: the caller's Wolfe test
/// sees them (CG).
double line_minimum(const std::vector<PairTerm>& terms, const Vec& d);

class Potential {
 public:
  Potential(Disks disks, PairLaw law = {})
      : disks_(std::move(disks)), law_(law), largest_(disks_.largest()) {
    const int N = n();
    inv_sigma_.resize(static_cast<std::size_t>(N) * static_cast<std::size_t>(N));
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) inv_sigma_[static_cast<std::size_t>(i * N + j)] = 1.0 / disks_.sigma(i, j);
  }

  /// 1/σ_ij, tabulated.
  [[nodiscard]] double inv_sigma(int i, int j) const { return inv_sigma_[static_cast<std::size_t>(i * n() + j)]; }

  [[nodiscard]] const Disks& disks() const { return disks_; }
  [[nodiscard]] const PairLaw& law() const { return law_; }
  [[nodiscard]] int n() const { return disks_.n(); }

  /// Visit every overlapping pair image: f(i, j, vx, vy, r2, sigma).
  ///
  /// When the cell is wide enough for one image per pair (Cell::ImageLoop::single_image,
  /// N ≳ 6), two pairs (i, j), (i, j+1) go through the minimum-image reduction at once
  /// in SSE2 registers: the same IEEE operations in the same order as the scalar
  /// ImageLoop::visit (cvtpd2dq rounds like round_nearest), so the separations and r²
  /// are bit for bit those of the scalar loop; only the few overlapping pairs leave the
  /// registers. Most pairs are apart, so this is where an evaluation spends its time.
  ///
  /// grow > 1 visits the pair images closer than σ_ij·grow instead (near_contacts,
  /// closest_approach); the s passed to f is σ_ij either way. If f returns bool, true
  /// ends the loop (any_closer_than); for a void f the checks compile away.
  template <class F>
  void for_each_contact(const Cell& cell, const Vec& x, F&& f, double grow = 1.0) const {
    constexpr bool can_stop = stops_on_true<F>;
    const int N = n();
    const Cell::ImageLoop images = cell.image_loop(largest_ * grow);
    const double* px = x.data();
    const double* diam = disks_.diameter.data();
#if defined(__SSE2__)
    if (images.single_image) {
      const __m128d vL = _mm_set1_pd(images.L), vgL = _mm_set1_pd(images.gL),
                    viL = _mm_set1_pd(images.inv_L), half = _mm_set1_pd(0.5), vgrow = _mm_set1_pd(grow);
      for (int i = 0; i < N; ++i) {
        const double xi = px[2 * i], yi = px[2 * i + 1], si = diam[i];
        const __m128d vxi = _mm_set1_pd(xi), vyi = _mm_set1_pd(yi), vsi = _mm_set1_pd(si);
        int j = i + 1;
        for (; j + 1 < N; j += 2) {
          const __m128d a = _mm_loadu_pd(px + 2 * j), b = _mm_loadu_pd(px + 2 * j + 2);
          __m128d dx = _mm_sub_pd(_mm_unpacklo_pd(a, b), vxi);
          __m128d dy = _mm_sub_pd(_mm_unpackhi_pd(a, b), vyi);
          const __m128d k = _mm_cvtepi32_pd(_mm_cvtpd_epi32(_mm_mul_pd(dy, viL)));
          dy = _mm_sub_pd(dy, _mm_mul_pd(k, vL));
          dx = _mm_sub_pd(dx, _mm_mul_pd(k, vgL));
          const __m128d m = _mm_cvtepi32_pd(_mm_cvtpd_epi32(_mm_mul_pd(dx, viL)));
          dx = _mm_sub_pd(dx, _mm_mul_pd(vL, m));
          const __m128d r2 = _mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy));
          const __m128d s = _mm_mul_pd(half, _mm_add_pd(vsi, _mm_loadu_pd(diam + j)));
          const __m128d cut = _mm_mul_pd(s, vgrow);  // exact for grow = 1
          const int hit = _mm_movemask_pd(_mm_cmplt_pd(r2, _mm_mul_pd(cut, cut)));
          if (hit == 0) continue;
          alignas(16) double ax[2], ay[2], ar2[2], as[2];
          _mm_store_pd(ax, dx);
          _mm_store_pd(ay, dy);
          _mm_store_pd(ar2, r2);
          _mm_store_pd(as, s);
          if constexpr (can_stop) {
            if ((hit & 1) && f(i, j, ax[0], ay[0], ar2[0], as[0])) return;
            if ((hit & 2) && f(i, j + 1, ax[1], ay[1], ar2[1], as[1])) return;
          } else {
            if (hit & 1) f(i, j, ax[0], ay[0], ar2[0], as[0]);
            if (hit & 2) f(i, j + 1, ax[1], ay[1], ar2[1], as[1]);
          }
        }
        for (; j < N; ++j)
          if (visit_pair_images(images, px, i, j, 0.5 * (si + diam[j]), grow, f)) return;
      }
      return;
    }
#endif
    for (int i = 0; i < N; ++i)
      for (int j = i + 1; j < N; ++j)
        if (visit_pair_images(images, px, i, j, 0.5 * (diam[i] + diam[j]), grow, f)) return;
  }

  /// Whether a for_each_contact visitor returns bool (true = stop the loop).
  template <class F>
  static constexpr bool stops_on_true =
      std::is_same_v<std::invoke_result_t<F&, int, int, double, double, double, double>, bool>;

  /// The images of one pair (i, j) with contact distance s for for_each_contact's scalar
  /// path; true if f returned true (stop).
  template <class F>
  static bool visit_pair_images(const Cell::ImageLoop& images, const double* px, int i, int j, double s,
                                double grow, F& f) {
    const double dx = px[2 * j] - px[2 * i], dy = px[2 * j + 1] - px[2 * i + 1];
    if constexpr (stops_on_true<F>) {
      bool stop = false;
      images.visit(dx, dy, s * grow, [&](double vx, double vy, double r2, int, int) { stop = stop || f(i, j, vx, vy, r2, s); });
      return stop;
    } else {
      images.visit(dx, dy, s * grow, [&](double vx, double vy, double r2, int, int) { f(i, j, vx, vy, r2, s); });
      return false;
    }
  }

  [[nodiscard]] double energy(const Cell& cell, const Vec& x) const;
  /// Energy; g (resized to 2N) receives ∂V/∂x.
  double energy_gradient(const Cell& cell, const Vec& x, Vec& g) const;
  /// The same, and `terms` (cleared first) receives every overlapping pair image.
  double energy_gradient(const Cell& cell, const Vec& x, Vec& g, std::vector<PairTerm>& terms) const;
  /// Energy; g receives ∂V/∂x and rows (cleared first) the Gauss–Newton factor, one row
  /// per overlapping pair image (GaussNewtonRow, sim/minimize.hpp).
  double energy_gradient_rows(const Cell& cell, const Vec& x, Vec& g, std::vector<GaussNewtonRow>& rows) const;
  /// Energy, gradient g and full 2N×2N Hessian H in one pass (g, H resized). With
  /// gauss_newton the blocks are K = c n̂n̂ᵀ only: for α = 2 this is JᵀJ of the overlap
  /// residuals δ (V = ½Σδ²), for any α the positive semi-definite part of K (the dropped
  /// (t/r)(I − n̂n̂ᵀ) is negative for repulsion). For minimizers, not for the MS test.
  double hessian(const Cell& cell, const Vec& x, Vec& g, Mat& H, bool gauss_newton = false) const;

  /// Every overlapping pair image, with absolute image offsets.
  [[nodiscard]] std::vector<Contact> contacts(const Cell& cell, const Vec& x) const;

  /// ρ = min over pairs i < j and all their images of r_ij/σ_ij, looking only at images
  /// with r < rho_max·σ_ij (returns rho_max if there is none). Scaling the positions
  /// with the cell (rescale) to φ' keeps every pair apart as long as φ' < φ·ρ²: the first
  /// touch is at φ·ρ². Used to skip compression steps that create no overlap (docs/methods.md §10.8).
  [[nodiscard]] double closest_approach(const Cell& cell, const Vec& x, double rho_max) const;
  /// Whether some pair image has (r/σ_ij)², computed as closest_approach does, below rho²;
  /// stops at the first one.
  [[nodiscard]] bool any_closer_than(const Cell& cell, const Vec& x, double rho) const;

  /// Number of pair images closer than σ_ij(1 + tolerance): the contacts of a packing
  /// relaxed to (nearly) zero energy, whose touching pairs sit within rounding of σ_ij.
  [[nodiscard]] int near_contacts(const Cell& cell, const Vec& x, double tolerance) const;

  /// Mean |dV2/dr| over the overlapping pairs (the typical contact force); 0 if none.
  [[nodiscard]] double typical_force(const Cell& cell, const Vec& x) const;

 private:
  /// The one pair loop behind the energy_gradient overloads: adds the energy and the
  /// gradient of every overlapping pair image and hands each to
  /// record(i, j, vx, vy, 1/r, delta, 1/sigma, t) (t = dV2/dr).
  template <class Record>
  double energy_gradient_with(const Cell& cell, const Vec& x, Vec& g, Record&& record) const;

  Disks disks_;
  PairLaw law_;
  double largest_;  ///< largest diameter = largest pair cutoff
  std::vector<double> inv_sigma_;  ///< N×N table of 1/σ_ij
};

}  // namespace msfam::sim
