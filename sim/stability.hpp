#pragma once
// Mechanical stability (docs/methods.md §3): contacts, rattler removal, the dynamical matrix of the
// backbone and the MS test, and the eigenvalue fingerprint (docs/methods.md §4).
#include <cstdint>
#include <vector>

#include "sim/potential.hpp"

namespace msfam::sim {

/// The mechanical backbone: rattlers (fewer than d+1 = 3 contacts, removed repeatedly,
/// counting every touching image as its own contact, docs/methods.md §10.1) and the contacts among
/// the remaining N' particles.
struct Backbone {
  std::vector<std::uint8_t> rattler;  ///< 1 if particle i is a rattler
  std::vector<Contact> contacts;      ///< contacts between backbone particles
  int size = 0;                       ///< N'
  /// backbone index of particle i (−1 for rattlers)
  [[nodiscard]] std::vector<int> index() const;
};

Backbone find_backbone(const std::vector<Contact>& contacts, int n);

/// Push the disks `which` (rattlers) off whatever they overlap, everything else fixed:
/// sweeps of gradient steps of their harmonic overlap energy alone,
/// x_i ← x_i − ½ Σ_j (σ_ij − r_ij) n̂_ij over every image (against one wall the overlap
/// halves per sweep). Returns true once no overlap above 1e-12 σ_s is left, false if
/// 2000 sweeps do not get there (a cage too tight for the disk).
bool push_off_overlaps(const Disks& d, const Cell& cell, Vec& x, const std::vector<int>& which);

/// Dynamical matrix (Hessian) of the backbone, 2N'×2N', at positions x (docs/methods.md §3):
/// off-diagonal blocks M_ij = −(t/r)(I − n̂n̂ᵀ) − c n̂n̂ᵀ, diagonal M_ii = −Σ_j M_ij.
Mat dynamical_matrix(const Potential& pot, const Backbone& b);

/// The stiffness part alone, Σ_c n̂n̂ᵀ/σ_c² (i.e. α = 2 at δ → 0): the dynamical matrix
/// at the jamming onset itself, independent of the final overlap and of α. Used for the
/// fingerprint, so that two trials reaching one packing give eigenvalues equal to ~1e-13.
Mat stiffness_matrix(const Backbone& b);

struct StabilityReport {
  bool mechanically_stable = false;
  int backbone_size = 0;           ///< N'
  int positive_modes = 0;          ///< eigenvalues above threshold·λ_max
  int expected_modes = 0;          ///< 2(N' − 1)
  double lambda_max = 0;
  double smallest_positive_ratio = 0;  ///< smallest counted eigenvalue / λ_max
  Eigen::VectorXd eigenvalues;     ///< ascending
};

/// MS test: exactly 2(N'−1) eigenvalues above relative_threshold·λ_max (docs/methods.md §10.3:
/// translation modes sit at ~5e-16 λ_max, genuine modes can be as small as ~2e-6 λ_max;
/// 1e-10 separates them with margins of 1e5 and 2e4).
StabilityReport check_stability(const Mat& dynamical, int backbone_size,
                                double relative_threshold = 1e-10);

/// Softest mode of the backbone's dynamical matrix orthogonal to the two translations,
/// as a 2N displacement with largest particle displacement 1 (empty if none); with no
/// backbone (a chain state, docs/methods.md §10.9) the Hessian of all disks, so that a nudge along
/// it bends the chain. Nudging a non-MS state along it and re-jamming is docs/methods.md §10.9's
/// remedy (the shear stage, and run_trial in sim/packing).
Vec softest_mode(const Potential& pot, const Cell& cell, const Vec& x);

}  // namespace msfam::sim
