#pragma once
// Total energy V = Σ_{i<j} Σ_images V2(r_ij) of the disks in a shear-periodic cell, its
// analytic gradient and Hessian, and the Gauss–Newton pieces (SPEC §1, §3).
//
// The physics law (PairLaw) is kept apart from the loop over pairs and images
// (for_each_contact). Every periodic image within the cutoff σ_ij contributes: small
// cells have pairs touching through several images (SPEC §10.1). O(N²) pairs, no
// neighbour lists: these systems are tiny.
//
// Sign conventions: a contact stores the separation v = x_j + m·a1 + n·a2 − x_i from
// particle i to the touching image of j, r = |v|, δ = 1 − r/σ_ij > 0.
// Hessian 2×2 blocks per contact, with n̂ = v/r, t = dV2/dr, c = d²V2/dr²:
//   K = c n̂n̂ᵀ + (t/r)(I − n̂n̂ᵀ);  H_ii += K, H_jj += K, H_ij −= K, H_ji −= K
// which is the dynamical matrix of SPEC §3 (M_ij = −K).
#include <vector>

#include "sim/cell.hpp"
#include "sim/disks.hpp"
#include "sim/pair_law.hpp"

namespace msfam::sim {

struct Contact {
  int i = 0, j = 0;    ///< particles, i < j
  int m = 0, n = 0;    ///< absolute lattice offsets of the image of j
  double vx = 0, vy = 0;
  double r = 0;        ///< centre distance
  double sigma = 0;    ///< contact distance σ_ij
  [[nodiscard]] double delta() const { return 1.0 - r / sigma; }
};

class Potential {
 public:
  Potential(Disks disks, PairLaw law = {})
      : disks_(std::move(disks)), law_(law), largest_(disks_.largest()) {}

  [[nodiscard]] const Disks& disks() const { return disks_; }
  [[nodiscard]] const PairLaw& law() const { return law_; }
  [[nodiscard]] int n() const { return disks_.n(); }

  /// Visit every overlapping pair image: f(i, j, vx, vy, r2, sigma).
  template <class F>
  void for_each_contact(const Cell& cell, const Vec& x, F&& f) const {
    const int N = n();
    const Cell::ImageLoop images = cell.image_loop(largest_);
    const double* px = x.data();
    const double* diam = disks_.diameter.data();
    for (int i = 0; i < N; ++i) {
      const double xi = px[2 * i], yi = px[2 * i + 1], si = diam[i];
      for (int j = i + 1; j < N; ++j) {
        const double s = 0.5 * (si + diam[j]);
        images.visit(px[2 * j] - xi, px[2 * j + 1] - yi, s,
                     [&](double vx, double vy, double r2, int, int) { f(i, j, vx, vy, r2, s); });
      }
    }
  }

  [[nodiscard]] double energy(const Cell& cell, const Vec& x) const;
  /// Energy; g (resized to 2N) receives ∂V/∂x.
  double energy_gradient(const Cell& cell, const Vec& x, Vec& g) const;
  /// Energy, gradient g and full 2N×2N Hessian H in one pass (g, H resized).
  double hessian(const Cell& cell, const Vec& x, Vec& g, Mat& H) const;

  /// Every overlapping pair image, with absolute image offsets.
  [[nodiscard]] std::vector<Contact> contacts(const Cell& cell, const Vec& x) const;

  /// Mean |dV2/dr| over the overlapping pairs (the typical contact force); 0 if none.
  [[nodiscard]] double typical_force(const Cell& cell, const Vec& x) const;

 private:
  Disks disks_;
  PairLaw law_;
  double largest_;  ///< largest diameter = largest pair cutoff
};

}  // namespace msfam::sim
