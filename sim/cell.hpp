#pragma once
// The shear-periodic (Lees–Edwards) cell as a value: side L and strain γ.
//
// Lattice vectors a1 = (L, 0), a2 = (γL, L): the row of image cells above is shifted by
// γL in x (docs/methods.md §1). γ and γ+1 give the same lattice (a2 + a1 ↔ a2), so every quantity
// is periodic in γ with period 1. Lengths are in small-disk diameters (σ_s = 1).
//
// Small cells break the minimum-image convention: at N = 4, L ≈ 2.4 < 2σ_l, so a pair
// can touch through two images at once. for_each_image() therefore visits *every*
// periodic image of a separation within a cutoff, not just the nearest one.
//
// Self-images never touch: every non-zero lattice vector has |y| = |n|L ≥ L (n ≠ 0) or
// |x| = |m|L ≥ L (n = 0), and L > 1.52 > σ_l for any N ≥ 2 below φ = 1 (N = 2 has disk
// area 2.325, so L² > 2.325). The pair loops therefore skip i == j.
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace msfam::sim {

/// floor and round to int without a libm call (x86-64's baseline has no SSE4.1 round
/// instruction, so std::floor/std::nearbyint are function calls: they dominated the
/// pair loop). Valid for |x| < 2^31.
inline int floor_int(double x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<double>(i));
}
inline int round_int(double x) { return floor_int(x + 0.5); }
/// Round to the nearest int, ties to even: one cvtsd2si instruction (SSE2, the x86-64
/// baseline, in the default rounding mode). Differs from round_int only at exact ties
/// x = k + 1/2, where both images are equally near. Used by the image loops.
inline int round_nearest(double x) {
#if defined(__SSE2__)
  return _mm_cvtsd_si32(_mm_set_sd(x));
#else
  return static_cast<int>(std::nearbyint(x));
#endif
}
inline int ceil_int(double x) { return -floor_int(-x); }

struct Cell {
  double L = 1.0;      ///< side length, in small diameters
  double gamma = 0.0;  ///< shear strain Δx/L of the image row above

  /// Call f(vx, vy, r2, m, n) for every image v = d + m·a1 + n·a2 of the separation
  /// d = (dx, dy) with |v| < cutoff. (m, n) are the lattice offsets *after* reduction
  /// of d to the minimum image; callers that need absolute offsets use image_offsets().
  template <class F>
  void for_each_image(double dx, double dy, double cutoff, F&& f) const {
    image_loop(cutoff).visit(dx, dy, cutoff, f);
  }

  /// The image loop with the cell's constants held in locals, so that a pair loop can
  /// build it once (the compiler cannot hoist 1/L past stores into the gradient).
  ///
  /// single_image: when L ≥ 2·(largest cutoff), at most one image can lie within the
  /// cutoff and it is the minimum image (any other differs by a lattice vector of length
  /// ≥ L, so it is ≥ L − cutoff ≥ cutoff away), so the image search is skipped.
  struct ImageLoop {
    double L, gL, inv_L;
    bool single_image;
    template <class F>
    void visit(double dx, double dy, double cutoff, F&& f) const {
      // Minimum image first (docs/methods.md §1): k = round(dy/L), dy −= kL, dx −= kγL,
      // dx −= L round(dx/L).
      const int k = round_nearest(dy * inv_L);
      dy -= k * L;
      dx -= k * gL;
      dx -= L * round_nearest(dx * inv_L);
      const double c2 = cutoff * cutoff;
      if (single_image) {
        const double r2 = dx * dx + dy * dy;
        if (r2 < c2) f(dx, dy, r2, 0, 0);
        return;
      }
      // |dy + nL| < cutoff  <=>  n in ((-cutoff - dy)/L, (cutoff - dy)/L)
      const int n_lo = ceil_int((-cutoff - dy) * inv_L);
      const int n_hi = floor_int((cutoff - dy) * inv_L);
      for (int n = n_lo; n <= n_hi; ++n) {
        const double vy = dy + n * L;
        const double ex = dx + n * gL;
        const int m_lo = ceil_int((-cutoff - ex) * inv_L);
        const int m_hi = floor_int((cutoff - ex) * inv_L);
        for (int m = m_lo; m <= m_hi; ++m) {
          const double vx = ex + m * L;
          const double r2 = vx * vx + vy * vy;
          if (r2 < c2) f(vx, vy, r2, m, n);
        }
      }
    }
  };
  /// The image loop for pair cutoffs up to max_cutoff.
  [[nodiscard]] ImageLoop image_loop(double max_cutoff) const {
    return {L, gamma * L, 1.0 / L, L >= 2.0 * max_cutoff};
  }

  /// Absolute lattice offsets (m, n) such that v = d + m·a1 + n·a2, i.e. the image of
  /// particle j at x_j + m a1 + n a2 as seen from x_i; found by rounding (exact for a
  /// v that is an image of d).
  void image_offsets(double dx, double dy, double vx, double vy, int& m, int& n) const {
    n = round_int((vy - dy) / L);
    m = round_int((vx - dx - n * gamma * L) / L);
  }

};

}  // namespace msfam::sim
